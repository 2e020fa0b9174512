# fault: the fault-tolerant walk — faults at any time in a walk, model-based detection, the fault
# modes' controllers (per-mode LQR and Markov-jump gains), the supervisor with its brakes (composed
# with an MPC nominal controller), and the fault study.
add_library(bipedlqr_fault STATIC fault_events.cpp fault_detection.cpp mode_controllers.cpp fault_supervisor.cpp
  composed_supervisor.cpp fault_walk.cpp fault_walk_json.cpp fault_study.cpp)
find_package(Threads REQUIRED)
target_link_libraries(bipedlqr_fault PUBLIC bipedlqr_walk bipedlqr_control bipedlqr_riccati bipedlqr_plot
  nlohmann_json::nlohmann_json
  PRIVATE Threads::Threads)
