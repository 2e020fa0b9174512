#include "cli/experiment.h"

#include <cmath>

#include "cli/cli_common.h"
#include "runtime/common/error.h"
#include "runtime/plot/line_plot.h"
#include "runtime/plot/stick_figure.h"
#include "runtime/report/trajectory_csv.h"

namespace bipedlqr::cli {

ExperimentSpec make_spec(const ExperimentArgs& a) {
  ExperimentSpec s;
  s.model = a.model;
  const Model& m = find_model(a.model);
  const Variant& v = find_variant(m, a.variant);
  s.phase = v.phase;
  s.ssp = a.ssp, s.step = a.step, s.gamma = a.gamma;
  s.torque = parse_operating_torque(a.torque);
  s.reference = gait::ParseReferenceMode(a.reference);
  s.integrator.kind = parse_integrator(a.integrator);
  s.feedforward = a.feedforward;
  if (a.torque_limit < 0) throw InvalidArgument("--torque-limit must be positive");
  if (a.torque_limit > 0) s.torque_limit = a.torque_limit;
  s.schedule = parse_list(a.schedule, "--schedule");
  if (v.kind != VariantKind::full) {
    const std::string joint = v.passive_names[0];
    if (v.num_passive != 1) throw InvalidArgument("--variant: simulate supports single-joint passive variants");
    s.faults.push_back({0.0, v.kind == VariantKind::free ? FaultKind::free : FaultKind::locked, joint, {}});
    if (v.kind == VariantKind::locked) s.controller_variant = a.variant;  // a 4-DOF design for the locked plant
  }
  if (!a.fault.empty()) {
    const auto colon = a.fault.find(':'), at = a.fault.find('@');
    if (colon == std::string::npos || at == std::string::npos || at < colon)
      throw InvalidArgument("--fault: '" + a.fault + "' is not free:<joint>@<t> or locked:<joint>@<t>");
    const std::string kind = a.fault.substr(0, colon), joint = a.fault.substr(colon + 1, at - colon - 1);
    if (kind != "free" && kind != "locked") throw InvalidArgument("--fault: kind '" + kind + "' is not free or locked");
    const double t = parse_list(a.fault.substr(at + 1), "--fault")[0];
    if (!s.faults.empty()) throw InvalidArgument("--fault: the variant already has a passive joint");
    s.faults.push_back({t, kind == "free" ? FaultKind::free : FaultKind::locked, joint, {}});
  }
  if (a.controller == "reduced") {
    if (s.faults.empty() || s.faults[0].kind != FaultKind::free)
      throw InvalidArgument("--controller reduced needs a free joint (a free variant or --fault free:<joint>@<t>)");
    s.controller_variant = s.phase + "_free_" + s.faults[0].joint;
    s.reduced = true;
  } else if (a.controller != "full") {
    throw InvalidArgument("--controller: '" + a.controller + "' is not full or reduced");
  }
  return s;
}


namespace {
std::vector<plot::Segment> pose_segments(const Variant& v, const Eigen::VectorXd& q) {
  std::vector<double> E(4 * v.num_links);
  v.link_endpoints(q.data(), nullptr, E.data());
  std::vector<plot::Segment> s;
  for (int l = 0; l < v.num_links; ++l) s.push_back(plot::Segment{{E[4 * l], E[4 * l + 1]}, {E[4 * l + 2], E[4 * l + 3]}, {}});
  return s;
}
}  // namespace

std::string trajectory_csv(const ExperimentResult& r) { return report::trajectory_csv(r.sim.trajectory); }

std::string error_plot_svg(const ExperimentResult& r, const std::string& title) {
  const auto& tr = r.sim.trajectory;
  Eigen::MatrixXd ep = metrics::PositionErrorDeg(tr), ev = metrics::VelocityErrorDegPerS(tr);
  return plot::RenderJointErrors(tr.time, ep, ev, tr.joint_names, plot::JointErrorLayout::kPanelPerJoint, title);
}

std::pair<std::string, std::string> stick_svgs(const ExperimentResult& r, const std::string& title) {
  const Variant& v = find_variant(find_model(r.spec.model), r.spec.phase);
  const auto& tr = r.sim.trajectory;
  std::vector<plot::StickFrame> frames;
  double next = 0;
  for (int i = 0; i < tr.num_samples(); ++i)
    if (tr.time[i] >= next - 1e-9) {
      frames.push_back(pose_segments(v, tr.state.row(i).head(v.num_q).transpose()));
      next += r.spec.step;
    }
  plot::StickFigureOptions so;
  so.title = title;
  const int last = tr.num_samples() - 1;
  return {plot::RenderStickSequence(frames, so),
          plot::RenderPoseComparison(pose_segments(v, tr.reference.row(last).head(v.num_q).transpose()),
                                     pose_segments(v, tr.state.row(last).head(v.num_q).transpose()), "ideal (regulator)",
                                     "simulated", so)};
}

nlohmann::json summary_json(const ExperimentResult& r) { return report::summary_json(r.sim, r.score); }

}  // namespace bipedlqr::cli
