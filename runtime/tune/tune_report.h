// A tuning run's outputs: the JSON document of `bipedlqr tune --json`, the CSV history of every
// evaluation and the SVG convergence plot.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "runtime/tune/tuner.h"

namespace bipedlqr::tune {

/// Keys (part of the CLI's interface; non-finite numbers are null):
///   objective_start, objective_best   the objective at the start point and at the best point
///   evaluations                        objective evaluations, the start point's included (the history's rows)
///   result, message                    NLopt's result name (of the start that found the best) and its meaning
///   algorithm                          what ran, e.g. "LN_BOBYQA", "AUGLAG(LN_BOBYQA)"
///   feasible                           the best point satisfies every constraint
///   parameters                         {name: log₁₀ value at the best point}
///   weights                            {gamma, q_diag, r_diag, state_names, input_names}: Q = diag(q_diag),
///                                      R = diag(r_diag) (γ included) of the first scenario's design
///   K                                  that design's gain, inputs × states
///   constraints                        {name: value at the best point, ≤ 0 when satisfied}
///   scenarios                          [{label, status, failure, failed_at_s, pi_position, pi_velocity,
///                                       peak_torque_nm {joint: N·m}, min_damping, term}] at the best point
///   scenarios_start                    the same at the start point
///   starts                             [{x_start, x_best, objective_best, feasible, evaluations, result, message}]
///   wall_time_s, stopped
nlohmann::json result_json(const TuneResult& result);

/// One row per evaluation: start, evaluation, the log₁₀ parameters by name, objective, the
/// constraint values by name, feasible (0/1), penalized (0/1: the objective is the failure penalty
/// of a scenario that fell or had no CARE solution). Deterministic for a deterministic run (no times).
std::string history_csv(const TuneResult& result);

/// Two panels over the evaluations of each start (log₁₀ objective): the best feasible objective so
/// far, and every evaluation as a dot. The y axes are set by the evaluations that scored a PI; the
/// ones that scored the failure penalty are red crosses in a band above the axis, labelled
/// "penalty" (and the best so far starts at the first feasible evaluation without one, unless
/// there is none). A stopped run (TuneResult::stopped) says "interrupted after N evaluations" in
/// the title and squares each start's last evaluation.
std::string convergence_svg(const TuneResult& result, const std::string& title);

}  // namespace bipedlqr::tune
