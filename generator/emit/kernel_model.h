// The per-variant setup shared by the kernel emitters: one variant's restriction of a support phase
// to the coordinates its kernels take (internal to generator/emit). Locked joints become run-time
// angles p[·] with zero velocity and acceleration; free joints stay coordinates without a motor. It
// also groups the links into the bodies of the body frame (body_frame.h), whose tree the kernels
// walk to map body-frame results back to joint coordinates.
#pragma once

#include <string>
#include <vector>

#include "generator/dynamics/support_phase.h"
#include "generator/emit/kernel_emitter.h"
#include "generator/model/link_table.h"

namespace bipedlqr::gen {

struct KernelModel {
  const SupportPhase* phase = nullptr;
  int n = 0, m = 0;                     // kernel coordinates, inputs
  std::vector<int> coord;               // kernel coordinate → phase coordinate
  std::vector<int> kernel_of;           // phase coordinate → kernel coordinate or −1
  std::vector<int> lock_of;             // phase coordinate → lock-angle index or −1
  std::vector<int> input_coord;         // input k → kernel coordinate it drives
  std::vector<std::string> angle_text;  // phase coordinate → C++ spelling
  std::vector<double> subst_value;      // substitution for polynomial variables
  std::vector<bool> subst;
  std::vector<bool> locked_rate;  // the q̇, q̈ variables of locked joints (zero)
  int num_lock = 0;
  // The body frame. A body is a group of links joined by locked joints; body k is the one whose
  // inner joint is kernel coordinate k, so its absolute angle is φ_k = Σ_j T_kj q_j plus the locked
  // angles on its way (T_kj = 1 when coordinate j is on the path from the stance foot to body k,
  // else 0; T is unimodular) and q̇_k = ω_k − ω_inner. body_parent[k] is the body inward of body k
  // (−1: the ground).
  std::vector<int> body_parent;
  std::vector<std::vector<int>> body_children;
  std::vector<int> body_order;          // parents before children
  std::vector<int> body_of_link;        // phase link → its body, −1 for the ground (locked to the stance foot)
  std::vector<std::string> body_links;  // the links of each body, for comments
};

/// The kernel model of `spec` on `phase` (a phase derived from `table`); it points at `phase`, which
/// must outlive it. Link parameters are folded into numbers unless options.symbolic_parameters.
/// Throws std::invalid_argument when the passive set names an unknown joint or one that is not a
/// coordinate of this phase, lists a joint twice, is empty for a free or locked variant, or holds
/// every joint of the phase.
KernelModel make_kernel_model(const LinkTable& table, const SupportPhase& phase, const VariantSpec& spec,
                              const EmitOptions& options);

}  // namespace bipedlqr::gen
