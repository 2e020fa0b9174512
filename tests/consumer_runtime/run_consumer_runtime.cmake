# Installs a bipedlqr build into a fresh prefix and builds and runs the downstream project of this
# directory against it (ctest package.runtime_consumer):
#
#   cmake -DSOURCE_DIR=<this dir> -DBINARY_DIR=<scratch dir> -DBIPEDLQR_BUILD_DIR=<bipedlqr build>
#         -DBIPEDLQR_SOURCE_DIR=<bipedlqr sources> [-DGENERATOR=<cmake generator>]
#         [-DCXX_COMPILER=<c++>] [-DCXX_COMPILER_LAUNCHER=<ccache>] -P run_consumer_runtime.cmake
#
# 1. cmake --install into <scratch>/prefix: the runtime's libraries, headers and exported targets are
#    there, and no installed CMake file names the build or the source tree.
# 2. The project, copied to <scratch>/src, is configured with nothing but -DCMAKE_PREFIX_PATH=<prefix>
#    (find_package(bipedlqr 0.2 REQUIRED)), built, and its programs run: app (its
#    own model's LQR, gait file and closed-loop SSP) and care (bipedlqr::riccati alone) report OK.
#    app's link line holds every library of BIPEDLQR_RUNTIME_DEPENDENCIES (NLopt, SUNDIALS, LAPACK,
#    ...; ../consumer/link_line.cmake), which run_consumer.cmake's check of the kernels-only consumer
#    must not find: so that check is seen to find them where they are.
# 3. A probe project: with COMPONENTS generator the runtime is not looked for; with a dependency of
#    the runtime missing (CMAKE_DISABLE_FIND_PACKAGE_NLopt) the plain find_package(bipedlqr 0.2
#    REQUIRED) succeeds with bipedlqr::bipedgen and without bipedlqr::runtime, and with COMPONENTS
#    runtime it fails, naming NLopt.
cmake_policy(VERSION 3.20)
foreach(var SOURCE_DIR BINARY_DIR BIPEDLQR_BUILD_DIR BIPEDLQR_SOURCE_DIR)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer_runtime.cmake: -D${var}=... is required")
  endif()
endforeach()
include("${CMAKE_CURRENT_LIST_DIR}/../consumer/link_line.cmake")

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("---- ${what}\n${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "run_consumer_runtime.cmake: ${what} failed (${rc})")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${BINARY_DIR}")
set(prefix "${BINARY_DIR}/prefix")
set(src "${BINARY_DIR}/src")
set(bin "${BINARY_DIR}/build")

# 1. The install.
run("install" "${CMAKE_COMMAND}" --install "${BIPEDLQR_BUILD_DIR}" --prefix "${prefix}")
set(cmakedir "${prefix}/lib/cmake/bipedlqr")
foreach(f lib/libbipedlqr_riccati.a lib/libbipedlqr_simulate.a lib/libbipedlqr_tune.a lib/libbipedlqr_model.a
          lib/libbipedlqr_kernels_leines2010.a include/bipedlqr/runtime/simulate/simulate.h
          include/bipedlqr/runtime/common/error.h include/bipedlqr/leines2010/variant_registry.h
          include/bipedlqr/leines2010/registry.h include/bipedlqr/leines2010/right_ssp.h
          lib/cmake/bipedlqr/bipedlqrRuntimeTargets.cmake lib/cmake/bipedlqr/modules/FindLAPACKE.cmake)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "run_consumer_runtime.cmake: the install has no ${f}")
  endif()
