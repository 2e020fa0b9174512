add_executable(test_tune test_tune.cpp)
target_link_libraries(test_tune PRIVATE bipedlqr_doctest_main bipedlqr_tune bipedlqr_preset)
add_test(NAME tune COMMAND test_tune)
