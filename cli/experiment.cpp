#include "cli/experiment.h"

#include "cli/cli_common.h"
#include "runtime/common/error.h"
#include "runtime/report/run_plots.h"
#include "runtime/report/trajectory_csv.h"

namespace bipedlqr::cli {

ExperimentSpec make_spec(const ExperimentArgs& a) {
  ExperimentSpec s;
  s.model = a.model;
  const Model& m = find_model(a.model);
  const Variant& v = find_variant(m, a.variant);
  s.phase = v.phase;
  s.gait = thesis::gait_conditions(m, s.phase);
  s.ssp = a.ssp, s.step = a.step, s.gamma = a.gamma;
  s.torque = parse_operating_torque(a.torque, "--operating-torque");
  s.reference = gait::parse_reference_mode(a.reference, "--reference");
  s.integrator.kind = parse_integrator(a.integrator, "--integrator");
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
report::PlotOptions plot_options(const ExperimentResult& r, const std::string& title) {
  report::PlotOptions o;
  o.duration = r.spec.ssp;
  o.step = r.spec.step;
  o.title = title;
  return o;
}
}  // namespace

std::string trajectory_csv(const ExperimentResult& r) { return report::trajectory_csv(r.sim.trajectory); }

std::string error_plot_svg(const ExperimentResult& r, const std::string& title) {
  return report::render_joint_errors(r.sim, plot_options(r, title));
}

std::pair<std::string, std::string> stick_svgs(const ExperimentResult& r, const std::string& title) {
  const Model& m = find_model(r.spec.model);
  const report::PlotOptions o = plot_options(r, title);
  return {report::render_stick_sequence(m, r.spec.phase, r.sim, o),
          report::render_final_pose(m, r.spec.phase, r.sim, o)};
}

nlohmann::json summary_json(const ExperimentResult& r) { return report::summary_json(r.sim, r.score); }

}  // namespace bipedlqr::cli
