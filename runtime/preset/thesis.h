// The thesis' choices in one place (Leines 2010): its SSP duration and step, its weights, its gait
// (Table 4 and its mirror), its operating torque and the fall criterion of our reproduction. The
// generic layers (gait, linearize, control, simulate, metrics, report, experiment) take every one
// of these from their caller and know nothing of the thesis; `bipedlqr reproduce` and the command
// line's defaults take them from here.
#pragma once

#include <string>

#include "runtime/experiment/experiment.h"
#include "runtime/gait/gait.h"
#include "runtime/linearize/linearize.h"
#include "runtime/model/model_registry.h"

namespace bipedlqr::thesis {

/// t_f: 90 % of a 2 s gait cycle, rounded to 0.9 s (section 2.4.1). s.
inline constexpr double kSspDuration = 0.9;
/// Δ between the regulator's samples t_k = kΔ (section 2.4.1 and chapter 4). s.
inline constexpr double kStep = 0.1;
/// R = γI with Q = I (chapter 4's reference design).
inline constexpr double kGamma = 1e-7;
/// The operating torque every gain and index of the thesis corresponds to (README, "Operating
/// torque: the thesis' sign slip"). The physical default of every command is inverse_dynamics.
inline constexpr OperatingTorque kOperatingTorque = OperatingTorque::thesis;
/// The hip height below which our reproduction counts a run as fallen, m (about 46 % of the
/// default model's standing hip height; the generic default is a fraction of each model's own).
inline constexpr double kMinHipHeight = 0.4;
/// The default model: the link table behind the thesis' results.
inline constexpr const char* kModel = "leines2010";

/// Table 4: the right-SSP conditions, joints in the thesis' order θ1…θ5 =
/// {right_knee, right_hip, left_hip, right_ankle, left_knee}:
///   q0  = [0.6632, −0.6632, 0, 0, −0.6632] rad,  qf = [0.6632, 0, 0.6632, −0.6632, −0.6632] rad,
///   qd0 = qdf = [0.03, 0.03, 0.03, −0.03, −0.03] rad/s.
gait::GaitConditions right_ssp_conditions();
/// The left SSP: gait::mirror(right_ssp_conditions()), the same numbers with joints
/// {left_knee, left_hip, right_hip, left_ankle, right_knee} (section 2.4: mirror images).
gait::GaitConditions left_ssp_conditions();
/// The conditions of "right_ssp" or "left_ssp" in that phase's coordinate order of `model`.
/// Throws InvalidArgument for another phase, or when the model's joints are not those names.
gait::GaitConditions gait_conditions(const Model& model, const std::string& phase);
/// gait::Gait(gait_conditions(model, phase), duration).
gait::Gait gait(const Model& model, const std::string& phase, double duration = kSspDuration);

/// The thesis' linearization: the thesis operating torque on the Table 6 samples every kStep.
LinearizationOptions linearization_options();
/// A simulation of the thesis' SSP: t_f = kSspDuration, Δ = kStep, interpolated samples, no
/// feed-forward, the fall criterion kMinHipHeight.
SimulationOptions simulation_options();

/// The thesis' experiment on the right SSP of `model`: Q = I, R = γI, one controller linearized at
/// t = 0 with the thesis operating torque, the Table 6 samples every Δ presented by linear
/// interpolation, no feed-forward, x(0) = x*(0), the fall criterion above.
ExperimentSpec experiment(const std::string& model = kModel, const std::string& phase = "right_ssp");

}  // namespace bipedlqr::thesis
