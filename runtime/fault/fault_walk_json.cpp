#include "runtime/fault/fault_walk_json.h"

#include "runtime/walk/walk_json.h"

namespace bipedlqr {

using nlohmann::json;

json mjls_report_json(const MjlsReport& m) {
  return {{"phase", m.phase},           {"at_s", m.at},
          {"brakes", m.brakes},         {"modes", m.modes},
          {"iterations", m.iterations}, {"max_residual", m.max_residual}};
}

json fault_walk_json(const FaultWalkSpec& s, const FaultWalkResult& r) {
  json j = walk_json(r.walk);
  json f;
  f["strategy"] = to_string(s.strategy);
  const DetectionOptions& d = s.detection;
  f["detection"] = {{"kind", to_string(d.kind)},
                    {"delay_s", d.delay},
                    {"period_s", d.period},
                    {"threshold_nm", d.threshold},
                    {"noise_margin", d.noise_margin},
                    {"dwell_s", d.dwell},
                    {"observer_gain", d.observer_gain},
                    {"noise_q", d.noise_q},
                    {"noise_qd", d.noise_qd},
                    {"seed", d.seed}};
  f["faults"] = json::array();
  for (const WalkFault& w : s.faults) f["faults"].push_back(to_string(w));
  f["plant_events"] = json::array();
  for (const PlantEvent& e : r.plant_events) f["plant_events"].push_back({{"time_s", e.time}, {"event", e.what}});
  f["modes"] = json::array();
  for (const ModeChange& m : r.modes)
    f["modes"].push_back({{"time_s", m.time}, {"mode", m.mode}, {"cause", m.cause}, {"controller", m.controller}});
  f["detections"] = json::array();
  for (const DetectedFault& x : r.detections)
    f["detections"].push_back({{"time_s", x.time}, {"joint", x.joint}, {"kind", to_string(x.kind)}});
  f["fault_time_s"] = r.fault_time ? json(*r.fault_time) : json(nullptr);
  f["detection_latency_s"] = r.detection_latency ? json(*r.detection_latency) : json(nullptr);
  f["detected_correctly"] = r.detected_correctly;
  f["false_alarms"] = r.false_alarms;
  f["faults_not_reached"] = r.faults_not_reached;
  f["mean_pi_position"] = r.mean_pi_position ? json(*r.mean_pi_position) : json(nullptr);
  f["worst_touchdown_error_m"] = r.worst_touchdown_error ? json(*r.worst_touchdown_error) : json(nullptr);
  f["peak_torque_nm"] = r.peak_torque;
  f["mjls"] = json::array();
  for (const MjlsReport& m : r.mjls) f["mjls"].push_back(mjls_report_json(m));
  j["fault_tolerance"] = f;
  return j;
}

}  // namespace bipedlqr
