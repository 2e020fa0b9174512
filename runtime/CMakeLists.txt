# bipedlqr_runtime: linearization, Riccati, gait, simulation, metrics, tuning.
add_library(bipedlqr_common INTERFACE)
target_include_directories(bipedlqr_common INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/..")
target_link_libraries(bipedlqr_common INTERFACE Eigen3::Eigen)

# The compiled-in models and their variants.
add_library(bipedlqr_model STATIC model/model_registry.cpp)
# The compiled models: every link table in models/ (the top CMakeLists.txt lists them).
target_link_libraries(bipedlqr_model PUBLIC bipedlqr_common ${BIPEDLQR_MODEL_TARGETS})
target_include_directories(bipedlqr_model PRIVATE "${CMAKE_BINARY_DIR}/generated")

# Each stage is its own subdirectory with its own library target.
foreach(stage riccati gait metrics plot linearize simulate report control experiment preset tune)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt")
    add_subdirectory(${stage})
  endif()
endforeach()
