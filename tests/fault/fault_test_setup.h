// The walk the fault tests run: the default model's thesis gait, 4 steps, its controller at γ = 1e-7
// (the physical operating torque, no feed-forward: `bipedlqr walk`'s defaults), touchdown by event and the impact map.
#pragma once

#include "runtime/fault/fault_walk.h"
#include "runtime/preset/thesis.h"

namespace bipedlqr::testing {

inline FaultWalkSpec fault_walk_spec(int steps = 4) {
  FaultWalkSpec s;
  s.walk.step = thesis::experiment();
  s.walk.step.torque = OperatingTorque::inverse_dynamics;
  s.walk.steps = steps;
  return s;
}

}  // namespace bipedlqr::testing
