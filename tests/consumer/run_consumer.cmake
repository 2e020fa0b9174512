# Configures, builds and runs the downstream consumer project in this directory (ctest
# generator.consumer and generator.consumer_reconfigure).
#
#   cmake -DSOURCE_DIR=<this dir> -DBINARY_DIR=<scratch dir> -DBIPEDGEN_EXECUTABLE=<bipedgen>
#         -DBIPEDLQR_CMAKE_DIR=<bipedlqr>/cmake [-DGENERATOR=<cmake generator>]
#         [-DCXX_COMPILER=<c++>] [-DCXX_COMPILER_LAUNCHER=<ccache>] [-DMODE=build|reconfigure]
#         -P run_consumer.cmake
#
# MODE build (default): configure the project where it lies, build it (the generated kernels must
# compile with -Wall -Wextra -Werror -std=c++17; checked in compile_commands.json), run both programs.
# MODE reconfigure: configure a copy, then rename the hip joint in the copy's walker.toml (as a TOML
# literal string) and build: the build must re-read the link table, so the variant names it expects
# follow the edit.
# MODE installed (-DBIPEDLQR_BUILD_DIR=<bipedlqr build>): cmake --install that build into a fresh
# prefix, then configure the project with nothing but -DCMAKE_PREFIX_PATH=<prefix>, so that
# find_package(bipedlqr 0.2) and the installed bipedgen do the work; then as MODE build. As on a
# machine without the runtime's dependencies, every find_package of them is disabled
# (CMAKE_DISABLE_FIND_PACKAGE_<name>): the kernels need none.
# MODE build and installed: the programs' link lines (CMake's file API) hold none of the runtime's
# dependencies (NLopt, SUNDIALS, LAPACK, ...; link_line.cmake).
if(NOT DEFINED MODE)
  set(MODE build)
endif()
set(required SOURCE_DIR BINARY_DIR BIPEDGEN_EXECUTABLE BIPEDLQR_CMAKE_DIR)
if(MODE STREQUAL "installed")
  set(required SOURCE_DIR BINARY_DIR BIPEDGEN_EXECUTABLE BIPEDLQR_BUILD_DIR)
endif()
foreach(var IN LISTS required)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: -D${var}=... is required")
  endif()
endforeach()
if(NOT EXISTS "${BIPEDGEN_EXECUTABLE}")
  message(FATAL_ERROR "run_consumer.cmake: bipedgen '${BIPEDGEN_EXECUTABLE}' does not exist (build the bipedgen target)")
endif()

include("${CMAKE_CURRENT_LIST_DIR}/link_line.cmake")

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("---- ${what}\n${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "run_consumer.cmake: ${what} failed (${rc})")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${BINARY_DIR}")
set(src "${SOURCE_DIR}")
if(MODE STREQUAL "reconfigure")
  file(MAKE_DIRECTORY "${BINARY_DIR}/src")
  file(COPY "${SOURCE_DIR}/" DESTINATION "${BINARY_DIR}/src" PATTERN "run_consumer.cmake" EXCLUDE)
  set(src "${BINARY_DIR}/src")
endif()
set(bin "${BINARY_DIR}/build")

