# bipedlqr_gait: cubic path polynomials (thesis eq. 2–4), Table 4 conditions, mirror, sampling at the
# step instants (Table 6) and the regulator's reference r(t).
add_library(bipedlqr_gait STATIC
  path_polynomial.cpp
  gait.cpp
  gait_samples.cpp
  reference.cpp
  gait_file.cpp)
target_link_libraries(bipedlqr_gait PUBLIC bipedlqr_common PRIVATE tomlplusplus::tomlplusplus)
