# A ten-link tree (data/tree10.toml) with one free and one locked variant per phase, in two
# namespaces: large and branched enough for the Newton–Euler form and the subtree sums through T.
bipedlqr_generate_kernels(bipedlqr_kernels_test_tree10_free
  MODEL "${CMAKE_CURRENT_SOURCE_DIR}/data/tree10.toml"
  OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/generated/tree10-free"
  SINGLE_JOINT_VARIANTS OFF PASSIVE left_knee NAMESPACE tree10_free)
bipedlqr_generate_kernels(bipedlqr_kernels_test_tree10_locked
  MODEL "${CMAKE_CURRENT_SOURCE_DIR}/data/tree10.toml"
  OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/generated/tree10-locked"
  SINGLE_JOINT_VARIANTS OFF PASSIVE right_shoulder LOCKED NAMESPACE tree10_locked)
add_executable(test_generator_dynamics test_dynamics.cpp test_thesis.cpp test_variants.cpp
  test_transition_kernels.cpp)
add_executable(test_generator_symbolic test_symbolic.cpp)
target_link_libraries(test_generator_symbolic PRIVATE bipedlqr_doctest_main bipedgen_core)
add_test(NAME generator.symbolic COMMAND test_generator_symbolic)
target_link_libraries(test_generator_dynamics PRIVATE bipedlqr_doctest_main bipedgen_core Eigen3::Eigen
  bipedlqr_kernels_leines2010 bipedlqr_kernels_leines2010_anatomical bipedlqr_kernels_five_link_walker
  bipedlqr_kernels_test_tree10_free bipedlqr_kernels_test_tree10_locked)
