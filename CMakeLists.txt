cmake_minimum_required(VERSION 3.20)
project(bipedlqr VERSION 0.2.0 DESCRIPTION "Symbolic-to-codegen LQR toolchain for planar bipeds" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# compile_commands.json for clang-tidy (scripts/check-naming.sh) and editors.
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BIPEDLQR_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(BIPEDLQR_BUILD_TESTS "Build the doctest suites" ON)
option(BIPEDLQR_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(BIPEDLQR_FUZZ "Build only the libFuzzer harnesses of fuzz/ (clang; scripts/fuzz.sh, build-fuzz/)" OFF)

# The Python module (python/): on by default where Python's headers and pybind11 are found (Debian's
# python3-dev and pybind11-dev; scripts/setup-deps.sh --test installs them). Choose the interpreter
# with -DPython_EXECUTABLE=...; the module is built for that one.
if(NOT BIPEDLQR_FUZZ)
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
endif()
if(Python_FOUND AND pybind11_FOUND)
  set(_bipedlqr_python_default ON)
else()
  set(_bipedlqr_python_default OFF)
endif()
option(BIPEDLQR_PYTHON "Build the Python module (python/; needs Python's headers and pybind11)" ${_bipedlqr_python_default})
if(BIPEDLQR_PYTHON AND NOT (Python_FOUND AND pybind11_FOUND))
  message(FATAL_ERROR "BIPEDLQR_PYTHON needs Python 3.8+ with its headers and pybind11 (Debian: python3-dev "
                      "pybind11-dev), or -DBIPEDLQR_PYTHON=OFF")
endif()
if(BIPEDLQR_PYTHON)
  # The module is a shared object that links the static runtime: every library is position
  # independent, without the interposition that -fPIC would otherwise assume (no inlining loss).
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

add_compile_options(-Wall -Wextra)

# The fuzz build is its own tree with nothing but the harnesses and the few libraries they link, so
# that CI builds it in seconds.
if(BIPEDLQR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "BIPEDLQR_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(tomlplusplus REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)
  add_subdirectory(fuzz)
  return()
endif()

if(BIPEDLQR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(LAPACKE REQUIRED)
find_package(NLopt REQUIRED)
find_package(SuiteSparseLDL REQUIRED)

# Studies over MPI (`faults|sweep|tune --mpi`): on by default where MPI is found (Debian's
# libopenmpi-dev and openmpi-bin; scripts/setup-deps.sh installs them).
# Only MPI's C interface is used (from C++: MPI_CXX without the deprecated C++ bindings).
if(NOT BIPEDLQR_FUZZ)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
option(BIPEDLQR_MPI "Build --mpi for faults, sweep and tune (needs MPI: libopenmpi-dev)" ${MPI_CXX_FOUND})
if(BIPEDLQR_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "BIPEDLQR_MPI needs MPI (Debian: libopenmpi-dev openmpi-bin), or -DBIPEDLQR_MPI=OFF")
endif()

include(BipedlqrGenerate)
# The install layout (cmake/BipedlqrInstall.cmake); the runtime's headers go to include/bipedlqr.
include(GNUInstallDirs)
set(BIPEDLQR_INSTALL_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}/bipedlqr")

add_subdirectory(generator)

# Every link table in models/ is generated at build time and compiled into the runtime, the default
# model (leines2010) first. This list is the one source of the compiled models: the runtime's
# registry (runtime/model/model_registry.cpp) reads the header written from it below.
file(GLOB _model_tables CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/models/*.toml")
set(BIPEDLQR_MODELS leines2010)
foreach(table IN LISTS _model_tables)
  get_filename_component(model "${table}" NAME_WE)
  if(NOT model STREQUAL "leines2010")
    list(APPEND BIPEDLQR_MODELS "${model}")
  endif()
endforeach()
set(BIPEDLQR_MODEL_TARGETS "")
set(_model_includes "")
set(_model_entries "")
foreach(model IN LISTS BIPEDLQR_MODELS)
  string(REPLACE "-" "_" model_id "${model}")
  bipedlqr_generate_kernels(bipedlqr_kernels_${model_id}
    MODEL "${CMAKE_CURRENT_SOURCE_DIR}/models/${model}.toml"
    OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/generated/${model}" LIBRARY_ENTRY)
  # Generated code is a product: any warning at -Wall -Wextra fails the build, and so do the stricter
  # ones embedders often build with (-Wshadow, -Wconversion, -Wpedantic).
  target_compile_options(bipedlqr_kernels_${model_id} PRIVATE -Werror -Wshadow -Wconversion -Wpedantic)
  list(APPEND BIPEDLQR_MODEL_TARGETS bipedlqr_kernels_${model_id})
  string(APPEND _model_includes "#include \"${model}/registry.h\"\n")
  string(APPEND _model_entries "  &bipedlqr::generated::${model_id}::model(), \\\n")
endforeach()
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/generated/compiled_models.h" CONTENT
"// Written by CMake from the link tables in models/ (the default model first). Do not edit.
#pragma once
${_model_includes}
#define BIPEDLQR_COMPILED_MODELS \\
${_model_entries}
")

add_subdirectory(runtime)
add_subdirectory(cli)
if(BIPEDLQR_PYTHON)
  add_subdirectory(python)
endif()
include(BipedlqrInstall)

if(BIPEDLQR_BUILD_TESTS)
  enable_testing()
  find_package(doctest REQUIRED)
  add_subdirectory(tests)
  add_subdirectory(fuzz)  # the seed corpus replayed through the fuzz harnesses
endif()
if(BIPEDLQR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
