# bipedlqr_report: a simulated run's outputs — the trajectory CSV, the JSON summary with the
# performance index and the swing-foot error, and the SVG plots — each file written atomically, a set of files
# (output_set.h) renamed into place as a whole.
add_library(bipedlqr_report STATIC
  atomic_file.cpp
  output_set.cpp
  trajectory_csv.cpp
  run_summary.cpp
  run_plots.cpp)
target_link_libraries(bipedlqr_report PUBLIC bipedlqr_simulate bipedlqr_metrics bipedlqr_plot
  nlohmann_json::nlohmann_json)