target_compile_definitions(test_generator_dynamics PRIVATE MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_test(NAME generator.dynamics COMMAND test_generator_dynamics)

# The checked-in generated/ copy of the default model must be exactly what the build emits.
add_test(NAME generator.checked_in_copy_matches_build
  COMMAND ${CMAKE_COMMAND} -DEXPECTED=${PROJECT_SOURCE_DIR}/generated/leines2010
          -DACTUAL=${PROJECT_BINARY_DIR}/generated/leines2010 -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_dirs.cmake)

# --symbolic-parameters, on a copy of the default model under another name.
bipedlqr_generate_kernels(bipedlqr_kernels_test_symbolic
  MODEL "${CMAKE_CURRENT_SOURCE_DIR}/data/leines2010-symbolic.toml"
  OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/generated/leines2010-symbolic"
  SINGLE_JOINT_VARIANTS OFF SYMBOLIC_PARAMETERS)
add_executable(test_generator_symbolic_parameters test_symbolic_parameters.cpp)
target_link_libraries(test_generator_symbolic_parameters PRIVATE bipedlqr_doctest_main bipedgen_core
  bipedlqr_kernels_test_symbolic bipedlqr_kernels_leines2010)
target_compile_definitions(test_generator_symbolic_parameters PRIVATE MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
add_test(NAME generator.symbolic_parameters COMMAND test_generator_symbolic_parameters)

# The inline sin/cos of the emitted kernels (sin_cos.h of the default model), against the default
# model generated with --libm-trig into another namespace and linked into the same test.
bipedlqr_generate_kernels(bipedlqr_kernels_test_libm_trig
  MODEL "${PROJECT_SOURCE_DIR}/models/leines2010.toml"
  OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/generated/leines2010_libm_trig"
  SINGLE_JOINT_VARIANTS OFF NAMESPACE leines2010_libm_trig LIBM_TRIG)
add_executable(test_generator_sin_cos test_sin_cos.cpp)
target_link_libraries(test_generator_sin_cos PRIVATE bipedlqr_doctest_main bipedlqr_kernels_leines2010
  bipedlqr_kernels_test_libm_trig)
add_test(NAME generator.sin_cos COMMAND test_generator_sin_cos)
# ... and compiled with -ffast-math, where it must fall back to std::sin / std::cos.
add_executable(test_generator_sin_cos_fast_math test_sin_cos_fast_math.cpp)
target_link_libraries(test_generator_sin_cos_fast_math PRIVATE bipedlqr_doctest_main bipedlqr_kernels_leines2010)
target_compile_options(test_generator_sin_cos_fast_math PRIVATE -ffast-math)
add_test(NAME generator.sin_cos_fast_math COMMAND test_generator_sin_cos_fast_math)

# The unrolled LDLᵀ emitter on its own: its printed code, interpreted, on SPD patterns with structural zeros.
add_executable(test_generator_unrolled_ldlt test_unrolled_ldlt.cpp)
target_link_libraries(test_generator_unrolled_ldlt PRIVATE bipedlqr_doctest_main bipedgen_core)
add_test(NAME generator.unrolled_ldlt COMMAND test_generator_unrolled_ldlt)

# Link-table validation: every bad table names file:line:field.
add_executable(test_generator_link_table test_link_table.cpp)
target_link_libraries(test_generator_link_table PRIVATE bipedlqr_doctest_main bipedgen_core)
target_compile_definitions(test_generator_link_table PRIVATE MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
add_test(NAME generator.link_table COMMAND test_generator_link_table "--test-case-exclude=link table: large*")
# Validation of a large table is linear: 10 001 links take well under a second (they took 423 s).
add_test(NAME generator.link_table_large COMMAND test_generator_link_table "--test-case=link table: large*")
set_tests_properties(generator.link_table_large PROPERTIES TIMEOUT 60)

# The bipedgen command line on bad input (nothing written) and its determinism.
add_executable(test_generator_bipedgen_cli test_bipedgen_cli.cpp)
target_link_libraries(test_generator_bipedgen_cli PRIVATE bipedlqr_doctest_main)
add_dependencies(test_generator_bipedgen_cli bipedgen)
target_compile_definitions(test_generator_bipedgen_cli PRIVATE
  BIPEDGEN_EXE="$<TARGET_FILE:bipedgen>"
  MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  CONSUMER_DIR="${PROJECT_SOURCE_DIR}/tests/consumer"
  WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/bipedgen_cli")
add_test(NAME generator.bipedgen_cli COMMAND test_generator_bipedgen_cli)

# Hostile input that bipedgen accepts gives code that compiles (with the compiler of this build).
add_executable(test_generator_generated_output test_generated_output.cpp)
target_link_libraries(test_generator_generated_output PRIVATE bipedlqr_doctest_main)
add_dependencies(test_generator_generated_output bipedgen)
target_compile_definitions(test_generator_generated_output PRIVATE
  BIPEDGEN_EXE="$<TARGET_FILE:bipedgen>"
  CXX_COMPILER="${CMAKE_CXX_COMPILER}"
  CONSUMER_DIR="${PROJECT_SOURCE_DIR}/tests/consumer"
  WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/generated_output")
add_test(NAME generator.generated_output COMMAND test_generator_generated_output)
set_tests_properties(generator.generated_output PROPERTIES TIMEOUT 600)

# A downstream project (tests/consumer) generates and compiles the kernels of its own link table
# with bipedlqr_generate_kernels and an out-of-tree bipedgen, at -Wall -Wextra -Werror -std=c++17.
# MODE installed: the same project against `cmake --install` of this build, via find_package.
foreach(mode build reconfigure installed)
  set(name generator.consumer)
  if(NOT mode STREQUAL "build")
    set(name generator.consumer_${mode})
  endif()
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/tests/consumer
    -DBINARY_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-${mode}
    -DBIPEDGEN_EXECUTABLE=$<TARGET_FILE:bipedgen>
    -DBIPEDLQR_CMAKE_DIR=${PROJECT_SOURCE_DIR}/cmake
    -DBIPEDLQR_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DCXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
    -DMODE=${mode}
    -P ${PROJECT_SOURCE_DIR}/tests/consumer/run_consumer.cmake)
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 LABELS consumer)
endforeach()

# Passive sets of more than one joint (bipedgen --passive left_knee,right_hip [--locked]).
bipedlqr_generate_kernels(bipedlqr_kernels_test_multi_free
  MODEL "${CMAKE_CURRENT_SOURCE_DIR}/data/leines2010-multi-free.toml"
  OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/generated/leines2010-multi-free"
  SINGLE_JOINT_VARIANTS OFF PASSIVE left_knee,right_hip)
bipedlqr_generate_kernels(bipedlqr_kernels_test_multi_locked
  MODEL "${CMAKE_CURRENT_SOURCE_DIR}/data/leines2010-multi-locked.toml"
  OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/generated/leines2010-multi-locked"
  SINGLE_JOINT_VARIANTS OFF PASSIVE left_knee,right_hip LOCKED)
add_executable(test_generator_multi_passive test_multi_passive.cpp)
target_link_libraries(test_generator_multi_passive PRIVATE bipedlqr_doctest_main Eigen3::Eigen
  bipedlqr_kernels_test_multi_free bipedlqr_kernels_test_multi_locked)
add_test(NAME generator.multi_passive COMMAND test_generator_multi_passive)

# Generated code is compiled with -Werror in this build: every variant must be warning-free.
foreach(t bipedlqr_kernels_test_symbolic bipedlqr_kernels_test_multi_free bipedlqr_kernels_test_multi_locked
          bipedlqr_kernels_test_libm_trig bipedlqr_kernels_test_tree10_free bipedlqr_kernels_test_tree10_locked)
  target_compile_options(${t} PRIVATE -Werror -Wshadow -Wconversion -Wpedantic)
endforeach()
