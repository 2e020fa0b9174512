# bench_faults: the fault study of 1000 scenarios of 4 steps on one and on both cores (scenarios/s,
# the share of design, simulation and detection), a fault walk beside the same walk without a
# supervisor, and what one design costs (a per-mode LQR, the MJLS gains of a phase). Release only;
# prints figures.
#   cmake --build <build> --target bench_faults && <build>/bench/fault/bench_faults [--quick]
if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(STATUS "bench/fault: skipped (benchmarks are Release-only; CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}')")
  return()
endif()
add_executable(bench_faults bench_faults.cpp)
target_link_libraries(bench_faults PRIVATE bipedlqr_fault bipedlqr_preset)
