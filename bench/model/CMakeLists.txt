# bench_model_file: the first `--model-file` use of a link table (generate + compile, per unit and in
# all) and the later ones (the cache's check and the load), against the compiled-in model of the same
# table in the same run. Release only; it prints figures and asserts nothing.
#   cmake --build build --target bench_model_file && build/bench/model/bench_model_file [--repeats 3]
if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(STATUS "bench/model: skipped (benchmarks are Release-only; CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}')")
  return()
endif()
add_executable(bench_model_file bench_model_file.cpp)
target_link_libraries(bench_model_file PRIVATE bipedlqr_model_loader)
target_compile_definitions(bench_model_file PRIVATE BIPEDLQR_EXE="$<TARGET_FILE:bipedlqr>"
  BENCH_TABLE="${PROJECT_SOURCE_DIR}/models/five-link-walker.toml")
add_dependencies(bench_model_file bipedlqr bipedgen)
