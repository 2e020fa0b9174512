# bipedlqr_tune: NLopt (and differential evolution) tuning of the LQR weights (γ, Q, R) against the performance index.
add_library(bipedlqr_tune STATIC weight_space.cpp objective.cpp differential_evolution.cpp tuner.cpp tune_report.cpp start_result_json.cpp)
find_package(Threads REQUIRED)
target_link_libraries(bipedlqr_tune PUBLIC bipedlqr_experiment NLopt::nlopt Threads::Threads
  PRIVATE bipedlqr_plot nlohmann_json::nlohmann_json)
