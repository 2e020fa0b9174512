# The fault-tolerant walk: faults in a walk, detection, switching, brakes, MJLS, the study.
add_executable(test_fault test_fault_events.cpp test_fault_walk.cpp test_fault_study.cpp)
target_link_libraries(test_fault PRIVATE bipedlqr_doctest_main bipedlqr_fault bipedlqr_preset)
add_test(NAME fault COMMAND test_fault)
