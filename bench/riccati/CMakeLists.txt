# bench_riccati: our CARE solver beside bare LAPACK dgees and SLICOT SB02MD/SB02OD, called from
# the same binary on the same matrices. SLICOT (Debian libslicot-dev, Fortran ABI) is a
# bench-only dependency: without it the benchmark still builds, without the SLICOT columns.
find_library(BIPEDLQR_SLICOT_LIBRARY NAMES slicot)
find_library(BIPEDLQR_GFORTRAN_LIBRARY NAMES gfortran libgfortran.so.5
             PATHS /usr/lib/x86_64-linux-gnu /usr/lib/gcc/x86_64-linux-gnu/12)
mark_as_advanced(BIPEDLQR_SLICOT_LIBRARY BIPEDLQR_GFORTRAN_LIBRARY)

# The CAREX loader and the test systems come from tests/riccati; build them here when the tests
# are not configured.
if(NOT TARGET bipedlqr_riccati_fixtures)
  set(BIPEDLQR_CAREX_DIR "${PROJECT_SOURCE_DIR}/tests/data/carex" CACHE PATH
      "Folder with the CAREX cases (carex-*.json, index.json)")
  include("${PROJECT_SOURCE_DIR}/tests/data/carex/carex_data.cmake")
  bipedlqr_check_carex_data("${BIPEDLQR_CAREX_DIR}")
  add_library(bipedlqr_riccati_fixtures STATIC
    ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/riccati/carex.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/../../tests/riccati/test_systems.cpp)
  target_link_libraries(bipedlqr_riccati_fixtures
    PUBLIC bipedlqr_common
    PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(bipedlqr_riccati_fixtures PRIVATE
    BIPEDLQR_CAREX_DIR="${BIPEDLQR_CAREX_DIR}")
endif()

add_executable(bench_riccati bench_riccati.cpp)
target_link_libraries(bench_riccati PRIVATE bipedlqr_riccati bipedlqr_riccati_fixtures
                      LAPACKE::LAPACKE nlohmann_json::nlohmann_json)
if(BIPEDLQR_SLICOT_LIBRARY AND BIPEDLQR_GFORTRAN_LIBRARY)
  message(STATUS "bench_riccati: SLICOT peers from ${BIPEDLQR_SLICOT_LIBRARY}")
  target_compile_definitions(bench_riccati PRIVATE BIPEDLQR_HAVE_SLICOT=1)
  target_link_libraries(bench_riccati PRIVATE ${BIPEDLQR_SLICOT_LIBRARY}
                        ${BIPEDLQR_GFORTRAN_LIBRARY})
else()
  message(STATUS "bench_riccati: SLICOT or libgfortran not found, building without SLICOT peers")
endif()
