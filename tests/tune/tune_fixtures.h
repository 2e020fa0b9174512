// What the tuner's tests share: the thesis' tuning problem (the right SSP), its smallest form, and
// the bytes of a result.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "runtime/model/model_registry.h"
#include "runtime/preset/thesis.h"
#include "runtime/tune/tune_report.h"
#include "runtime/tune/tuner.h"

namespace bipedlqr::tune_test {

inline std::vector<std::string> right_ssp_joints() {
  const Variant& v = find_variant(find_model("leines2010"), "right_ssp");
  return {v.coordinate_names, v.coordinate_names + v.num_q};
}

inline std::vector<tune::Scenario> default_scenarios() {
  tune::Scenario s;
  s.label = "right_ssp 0.9 s";
  s.spec = thesis::experiment();  // leines2010, right SSP, t_f = 0.9 s, Δ = 0.1 s, thesis torque
  return {s};
}

// The library has no default γ: the tests start from the thesis' (log₁₀ 10⁻⁷ = −7), the rest at
// the search space's defaults.
inline tune::WeightSpaceOptions from_thesis() {
  tune::WeightSpaceOptions o;
  o.gamma_start = std::log10(thesis::kGamma);
  return o;
}

// The smallest tuning problem of these tests: the right SSP over γ and one shared Q weight per kind.
inline tune::WeightSpace shared_q_space() {
  tune::WeightSpaceOptions wo = from_thesis();
  wo.q = tune::QGrouping::shared;
  return tune::WeightSpace(right_ssp_joints(), right_ssp_joints(), wo);
}

// Every byte of a result but its wall time: the JSON document and the history's CSV.
inline std::string result_bytes(tune::TuneResult r) {
  r.wall_time_s = 0;
  return tune::result_json(r).dump() + "\n" + tune::history_csv(r);
}

}  // namespace bipedlqr::tune_test
