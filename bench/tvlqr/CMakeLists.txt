# bench_tvlqr: the tracking problem of N = 10³, 10⁴, 10⁵ knots (10 states, 5 inputs, like the
# biped) solved as one sparse KKT system (assembly and symbolic analysis, numeric factorization,
# solve) and by the Riccati recursion — the exponent of N fitted from the three sizes and the ratio
# KKT/recursion — and the TV-LQR design along the biped's SSP. Release only; prints figures.
#   cmake --build <build> --target bench_tvlqr && <build>/bench/tvlqr/bench_tvlqr [--quick]
if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(STATUS "bench/tvlqr: skipped (benchmarks are Release-only; CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}')")
  return()
endif()
add_executable(bench_tvlqr bench_tvlqr.cpp)
target_link_libraries(bench_tvlqr PRIVATE bipedlqr_tvlqr bipedlqr_preset)
target_include_directories(bench_tvlqr PRIVATE "${PROJECT_SOURCE_DIR}")
