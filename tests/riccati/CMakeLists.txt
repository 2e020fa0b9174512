# Riccati/LQR tests: test_riccati (doctest, one source per runtime/riccati source) and
# test_riccati_alloc (a separate executable: it replaces the C allocator to count allocations).
#
# The CAREX data (SLICOT BB01AD + SB02OD) ship in tests/data/carex. A missing or altered file is
# a configure-time error naming it (tests/data/carex/carex_data.cmake), never a test failure or skip.
set(BIPEDLQR_CAREX_DIR "${PROJECT_SOURCE_DIR}/tests/data/carex" CACHE PATH
    "Folder with the CAREX cases (carex-*.json, index.json)")
include("${PROJECT_SOURCE_DIR}/tests/data/carex/carex_data.cmake")
bipedlqr_check_carex_data("${BIPEDLQR_CAREX_DIR}")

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
  coupled_care_test.cpp
  dare_test.cpp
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

# The configure-time check itself: the shipped data pass it, and a folder whose index lists a file
# it lacks fails it with that file's name.
set(carex_check "${PROJECT_SOURCE_DIR}/tests/data/carex/carex_data.cmake")
add_test(NAME carex_data_shipped
         COMMAND ${CMAKE_COMMAND} -DCAREX_DIR=${PROJECT_SOURCE_DIR}/tests/data/carex -P ${carex_check})
set(carex_incomplete "${CMAKE_CURRENT_BINARY_DIR}/carex_incomplete")
file(MAKE_DIRECTORY "${carex_incomplete}")
configure_file("${PROJECT_SOURCE_DIR}/tests/data/carex/index.json" "${carex_incomplete}/index.json" COPYONLY)
add_test(NAME carex_data_missing_file_named
         COMMAND ${CMAKE_COMMAND} -DCAREX_DIR=${carex_incomplete} -P ${carex_check})
set_tests_properties(carex_data_missing_file_named PROPERTIES
  PASS_REGULAR_EXPRESSION "carex_incomplete/carex-1-1[.]json[ \n]+is[ \n]+missing")
