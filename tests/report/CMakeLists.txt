# test_report: the trajectory CSV, the JSON summary and the SVG plots of simulated runs. Every SVG is
# rendered with rsvg-convert (Debian librsvg2-bin), found here; if it is missing the test still
# builds and fails saying so.
find_program(BIPEDLQR_RSVG_CONVERT rsvg-convert)
set(report_rsvg_convert "${BIPEDLQR_RSVG_CONVERT}")
if(NOT BIPEDLQR_RSVG_CONVERT)
  message(WARNING "rsvg-convert not found: test_report will fail (install librsvg2-bin)")
  set(report_rsvg_convert "")
endif()
add_executable(test_report test_report.cpp)
target_link_libraries(test_report PRIVATE bipedlqr_doctest_main bipedlqr_preset bipedlqr_report bipedlqr_linearize bipedlqr_riccati)
# The CSV, JSON, SVG and PNG files are kept here for inspection.
set(report_output_dir "${CMAKE_CURRENT_BINARY_DIR}/report_output")
file(MAKE_DIRECTORY "${report_output_dir}")
target_compile_definitions(test_report PRIVATE
  BIPEDLQR_RSVG_CONVERT="${report_rsvg_convert}"
  BIPEDLQR_TEST_OUTPUT_DIR="${report_output_dir}")
add_test(NAME report COMMAND test_report)

# test_output_set: sets of output files put in place as a whole, failures and killed writers.
add_executable(test_output_set test_output_set.cpp)
target_link_libraries(test_output_set PRIVATE bipedlqr_doctest_main bipedlqr_report)
target_compile_definitions(test_output_set PRIVATE BIPEDLQR_TEST_OUTPUT_DIR="${report_output_dir}")
add_test(NAME output_set COMMAND test_output_set)
