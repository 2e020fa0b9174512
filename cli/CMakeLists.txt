# bipedlqr: the command line. Its commands are a library (bipedlqr_cli) that the executable and the
# Python module (python/) share, so that both read the same options the same way.
add_library(bipedlqr_cli STATIC cli_common.cpp care_input.cpp design_args.cpp cmd_design.cpp cmd_care.cpp cmd_dare.cpp
  cmd_reproduce.cpp cmd_simulate.cpp cmd_tune.cpp cmd_walk.cpp cmd_faults.cpp cmd_gait_design.cpp experiment.cpp
  walk_args.cpp tune_args.cpp faults_args.cpp reproduce_report.cpp cmd_tvlqr.cpp mpi_study.cpp
  shard_files.cpp cmd_merge.cpp)
target_include_directories(bipedlqr_cli PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(bipedlqr_cli PUBLIC bipedlqr_model_loader bipedlqr_experiment bipedlqr_preset bipedlqr_tune
  bipedlqr_gait_design bipedlqr_walk bipedlqr_fault bipedlqr_tvlqr bipedlqr_plot bipedlqr_report CLI11::CLI11
  nlohmann_json::nlohmann_json)
if(BIPEDLQR_MPI)
  target_link_libraries(bipedlqr_cli PUBLIC bipedlqr_distributed)
  target_compile_definitions(bipedlqr_cli PUBLIC BIPEDLQR_WITH_MPI=1)
else()
  target_compile_definitions(bipedlqr_cli PUBLIC BIPEDLQR_WITH_MPI=0)
endif()
# The version a shard file records (cmd_faults.cpp).
target_compile_definitions(bipedlqr_cli PRIVATE BIPEDLQR_VERSION="${PROJECT_VERSION}")
add_executable(bipedlqr main.cpp)
target_compile_definitions(bipedlqr PRIVATE BIPEDLQR_VERSION="${PROJECT_VERSION}")
target_link_libraries(bipedlqr PRIVATE bipedlqr_cli)
