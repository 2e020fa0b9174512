add_executable(test_walk test_impact.cpp test_locked_impact.cpp test_ground_contact.cpp test_walk.cpp)
target_link_libraries(test_walk PRIVATE bipedlqr_doctest_main bipedlqr_walk bipedlqr_preset bipedgen_core)
target_compile_definitions(test_walk PRIVATE MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
add_test(NAME walk COMMAND test_walk)
