// Table 6 of Leines (2010), typed in from the thesis text: the right SSP gait sampled at Δ = 0.1 s,
// t_f = 0.9 s, in rad and rad/s. The thesis prints the columns in the order θ5, θ3, θ2, θ1, θ4;
// kTable6Columns maps them to our joint order θ1…θ5 (right_knee, right_hip, left_hip, right_ankle,
// left_knee). The velocities are the backward differences of the positions, zero at t = 0.
#pragma once

namespace bipedlqr::gait::testing {

// Printed column c is joint kTable6Columns[c] of thesis::right_ssp_conditions().
inline constexpr int kTable6Columns[5] = {4, 2, 1, 0, 3};

// Rows: time, θ5, θ3, θ2, θ1, θ4, θ̇5, θ̇3, θ̇2, θ̇1, θ̇4.
inline constexpr double kTable6[10][11] = {
    {0.0, -0.6632, 0, -0.6632, 0.6632, 0, 0, 0, 0, 0, 0},
    {0.1, -0.6653, 0.0248, -0.6384, 0.6653, -0.0248, -0.0207, 0.2482, 0.2482, 0.0207, -0.2482},
    {0.2, -0.6658, 0.0863, -0.5769, 0.6658, -0.0863, -0.0052, 0.6147, 0.6147, 0.0052, -0.6147},
    {0.3, -0.6652, 0.1739, -0.4893, 0.6652, -0.1739, 0.0059, 0.8765, 0.8765, -0.0059, -0.8765},
    {0.4, -0.6639, 0.2773, -0.3859, 0.6639, -0.2773, 0.0126, 1.0336, 1.0336, -0.0126, -1.0336},
    {0.5, -0.6625, 0.3859, -0.2773, 0.6625, -0.3859, 0.0148, 1.086, 1.086, -0.0148, -1.086},
    {0.6, -0.6612, 0.4893, -0.1739, 0.6612, -0.4893, 0.0126, 1.0336, 1.0336, -0.0126, -1.0336},
    {0.7, -0.6606, 0.5769, -0.0863, 0.6606, -0.5769, 0.0059, 0.8765, 0.8765, -0.0059, -0.8765},
    {0.8, -0.6611, 0.6384, -0.0248, 0.6611, -0.6384, -0.0052, 0.6147, 0.6147, 0.0052, -0.6147},
    {0.9, -0.6632, 0.6632, 0, 0.6632, -0.6632, -0.0207, 0.2482, 0.2482, 0.0207, -0.2482},
};

// A value printed to 4 decimals equals x rounded: |x − printed| ≤ half a unit in the 4th decimal.
inline bool matches_to_4_decimals(double x, double printed) {
  return (x - printed) <= 0.5e-4 + 1e-12 && (printed - x) <= 0.5e-4 + 1e-12;
}

}  // namespace bipedlqr::gait::testing
