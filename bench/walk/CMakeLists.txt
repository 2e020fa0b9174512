# bench_walk: a 20-step walk end to end, its pieces (designs, steps, ground checks), the impact map
# alone beside a forward-dynamics call, and the Poincaré analysis. Release only; prints figures.
#   cmake --build <build> --target bench_walk && <build>/bench/walk/bench_walk
if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(STATUS "bench/walk: skipped (benchmarks are Release-only; CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}')")
  return()
endif()
add_executable(bench_walk bench_walk.cpp)
target_link_libraries(bench_walk PRIVATE bipedlqr_walk bipedlqr_preset)
# bench_ground: one SSP rigid and on the compliant ground for every integrator (wall time, steps,
# right-hand sides, the deepest point), and a 10-step walk both ways.
#   cmake --build <build> --target bench_ground && <build>/bench/walk/bench_ground
add_executable(bench_ground bench_ground.cpp)
target_link_libraries(bench_ground PRIVATE bipedlqr_walk bipedlqr_preset)
