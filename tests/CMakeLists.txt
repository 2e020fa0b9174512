# doctest suites, one executable per stage, registered with ctest.
include(doctest)
add_library(bipedlqr_doctest_main STATIC doctest_main.cpp)
target_link_libraries(bipedlqr_doctest_main PUBLIC doctest::doctest)

foreach(stage common generator riccati gait linearize simulate walk report control experiment tune gait_design fault
    tvlqr cli distributed)
  if(stage STREQUAL "distributed" AND NOT BIPEDLQR_MPI)
    continue()
  endif()
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt")
    add_subdirectory(${stage})
  endif()
endforeach()

# The installed runtime: a downstream project (tests/consumer_runtime) with its own link table
# designs, simulates and scores a run against `cmake --install` of this build.
add_test(NAME package.runtime_consumer COMMAND ${CMAKE_COMMAND}
  -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/tests/consumer_runtime
  -DBINARY_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-runtime
  -DBIPEDLQR_BUILD_DIR=${PROJECT_BINARY_DIR}
  -DBIPEDLQR_SOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DGENERATOR=${CMAKE_GENERATOR}
  -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
  -DCXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
  -P ${PROJECT_SOURCE_DIR}/tests/consumer_runtime/run_consumer_runtime.cmake)
set_tests_properties(package.runtime_consumer PROPERTIES TIMEOUT 600 LABELS consumer)
