# The fault-tolerant walk: faults in a walk, detection, switching, brakes, MJLS, the study; the
# TV-LQR and the MPC as the nominal controller (on a designed gait).
add_executable(test_fault test_fault_events.cpp test_fault_walk.cpp test_fault_walk_nominal.cpp test_fault_study.cpp)
target_link_libraries(test_fault PRIVATE bipedlqr_doctest_main bipedlqr_fault bipedlqr_preset bipedlqr_gait_design)
add_test(NAME fault COMMAND test_fault)
