# bench_simulate: wall time of one 0.9 s right-SSP closed-loop simulation of the default model at
# γ = 1e-7 and 1e-10 for every integrator, with the final-state error against a tight reference run,
# beside the SciPy peer (scipy_peer.py, run with /usr/bin/python3 when it can import scipy).
# Release only; it prints figures and asserts nothing.
#   cmake --build <build> --target bench_simulate && <build>/bench/simulate/bench_simulate
if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(STATUS "bench/simulate: skipped (benchmarks are Release-only; CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}')")
  return()
endif()
if(NOT TARGET bipedlqr_simulate OR NOT TARGET bipedlqr_riccati OR NOT TARGET bipedlqr_linearize)
  message(STATUS "bench/simulate: skipped (runtime/simulate, riccati or linearize not built)")
  return()
endif()

# /usr/bin/python3 on purpose: a `python3` on PATH may be a pyenv or venv interpreter without SciPy.
set(BIPEDLQR_SCIPY_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with NumPy and SciPy for the bench/simulate peer")
get_filename_component(bench_repo "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

add_executable(bench_simulate bench_simulate.cpp)
target_link_libraries(bench_simulate PRIVATE bipedlqr_preset bipedlqr_simulate bipedlqr_linearize bipedlqr_riccati nlohmann_json::nlohmann_json)
target_compile_definitions(bench_simulate PRIVATE
  BIPEDLQR_SCIPY_PYTHON="${BIPEDLQR_SCIPY_PYTHON}"
  BIPEDLQR_SCIPY_PEER="${CMAKE_CURRENT_SOURCE_DIR}/scipy_peer.py"
  BIPEDLQR_BENCH_MODEL="${bench_repo}/models/leines2010.toml")
