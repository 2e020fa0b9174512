# Riccati/LQR tests: test_riccati (doctest, one source per runtime/riccati source) and
# test_riccati_alloc (a separate executable: it replaces the C allocator to count allocations).
#
# The CAREX data (SLICOT BB01AD + SB02OD) lives in shared/reference/carex beside the repository.
# A missing folder makes the CAREX tests fail with its path, never skip.
set(BIPEDLQR_CAREX_DIR "${CMAKE_SOURCE_DIR}/../shared/reference/carex" CACHE PATH
    "Folder with the CAREX cases (carex-*.json, index.json)")

# Fixtures shared with bench/riccati: the CAREX loader and the fixed test systems.
add_library(bipedlqr_riccati_fixtures STATIC carex.cpp test_systems.cpp)
target_link_libraries(bipedlqr_riccati_fixtures
  PUBLIC bipedlqr_common
  PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(bipedlqr_riccati_fixtures PRIVATE
  BIPEDLQR_CAREX_DIR="${BIPEDLQR_CAREX_DIR}")

# The CARE oracle (Drake's SolveCAREandVerify, extended) and the γ-sweep check, for reuse by
# later tests (e.g. on the linearized biped): link bipedlqr_riccati_oracle.
add_library(bipedlqr_riccati_oracle STATIC care_oracle.cpp)
target_link_libraries(bipedlqr_riccati_oracle
  PUBLIC bipedlqr_riccati doctest::doctest
  PRIVATE LAPACKE::LAPACKE)

add_executable(test_riccati
  care_residual_test.cpp
  care_test.cpp
  carex_test.cpp
  lqr_test.cpp
  lyapunov_test.cpp)
target_link_libraries(test_riccati PRIVATE
  bipedlqr_doctest_main bipedlqr_riccati bipedlqr_riccati_oracle bipedlqr_riccati_fixtures)
# Single-threaded BLAS: deterministic results, and no spinning threads on shared CI cores.
doctest_discover_tests(test_riccati PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

add_executable(test_riccati_alloc allocation_test.cpp)
target_link_libraries(test_riccati_alloc PRIVATE
  bipedlqr_doctest_main bipedlqr_riccati bipedlqr_riccati_fixtures)
doctest_discover_tests(test_riccati_alloc PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
