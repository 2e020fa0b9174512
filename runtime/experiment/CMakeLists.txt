# bipedlqr_experiment: design + simulate + score, the unit of every command and of the tuner.
add_library(bipedlqr_experiment STATIC experiment.cpp experiment_json.cpp)
target_link_libraries(bipedlqr_experiment PUBLIC bipedlqr_control bipedlqr_tvlqr bipedlqr_metrics bipedlqr_report)
