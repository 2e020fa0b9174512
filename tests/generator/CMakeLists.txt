add_executable(test_generator_dynamics test_dynamics.cpp test_thesis.cpp)
add_executable(test_generator_symbolic test_symbolic.cpp)
target_link_libraries(test_generator_symbolic PRIVATE bipedlqr_doctest_main bipedgen_core)
add_test(NAME generator.symbolic COMMAND test_generator_symbolic)
target_link_libraries(test_generator_dynamics PRIVATE bipedlqr_doctest_main bipedgen_core Eigen3::Eigen
  bipedlqr_kernels_leines2010 bipedlqr_kernels_leines2010_anatomical bipedlqr_kernels_five_link_walker)
target_compile_definitions(test_generator_dynamics PRIVATE MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
add_test(NAME generator.dynamics COMMAND test_generator_dynamics)

# The checked-in generated/ copy of the default model must be exactly what the build emits.
add_test(NAME generator.checked_in_copy_matches_build
  COMMAND ${CMAKE_COMMAND} -DEXPECTED=${PROJECT_SOURCE_DIR}/generated/leines2010
          -DACTUAL=${PROJECT_BINARY_DIR}/generated/leines2010 -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_dirs.cmake)
