// One start of a tuning run as JSON, for starts run apart (on other processes) and assembled by
// assemble_tuning, and one evaluation, for a generation evaluated apart: written and read back to
// the bit.
#pragma once

#include <nlohmann/json.hpp>

#include "runtime/tune/tuner.h"

namespace bipedlqr::tune {

/// Keys (doubles are JSON numbers, the non-finite ones "nan", "inf", "-inf"; report::json_exact):
///   start, algorithm, stopped
///   outcome      {x_start, x_best, objective_best, feasible, evaluations, nlopt_code, result, message}
///   history      [{evaluation, x, objective, constraints, feasible, penalized}] (their start is start)
///   best         null, or the Evaluation at outcome.x_best: {objective, constraints, constraint_names,
///                scenarios: [{label, status, failure, failed_at, pi_position, pi_velocity, term,
///                peak_torque {joint: N·m}, min_damping, K (rows), state_names, input_names, q_diag,
///                r_diag, penalized}]}
nlohmann::json start_result_json(const StartResult& result);

/// The StartResult start_result_json wrote, for assemble_tuning on `plan`. Throws InvalidArgument
/// naming the key ("history[2].objective") for a key missing or a value of the wrong type, and for
/// a result of another run: its start not one of the plan's, its x_start not the plan's x0, or
/// points or constraints of other sizes than the plan's.
StartResult start_result_from_json(const nlohmann::json& json, const TunePlan& plan);

/// One Evaluation, as start_result_json's "best".
nlohmann::json evaluation_json(const Evaluation& evaluation);
/// The Evaluation evaluation_json wrote. Throws InvalidArgument naming the key, or for constraints
/// of another count than the plan's.
Evaluation evaluation_from_json(const nlohmann::json& json, const TunePlan& plan);

}  // namespace bipedlqr::tune
