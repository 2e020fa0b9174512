# TV-LQR: the exact discretization, the tracking problem by recursion and by the sparse KKT system,
# and the design along the biped's gait.
add_executable(test_tvlqr test_discretize.cpp test_tracking_problem.cpp test_box_qp.cpp test_riccati_kkt.cpp test_mpc.cpp test_tvlqr_design.cpp)
target_link_libraries(test_tvlqr PRIVATE bipedlqr_doctest_main bipedlqr_tvlqr bipedlqr_preset bipedlqr_experiment)
add_test(NAME tvlqr COMMAND test_tvlqr)
