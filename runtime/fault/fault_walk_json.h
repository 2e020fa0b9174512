// The JSON of a fault-tolerant walk: the walk's own document (runtime/walk/walk_json.h) with a
// "fault_tolerance" object beside it — what `bipedlqr walk --json` prints for a fault walk.
#pragma once

#include <nlohmann/json.hpp>

#include "runtime/fault/fault_walk.h"

namespace bipedlqr {

/// walk_json(result.walk) plus fault_tolerance: strategy, detection {kind, delay_s, period_s,
/// threshold_nm, noise_margin, dwell_s, observer_gain, noise_q, noise_qd, seed}, faults (their text),
/// plant_events [{time_s, event}], modes [{time_s, mode, cause}], detections [{time_s, joint, kind}],
/// fault_time_s, detection_latency_s (null unless detected), detected_correctly, false_alarms,
/// faults_not_reached, mean_pi_position, worst_touchdown_error_m, peak_torque_nm, mjls [{phase, at_s,
/// brakes, modes, iterations, max_residual}] (the coupled Riccati solves of an MJLS strategy).
nlohmann::json fault_walk_json(const FaultWalkSpec& spec, const FaultWalkResult& result);
/// One coupled Riccati solve: phase, at_s, brakes, modes, iterations, max_residual.
nlohmann::json mjls_report_json(const MjlsReport& report);

}  // namespace bipedlqr
