// The recursive Newton–Euler algorithm printed as a kernel body (internal to generator/emit).
#pragma once

#include <vector>

#include "generator/dynamics/support_phase.h"
#include "generator/emit/function_builder.h"
#include "generator/emit/kernel_model.h"

namespace bipedlqr::gen {

// The recursive Newton–Euler algorithm over the phase's links in the plane (Featherstone, Rigid
// Body Dynamics Algorithms, 2008, ch. 5; Luh, Walker & Paul 1980): outward, the acceleration of each
// link's inner joint, a_in(child) = a_in(l) + e·A_l with A_l = α_l u'_l − ω_l² u_l, u = (sin φ, −cos φ),
// u' = (cos φ, sin φ), starting from a_in = (0, g) at the stance foot (gravity as an upward
// acceleration of the ground); inward, the force each joint transmits, F_l = m_l a_c + Σ F_child,
// and its moment about the joint, N_l = I_l α_l + c_l m_l u_l × a_c + Σ (N_child + e u_l × F_child),
// which is the joint's generalized force. Locked joints are rigid (their rate is zero), the links of
// the ground body do not move. O(links) operations; α = 0 gives the bias b = C q̇ + g.
/// Returns the generalized force of each kernel coordinate (size km.n); the link quantities it
/// names are appended to `temps`.
std::vector<Expr> newton_euler(FunctionBuilder& fb, const KernelModel& km, const SupportPhase& phase,
                               bool with_acceleration, NamedTemps& temps);

}  // namespace bipedlqr::gen
