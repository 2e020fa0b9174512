// The kernel's model in the body frame (internal to generator/emit). With φ = T q, ω = T q̇, α = T q̈
// the absolute angles, rates and accelerations of the bodies (kernel_model.h; T is the unimodular
// 0/1 matrix of joint paths from the stance foot), the joint-space model D q̈ + b = τ is
//   D = Tᵀ M T,  b = Tᵀ b_body,  i.e.  T⁻ᵀ τ = M α + b_body,
// with M and b_body summed over the links of each body from the phase's couplings (support_phase.h):
//   M_GH = Σ_{g∈G, h∈H} K_gh cos(φ_g − φ_h),  b_body_G = Σ_{g∈G} (Σ_h K_gh sin(φ_g − φ_h) ω_H(h)² + G_g sin φ_g).
// For bodies of one link each off-diagonal entry of M is a single K·cos(φ_g − φ_h) (zero between
// branches), the form of thesis eq. 9–16; in q every entry would be a sum over the links beyond a
// joint. The kernels are printed in this frame, and the joint-space ones map it back through T by
// subtree sums, so no expression grows beyond the couplings of related bodies.
#pragma once

#include <vector>

#include "generator/dynamics/support_phase.h"
#include "generator/emit/kernel_model.h"
#include "generator/symbolic/trig_poly.h"

namespace bipedlqr::gen {

class BodyFrame {
 public:
  /// phase and km must outlive the BodyFrame; km must be a kernel model of phase.
  BodyFrame(const SupportPhase& phase, const KernelModel& km);

  /// ∂p/∂φ_h = Σ_k (T⁻¹)_kh ∂p/∂q_k.
  sym::TrigPoly diff_angle(const sym::TrigPoly& p, int h) const;
  /// ∂p/∂q_k, k a kernel coordinate.
  sym::TrigPoly diff_coordinate(const sym::TrigPoly& p, int k) const;
  /// ∂M/∂q_k, n×n row-major. M_GH depends on φ_G − φ_H alone, and φ_G moves with q_k when body G
  /// lies beyond joint k, so only the entries with exactly one of G, H beyond k are non-zero.
  std::vector<sym::TrigPoly> mass_partial(int k) const;
  /// Whether body G lies beyond joint k (k is G or an ancestor of G).
  bool beyond(int G, int k) const { return beyond_[G * km_.n + k]; }
  /// α_k as a polynomial variable.
  sym::TrigPoly alpha(int k) const;
  /// The polynomial variable of ω_k.
  int omega_var(int k) const;

  std::vector<sym::TrigPoly> M;  ///< n×n row-major (n = km.n)
  std::vector<sym::TrigPoly> b;  ///< b_body, in ω (gravity included)
  std::vector<sym::TrigPoly> g;  ///< gravity part of b_body: Σ_{g∈G} G_g sin φ_g
  /// Christoffel matrix in the body frame, C_GH = Σ_K Γ_GHK ω_K (Ṁ − 2C skew), n×n row-major.
  std::vector<sym::TrigPoly> C;
  sym::TrigPoly kinetic_energy;  ///< ½ ωᵀ M ω

 private:
  const SupportPhase& phase_;
  const KernelModel& km_;
  const sym::TrigSpace& S_;
  std::vector<bool> beyond_;
};

}  // namespace bipedlqr::gen
