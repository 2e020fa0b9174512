find_program(RSVG_CONVERT rsvg-convert)
if(NOT RSVG_CONVERT)
  set(RSVG_CONVERT "rsvg-convert-not-found-install-librsvg2-bin")
endif()
add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE bipedlqr_doctest_main nlohmann_json::nlohmann_json)
add_dependencies(test_cli bipedlqr)
target_compile_definitions(test_cli PRIVATE BIPEDLQR_EXE="$<TARGET_FILE:bipedlqr>" WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work"
  RSVG_CONVERT="${RSVG_CONVERT}" BIPEDLQR_CAREX_DIR="${BIPEDLQR_CAREX_DIR}"
  GAIT_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/gait/data")
add_test(NAME cli COMMAND test_cli)