endforeach()
file(GLOB_RECURSE package_files "${cmakedir}/*.cmake")
foreach(f IN LISTS package_files)
  file(READ "${f}" text)
  foreach(tree "${BIPEDLQR_BUILD_DIR}" "${BIPEDLQR_SOURCE_DIR}")
    string(FIND "${text}" "${tree}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "run_consumer_runtime.cmake: the installed ${f} names ${tree}")
    endif()
  endforeach()
endforeach()

# 2. The downstream project, from a copy outside the repository.
file(COPY "${SOURCE_DIR}/" DESTINATION "${src}" PATTERN "run_consumer_runtime.cmake" EXCLUDE)
set(common_args -DCMAKE_BUILD_TYPE=Release)
if(GENERATOR)
  list(APPEND common_args -G "${GENERATOR}")
endif()
if(CXX_COMPILER)
  list(APPEND common_args "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
endif()
if(CXX_COMPILER_LAUNCHER)
  list(APPEND common_args "-DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_COMPILER_LAUNCHER}")
endif()
bipedlqr_request_codemodel("${bin}")
run("configure" "${CMAKE_COMMAND}" -S "${src}" -B "${bin}" ${common_args} "-DCMAKE_PREFIX_PATH=${prefix}")
file(STRINGS "${bin}/CMakeCache.txt" found REGEX "^bipedlqr_DIR:")
if(NOT found MATCHES "${cmakedir}")
  message(FATAL_ERROR "run_consumer_runtime.cmake: find_package(bipedlqr) found '${found}', not ${prefix}")
endif()
run("build" "${CMAKE_COMMAND}" --build "${bin}" --parallel 2)
run("app" "${bin}/app")
if(NOT run_output MATCHES "app: OK")
  message(FATAL_ERROR "run_consumer_runtime.cmake: app did not report OK")
endif()
run("care" "${bin}/care")
if(NOT run_output MATCHES "care: OK")
  message(FATAL_ERROR "run_consumer_runtime.cmake: care did not report OK")
endif()

bipedlqr_link_libraries("${bin}" app libraries)
message("---- app links\n${libraries}")
string(TOLOWER "${libraries}" libraries)
foreach(lib bipedlqr_tune bipedlqr_simulate my_kernels ${BIPEDLQR_RUNTIME_DEPENDENCIES})
  if(NOT libraries MATCHES "${lib}")
    message(FATAL_ERROR "run_consumer_runtime.cmake: app's link line has no ${lib}")
  endif()
endforeach()

# 3. A dependency of the runtime missing, or the generator only asked for.
set(probe "${BINARY_DIR}/probe")
file(WRITE "${probe}/CMakeLists.txt" [=[
cmake_minimum_required(VERSION 3.20)
project(bipedlqr_probe LANGUAGES CXX)
if(PROBE STREQUAL "runtime")
  find_package(bipedlqr 0.2 REQUIRED COMPONENTS runtime)
elseif(PROBE STREQUAL "generator")
  find_package(bipedlqr 0.2 REQUIRED COMPONENTS generator)
else()
  find_package(bipedlqr 0.2 REQUIRED)
endif()
if(NOT TARGET bipedlqr::bipedgen OR NOT COMMAND bipedlqr_generate_kernels)
  message(FATAL_ERROR "probe: no bipedlqr::bipedgen or bipedlqr_generate_kernels")
endif()
if(TARGET bipedlqr::runtime OR TARGET bipedlqr::riccati OR bipedlqr_runtime_FOUND)
  message(FATAL_ERROR "probe: the runtime is defined")
endif()
if(PROBE STREQUAL "generator" AND DEFINED bipedlqr_runtime_MISSING)
  message(FATAL_ERROR "probe: COMPONENTS generator looked for the runtime's dependencies")
elseif(NOT PROBE STREQUAL "generator" AND NOT bipedlqr_runtime_MISSING STREQUAL "NLopt")
  message(FATAL_ERROR "probe: bipedlqr_runtime_MISSING is '${bipedlqr_runtime_MISSING}', not NLopt")
endif()
message(STATUS "probe: the generator without the runtime")
]=])
# Every dependency there, but only the generator asked for: no runtime.
run("configure COMPONENTS generator" "${CMAKE_COMMAND}" -S "${probe}" -B "${probe}/build-generator" ${common_args}
    "-DCMAKE_PREFIX_PATH=${prefix}" -DPROBE=generator)
# No NLopt: the package without the runtime.
run("configure without NLopt" "${CMAKE_COMMAND}" -S "${probe}" -B "${probe}/build" ${common_args}
    "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_DISABLE_FIND_PACKAGE_NLopt=ON)
if(NOT run_output MATCHES "probe: the generator without the runtime")
  message(FATAL_ERROR "run_consumer_runtime.cmake: the probe did not configure")
endif()
# No NLopt and COMPONENTS runtime: no package, and the message names NLopt.
execute_process(COMMAND "${CMAKE_COMMAND}" -S "${probe}" -B "${probe}/build-runtime" ${common_args}
                        "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_DISABLE_FIND_PACKAGE_NLopt=ON -DPROBE=runtime
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("---- configure COMPONENTS runtime without NLopt (must fail)\n${out}${err}")
if(rc EQUAL 0)
  message(FATAL_ERROR "run_consumer_runtime.cmake: COMPONENTS runtime without NLopt configured")
endif()
string(REGEX REPLACE "[ \n]+" " " err "${err}")  # CMake wraps the message
if(NOT err MATCHES "bipedlqr's runtime needs NLopt, not found")
  message(FATAL_ERROR "run_consumer_runtime.cmake: the failure does not name NLopt")
endif()
