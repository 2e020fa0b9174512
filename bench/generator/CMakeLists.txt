# bench_kernels: the default model's right-SSP kernels (bipedlqr_kernels_leines2010) against a
# SymPy-generated peer (LagrangesMethod + codegen with cse, C at -O2; a hand-written Cholesky solve, or
# the straight-line LDLᵀ that sympy_peer.py emits for the same-solve comparison),
# the same kernels generated with --libm-trig, and bipedgen's own wall time and op counts. Release
# only; it prints figures and asserts nothing.
#   cmake --build <build> --target bench_kernels && <build>/bench/generator/bench_kernels
if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(STATUS "bench/generator: skipped (benchmarks are Release-only; CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}')")
  return()
endif()
# bench_generate: bipedgen's time, memory, output size and operation counts for trees of 5 to 20
# links, in one run (needs no peer).
add_executable(bench_generate bench_generate.cpp)
target_compile_definitions(bench_generate PRIVATE BIPEDGEN_EXECUTABLE="$<TARGET_FILE:bipedgen>")
add_dependencies(bench_generate bipedgen)

find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "bench/generator: skipped (Google Benchmark not found; apt-get install libbenchmark-dev)")
  return()
endif()

get_filename_component(bench_repo "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(bench_model "${bench_repo}/models/leines2010.toml")

# The same model with --libm-trig (sin_cos.h calls std::sin / std::cos), in its own namespace, so that
# the bench measures what the inline sin_cos buys in the same run.
bipedlqr_generate_kernels(bench_kernels_leines2010_libm_trig
  MODEL "${bench_model}"
  OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/generated/leines2010_libm_trig"
  SINGLE_JOINT_VARIANTS OFF NAMESPACE leines2010_libm_trig LIBM_TRIG)

add_executable(bench_kernels bench_kernels.cpp)
target_link_libraries(bench_kernels PRIVATE bipedlqr_kernels_leines2010 bench_kernels_leines2010_libm_trig
  benchmark::benchmark)
target_compile_definitions(bench_kernels PRIVATE
  BIPEDGEN_EXECUTABLE="$<TARGET_FILE:bipedgen>"
  BIPEDLQR_BENCH_MODEL="${bench_model}")
add_dependencies(bench_kernels bipedgen)

# The SymPy peer, generated at build time when Debian's python3-sympy is importable. /usr/bin/python3
# on purpose: a `python3` on PATH may be a pyenv or venv interpreter without SymPy.
set(BIPEDLQR_SYMPY_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with SymPy for the bench/generator peer")
execute_process(COMMAND "${BIPEDLQR_SYMPY_PYTHON}" -c "import sympy"
  RESULT_VARIABLE sympy_rc OUTPUT_QUIET ERROR_QUIET)
if(sympy_rc EQUAL 0)
  enable_language(C)
  set(peer_dir "${CMAKE_CURRENT_BINARY_DIR}/sympy_peer")
  add_custom_command(
    OUTPUT "${peer_dir}/sympy_peer.c" "${peer_dir}/sympy_peer.h"
    COMMAND "${BIPEDLQR_SYMPY_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/sympy_peer.py"
            --model "${bench_model}" --out "${peer_dir}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/sympy_peer.py" "${bench_model}"
    COMMENT "SymPy: deriving the bench_kernels peer (LagrangesMethod + codegen)"
    VERBATIM)
  # What a SymPy user compiles: the generated C and a hand-written solve, at -O2 (after Release's -O3;
  # -O3 measured within 2 % of -O2 on this straight-line C).
  add_library(bench_sympy_peer STATIC "${peer_dir}/sympy_peer.c" sympy_peer_solve.c)
  target_include_directories(bench_sympy_peer PUBLIC "${peer_dir}")
  target_compile_options(bench_sympy_peer PRIVATE -O2)
  target_link_libraries(bench_sympy_peer PUBLIC m)
  target_link_libraries(bench_kernels PRIVATE bench_sympy_peer)
  target_compile_definitions(bench_kernels PRIVATE BIPEDLQR_BENCH_HAVE_SYMPY_PEER=1)
  message(STATUS "bench/generator: bench_kernels with the SymPy peer (${BIPEDLQR_SYMPY_PYTHON})")
else()
  message(STATUS "bench/generator: bench_kernels WITHOUT the SymPy peer (`${BIPEDLQR_SYMPY_PYTHON} -c \"import sympy\"` failed)")
endif()
