# bench_python_peer: the C++ side of bench_python.py (the Python module's call overhead against the
# same C++ calls, and care against SciPy's solve_continuous_are). Only with the module
# (BIPEDLQR_PYTHON); Release only; it prints figures and asserts nothing.
#   cmake --build <build> --target bipedlqr_python bench_python_peer
#   PYTHONPATH=<build>/python /usr/bin/python3 bench/python/bench_python.py
if(NOT BIPEDLQR_PYTHON)
  message(STATUS "bench/python: skipped (the Python module is not built: BIPEDLQR_PYTHON is OFF)")
  return()
endif()
if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(STATUS "bench/python: skipped (benchmarks are Release-only; CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}')")
  return()
endif()
add_executable(bench_python_peer bench_python_peer.cpp)
target_link_libraries(bench_python_peer PRIVATE bipedlqr_cli nlohmann_json::nlohmann_json)
