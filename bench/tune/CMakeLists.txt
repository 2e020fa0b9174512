# bench_tune: objective evaluations per second on the 0.9 s right-SSP scenario, one thread and one
# per core (the tuner's multi-start), and a tuning run against the thesis' hand-tuned γ = 1e-7.
# Release only; it prints figures and asserts nothing.
#   cmake --build <build> --target bench_tune && <build>/bench/tune/bench_tune [--evals 1000]
if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(STATUS "bench/tune: skipped (benchmarks are Release-only; CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}')")
  return()
endif()
add_executable(bench_tune bench_tune.cpp)
target_link_libraries(bench_tune PRIVATE bipedlqr_tune bipedlqr_preset)
