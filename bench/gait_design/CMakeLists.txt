# bench_gait_design: designing the default gait from scratch (one start and the default four), the
# evaluations per second of the objective with its constraints, and the finite-difference gradient
# beside one evaluation. Release only; prints figures.
#   cmake --build <build> --target bench_gait_design && <build>/bench/gait_design/bench_gait_design
if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(STATUS "bench/gait_design: skipped (benchmarks are Release-only; CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}')")
  return()
endif()
add_executable(bench_gait_design bench_gait_design.cpp)
target_link_libraries(bench_gait_design PRIVATE bipedlqr_gait_design)
