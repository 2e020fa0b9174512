# bipedlqr_runtime: linearization, Riccati, gait, simulation, metrics, tuning.
# Headers are included as "runtime/<stage>/<file>.h": from the source tree here, from
# <prefix>/include/bipedlqr once installed (cmake/BipedlqrInstall.cmake).
add_library(bipedlqr_common INTERFACE)
target_include_directories(bipedlqr_common INTERFACE "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>"
  "$<INSTALL_INTERFACE:${BIPEDLQR_INSTALL_INCLUDEDIR}>")
target_link_libraries(bipedlqr_common INTERFACE Eigen3::Eigen)

# The compiled-in models and their variants.
add_library(bipedlqr_model STATIC model/model_registry.cpp)
# The compiled models: every link table in models/ (the top CMakeLists.txt lists them).
target_link_libraries(bipedlqr_model PUBLIC bipedlqr_common ${BIPEDLQR_MODEL_TARGETS})
target_include_directories(bipedlqr_model PRIVATE "${CMAKE_BINARY_DIR}/generated")

# Models loaded at run time: model libraries (dlopen) and link tables built into cached ones with
# this build's bipedgen, compiler, launcher and flags (runtime/model/model_cache.h).
add_library(bipedlqr_model_loader STATIC model/model_library.cpp model/model_cache.cpp model/child_process.cpp)
target_link_libraries(bipedlqr_model_loader PUBLIC bipedlqr_model PRIVATE ${CMAKE_DL_LIBS})
string(TOUPPER "${CMAKE_BUILD_TYPE}" _build_type)
target_compile_definitions(bipedlqr_model_loader PRIVATE
  BIPEDLQR_VERSION="${PROJECT_VERSION}"
  BIPEDLQR_BUILD_BIPEDGEN="$<TARGET_FILE:bipedgen>"
  BIPEDLQR_MODEL_CXX="${CMAKE_CXX_COMPILER}"
  BIPEDLQR_MODEL_CXX_ID="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  BIPEDLQR_MODEL_CXX_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER}"
  BIPEDLQR_MODEL_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_build_type}}")

# Each stage is its own subdirectory with its own library target.
foreach(stage riccati gait metrics plot linearize simulate walk report control experiment preset tune gait_design
    fault tvlqr)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt")
    add_subdirectory(${stage})
  endif()
endforeach()

if(BIPEDLQR_MPI)
  add_subdirectory(distributed)
endif()

# Every stage in one target (installed as bipedlqr::runtime).
add_library(bipedlqr_runtime INTERFACE)
target_link_libraries(bipedlqr_runtime INTERFACE bipedlqr_riccati bipedlqr_gait bipedlqr_metrics bipedlqr_plot
  bipedlqr_linearize bipedlqr_simulate bipedlqr_walk bipedlqr_report bipedlqr_control bipedlqr_experiment bipedlqr_preset
  bipedlqr_tune bipedlqr_gait_design bipedlqr_fault bipedlqr_tvlqr bipedlqr_model_loader)
