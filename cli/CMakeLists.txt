# bipedlqr: the command line.
add_executable(bipedlqr main.cpp cli_common.cpp care_input.cpp cmd_design.cpp cmd_care.cpp cmd_dare.cpp cmd_reproduce.cpp
  cmd_simulate.cpp cmd_tune.cpp cmd_walk.cpp cmd_faults.cpp cmd_gait_design.cpp experiment.cpp walk_args.cpp
  reproduce_report.cpp cmd_tvlqr.cpp)
target_include_directories(bipedlqr PRIVATE "${PROJECT_SOURCE_DIR}")
target_compile_definitions(bipedlqr PRIVATE BIPEDLQR_VERSION="${PROJECT_VERSION}")
target_link_libraries(bipedlqr PRIVATE bipedlqr_model_loader bipedlqr_experiment bipedlqr_preset bipedlqr_tune bipedlqr_gait_design bipedlqr_walk bipedlqr_fault bipedlqr_tvlqr bipedlqr_plot bipedlqr_report CLI11::CLI11 nlohmann_json::nlohmann_json)
