# tvlqr: time-varying LQR and MPC along a trajectory — exact discretization of the linearizations,
# the finite-horizon tracking problem solved by the backward Riccati recursion and as one sparse KKT
# system (SuiteSparse LDL), the interior-point method for torque limits, the receding-horizon
# controller, and the schedules that simulate() runs.
add_library(bipedlqr_tvlqr STATIC discretize.cpp tracking_problem.cpp kkt_solver.cpp riccati_kkt.cpp box_qp.cpp tvlqr_design.cpp
  mpc_controller.cpp)
target_link_libraries(bipedlqr_tvlqr PUBLIC bipedlqr_control bipedlqr_linearize bipedlqr_riccati bipedlqr_simulate
  PRIVATE SuiteSparse::LDL)
