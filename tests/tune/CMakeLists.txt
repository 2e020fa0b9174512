add_executable(test_tune test_tune.cpp test_differential_evolution.cpp test_tune_generations.cpp)
target_link_libraries(test_tune PRIVATE bipedlqr_doctest_main bipedlqr_tune bipedlqr_preset)
# The convergence plot is rendered with rsvg-convert (Debian librsvg2-bin), found here; if it is
# missing the test still builds and fails saying so. The SVG and PNG files are kept for inspection.
find_program(BIPEDLQR_RSVG_CONVERT rsvg-convert)
set(tune_rsvg_convert "${BIPEDLQR_RSVG_CONVERT}")
if(NOT BIPEDLQR_RSVG_CONVERT)
  message(WARNING "rsvg-convert not found: test_tune will fail (install librsvg2-bin)")
  set(tune_rsvg_convert "")
endif()
set(tune_output_dir "${CMAKE_CURRENT_BINARY_DIR}/tune_output")
file(MAKE_DIRECTORY "${tune_output_dir}")
target_compile_definitions(test_tune PRIVATE
  BIPEDLQR_RSVG_CONVERT="${tune_rsvg_convert}"
  BIPEDLQR_TEST_OUTPUT_DIR="${tune_output_dir}")
add_test(NAME tune COMMAND test_tune)
