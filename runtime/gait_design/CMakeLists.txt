# gait_design: a gait periodic through the impact, its swing foot clearing the ground and its stance
# foot holding, optimized with NLopt's SLSQP on the generated kernels.
add_library(bipedlqr_gait_design STATIC gait_problem.cpp gait_design.cpp gait_verification.cpp limping_gait.cpp)
target_link_libraries(bipedlqr_gait_design PUBLIC bipedlqr_gait bipedlqr_model bipedlqr_walk PRIVATE NLopt::nlopt)