set(configure "${CMAKE_COMMAND}" -S "${src}" -B "${bin}" -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON)
if(MODE STREQUAL "installed")
  set(prefix "${BINARY_DIR}/prefix")
  run("install" "${CMAKE_COMMAND}" --install "${BIPEDLQR_BUILD_DIR}" --prefix "${prefix}")
  foreach(f bin/bipedgen bin/bipedlqr lib/cmake/bipedlqr/bipedlqrConfig.cmake
            lib/cmake/bipedlqr/bipedlqrConfigVersion.cmake lib/cmake/bipedlqr/BipedlqrGenerate.cmake
            share/doc/bipedlqr/LICENSE)
    if(NOT EXISTS "${prefix}/${f}")
      message(FATAL_ERROR "run_consumer.cmake: the install has no ${f}")
    endif()
  endforeach()
  run("installed bipedlqr --version" "${prefix}/bin/bipedlqr" --version)
  if(NOT run_output MATCHES "^bipedlqr [0-9]+\\.[0-9]+\\.[0-9]+")
    message(FATAL_ERROR "run_consumer.cmake: the installed bipedlqr --version printed '${run_output}'")
  endif()
  # The installed bipedlqr --model-file runs the installed bipedgen (the one beside it), which
  # refuses a table with a negative mass before anything is compiled: exit 2 with its message.
  file(READ "${SOURCE_DIR}/walker.toml" table)
  string(REGEX REPLACE "mass = [0-9.]+" "mass = -1.0" table "${table}")
  file(WRITE "${BINARY_DIR}/negative-mass.toml" "${table}")
  execute_process(COMMAND "${CMAKE_COMMAND}" -E env --unset=BIPEDLQR_BIPEDGEN "BIPEDLQR_CACHE_DIR=${BINARY_DIR}/cache"
                          "${prefix}/bin/bipedlqr" variants --model-file "${BINARY_DIR}/negative-mass.toml"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("---- installed bipedlqr variants --model-file negative-mass.toml (exit ${rc})\n${out}${err}")
  if(NOT rc EQUAL 2 OR NOT err MATCHES "\\(${prefix}/bin/bipedgen\\)" OR NOT err MATCHES "negative-mass\\.toml:[0-9]+: link\\[0\\]\\.mass")
    message(FATAL_ERROR "run_consumer.cmake: the installed bipedlqr --model-file did not refuse the table through "
                        "the installed bipedgen with its message")
  endif()
  list(APPEND configure "-DCMAKE_PREFIX_PATH=${prefix}")
  foreach(package Eigen3 LAPACKE LAPACK BLAS NLopt SUNDIALS tomlplusplus nlohmann_json Threads)
    list(APPEND configure "-DCMAKE_DISABLE_FIND_PACKAGE_${package}=ON")
  endforeach()
else()
  list(APPEND configure "-DBIPEDGEN_EXECUTABLE=${BIPEDGEN_EXECUTABLE}" "-DBIPEDLQR_CMAKE_DIR=${BIPEDLQR_CMAKE_DIR}")
endif()
if(GENERATOR)
  list(APPEND configure -G "${GENERATOR}")
endif()
if(CXX_COMPILER)
  list(APPEND configure "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
endif()
if(CXX_COMPILER_LAUNCHER)
  list(APPEND configure "-DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_COMPILER_LAUNCHER}")
endif()
bipedlqr_request_codemodel("${bin}")
run("configure" ${configure})
if(MODE STREQUAL "installed")
  # The package found is the one just installed, and its bipedgen runs (not the build tree's).
  file(STRINGS "${bin}/CMakeCache.txt" found REGEX "^bipedlqr_DIR:")
  if(NOT found MATCHES "${prefix}/lib/cmake/bipedlqr")
    message(FATAL_ERROR "run_consumer.cmake: find_package(bipedlqr) found '${found}', not ${prefix}")
  endif()
  file(READ "${bin}/CMakeCache.txt" cache)
  if(cache MATCHES "BIPEDGEN_EXECUTABLE:")
    message(FATAL_ERROR "run_consumer.cmake: the installed-package configure set BIPEDGEN_EXECUTABLE")
  endif()
endif()

if(MODE STREQUAL "reconfigure")
  # Give the edit a later time stamp than everything the configure step wrote.
  execute_process(COMMAND "${CMAKE_COMMAND}" -E sleep 1.1)
  file(READ "${src}/walker.toml" table)
  string(REPLACE "joint = \"hip\"" "joint = 'hip_joint'" edited "${table}")
  if(edited STREQUAL table)
    message(FATAL_ERROR "run_consumer.cmake: walker.toml has no 'joint = \"hip\"' to rename")
  endif()
  file(WRITE "${src}/walker.toml" "${edited}")
endif()

run("build" "${CMAKE_COMMAND}" --build "${bin}" --parallel 2)

# Every translation unit, the generated ones included, was compiled with the strict flags.
file(READ "${bin}/compile_commands.json" commands)
string(JSON n LENGTH "${commands}")
if(n LESS 5)
  message(FATAL_ERROR "run_consumer.cmake: only ${n} entries in compile_commands.json")
endif()
math(EXPR last "${n} - 1")
set(generated 0)
foreach(i RANGE ${last})
  string(JSON file GET "${commands}" ${i} file)
  string(JSON command GET "${commands}" ${i} command)
  foreach(flag -Wall -Wextra -Werror -std=c++17)
    string(FIND " ${command} " " ${flag} " at)
    if(at EQUAL -1)
      message(FATAL_ERROR "run_consumer.cmake: ${file} was compiled without ${flag}: ${command}")
    endif()
  endforeach()
  if(file MATCHES "/(generated|all)/walker/[a-z_]+\\.cpp$")
    math(EXPR generated "${generated} + 1")
  endif()
endforeach()
# kernels: registry + 2 full variants; kernels_all: registry + 10 variants.
if(NOT generated EQUAL 14)
  message(FATAL_ERROR "run_consumer.cmake: ${generated} generated translation units compiled, expected 14")
endif()

if(MODE STREQUAL "reconfigure")
  foreach(f all/walker/right_ssp_free_hip_joint.h all/walker/left_ssp_locked_hip_joint.cpp)
    if(NOT EXISTS "${bin}/${f}")
      message(FATAL_ERROR "run_consumer.cmake: the renamed joint's variant ${f} was not generated")
    endif()
  endforeach()
  run("walker_all_variants" "${bin}/walker_all_variants")
  if(NOT run_output MATCHES "right_ssp_locked_hip_joint" OR NOT run_output MATCHES "walker_all_variants: OK")
    message(FATAL_ERROR "run_consumer.cmake: the registry does not follow the renamed joint")
  endif()
  return()
endif()

# The kernels alone: each program links its kernel library and none of the runtime's dependencies
# (run_consumer_runtime.cmake checks that the same patterns match a runtime program's link line).
foreach(program kernels:walker_consumer kernels_all:walker_all_variants)
  string(REPLACE ":" ";" program "${program}")
  list(GET program 0 kernels)
  list(GET program 1 program)
  bipedlqr_link_libraries("${bin}" ${program} libraries)
  message("---- ${program} links\n${libraries}")
  if(NOT libraries MATCHES "lib${kernels}\\.a")
    message(FATAL_ERROR "run_consumer.cmake: ${program}'s link line has no lib${kernels}.a: ${libraries}")
  endif()
  string(TOLOWER "${libraries}" libraries)
  foreach(dependency IN LISTS BIPEDLQR_RUNTIME_DEPENDENCIES)
    if(libraries MATCHES "${dependency}")
      message(FATAL_ERROR "run_consumer.cmake: ${program} links ${dependency}: ${libraries}")
    endif()
  endforeach()
endforeach()

run("walker_consumer" "${bin}/walker_consumer")
if(NOT run_output MATCHES "walker_consumer: OK")
  message(FATAL_ERROR "run_consumer.cmake: walker_consumer did not report OK")
endif()
run("walker_all_variants" "${bin}/walker_all_variants")
if(NOT run_output MATCHES "walker_all_variants: OK")
  message(FATAL_ERROR "run_consumer.cmake: walker_all_variants did not report OK")
endif()
