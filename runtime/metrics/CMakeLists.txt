# bipedlqr_metrics: the recorded Trajectory, the performance index (thesis eq. 35), peak errors.
add_library(bipedlqr_metrics STATIC
  trajectory.cpp
  performance_index.cpp)
# The step grid t_k = kΔ is the gait's (gait_samples.h).
target_link_libraries(bipedlqr_metrics PUBLIC bipedlqr_common bipedlqr_gait)
