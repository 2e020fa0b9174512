#include "runtime/preset/thesis.h"

#include "runtime/common/error.h"

namespace bipedlqr::thesis {

gait::GaitConditions right_ssp_conditions() {
  gait::GaitConditions c;
  c.joint_names = {"right_knee", "right_hip", "left_hip", "right_ankle", "left_knee"};
  c.q0.resize(5);
  c.qf.resize(5);
  c.qd0.resize(5);
  c.q0 << 0.6632, -0.6632, 0.0, 0.0, -0.6632;
  c.qf << 0.6632, 0.0, 0.6632, -0.6632, -0.6632;
  c.qd0 << 0.03, 0.03, 0.03, -0.03, -0.03;
  c.qdf = c.qd0;
  return c;
}

gait::GaitConditions left_ssp_conditions() { return gait::mirror(right_ssp_conditions()); }

gait::GaitConditions gait_conditions(const Model& model, const std::string& phase) {
  const Variant& v = find_variant(model, phase);
  if (phase != "left_ssp" && phase != "right_ssp")
    throw InvalidArgument("the thesis gait (Table 4) is defined for right_ssp and left_ssp, not '" + phase + "'");
  const gait::GaitConditions c = phase == "left_ssp" ? left_ssp_conditions() : right_ssp_conditions();
  try {
    return gait::reorder(c, std::vector<std::string>(v.coordinate_names, v.coordinate_names + v.num_q));
  } catch (const InvalidArgument& e) {
    throw InvalidArgument("model " + std::string(model.name) +
                          ": the thesis gait (Table 4) does not fit its joints: " + e.what());
  }
}

gait::Gait gait(const Model& model, const std::string& phase, double duration) {
  return gait::Gait(gait_conditions(model, phase), duration);
}

LinearizationOptions linearization_options() {
  LinearizationOptions o;
  o.torque = kOperatingTorque;
  o.step = kStep;
  return o;
}

SimulationOptions simulation_options() {
  SimulationOptions o;
  o.duration = kSspDuration;
  o.step = kStep;
  o.reference = gait::ReferenceMode::interpolated;
  o.min_hip_height = kMinHipHeight;
  return o;
}

ExperimentSpec experiment(const std::string& model, const std::string& phase) {
  ExperimentSpec s;
  s.model = model;
  s.phase = phase;
  s.gait = gait_conditions(find_model(model), phase);
  s.gamma = kGamma;
  s.ssp = kSspDuration;
  s.step = kStep;
  s.torque = kOperatingTorque;
  s.reference = gait::ReferenceMode::interpolated;
  s.min_hip_height = kMinHipHeight;
  return s;
}

}  // namespace bipedlqr::thesis
