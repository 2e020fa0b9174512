# Tests of the gait, metrics and plot stages: one doctest executable per library.
add_executable(test_gait
  path_polynomial_test.cpp
  gait_test.cpp
  gait_samples_test.cpp
  reference_test.cpp
  gait_file_test.cpp
  bezier_gait_test.cpp)
target_link_libraries(test_gait PRIVATE bipedlqr_gait bipedlqr_preset bipedlqr_doctest_main)
target_compile_definitions(test_gait PRIVATE GAIT_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
doctest_discover_tests(test_gait)

# test_metrics and test_plot need their libraries, which runtime/CMakeLists.txt adds when its stage
# list names metrics and plot.
if(TARGET bipedlqr_metrics)
  add_executable(test_metrics
    trajectory_test.cpp
    performance_index_test.cpp)
  target_link_libraries(test_metrics PRIVATE bipedlqr_metrics bipedlqr_preset bipedlqr_gait bipedlqr_doctest_main)
  doctest_discover_tests(test_metrics)
endif()

if(TARGET bipedlqr_plot)
  # Every SVG is rendered with rsvg-convert (Debian librsvg2-bin). If it is missing the tests still
  # build, and fail with a message saying so.
  find_program(BIPEDLQR_RSVG_CONVERT rsvg-convert)
  set(rsvg_convert "${BIPEDLQR_RSVG_CONVERT}")
  if(NOT BIPEDLQR_RSVG_CONVERT)
    message(WARNING "rsvg-convert not found: test_plot will fail (install librsvg2-bin)")
    set(rsvg_convert "")
  endif()
  add_executable(test_plot
    svg_test.cpp
    line_plot_test.cpp
    stick_figure_test.cpp
    walk_figure_test.cpp)
  target_link_libraries(test_plot PRIVATE bipedlqr_plot bipedlqr_preset bipedlqr_gait bipedlqr_doctest_main)
  # The SVGs and PNGs are kept here for inspection.
  set(plot_output_dir "${CMAKE_CURRENT_BINARY_DIR}/plot_output")
  file(MAKE_DIRECTORY "${plot_output_dir}")
  target_compile_definitions(test_plot PRIVATE
    BIPEDLQR_RSVG_CONVERT="${rsvg_convert}"
    BIPEDLQR_TEST_OUTPUT_DIR="${plot_output_dir}")
  doctest_discover_tests(test_plot)

  # The walk animation played by headless Chromium (Debian chromium, a test dependency:
  # scripts/setup-deps.sh --test). If it is missing the test still builds, and fails saying so.
  find_program(BIPEDLQR_CHROMIUM NAMES chromium chromium-browser)
  set(chromium "${BIPEDLQR_CHROMIUM}")
  if(NOT BIPEDLQR_CHROMIUM)
    message(WARNING "chromium not found: plot.walk_animation_in_chromium will fail (run scripts/setup-deps.sh --test)")
    set(chromium "")
  endif()
  add_executable(test_plot_browser walk_animation_browser_test.cpp)
  target_link_libraries(test_plot_browser PRIVATE bipedlqr_plot bipedlqr_doctest_main)
  target_compile_definitions(test_plot_browser PRIVATE
    BIPEDLQR_CHROMIUM="${chromium}"
    BIPEDLQR_TEST_OUTPUT_DIR="${plot_output_dir}")
  add_test(NAME plot.walk_animation_in_chromium COMMAND test_plot_browser)
  set_tests_properties(plot.walk_animation_in_chromium PROPERTIES TIMEOUT 60 LABELS browser)
endif()
