// The kernel's model in the body frame (internal to generator/emit). With φ = T q, ω = T q̇, α = T q̈
// the absolute angles, rates and accelerations of the bodies (kernel_model.h; T is the unimodular
// 0/1 matrix of joint paths from the stance foot),
//   M(q) = T⁻ᵀ D T⁻¹,  b_body(q, ω) = T⁻ᵀ b,  so that  T⁻ᵀ τ = M α + b_body.
// The kernels are printed in this frame because it is far more compact: for bodies of one link each
// off-diagonal entry of M is a single K·cos(φ_g − φ_h) (zero between branches) and
// b_body_g = Σ_h K_gh sin(φ_g − φ_h) ω_h² + gravity, the form of thesis eq. 9–16, where in q every
// entry is a sum over the links beyond a joint. All of it is exact TrigPoly arithmetic on the derived
// model ((T⁻ᵀ f)_g = f_g − Σ_{c child of g} f_c; q̇_k = ω_k − ω_inner(k)), so a kernel printed from it
// computes the same function as one printed from D and b.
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

  /// Locked joints' rates set to zero.
  sym::TrigPoly kernel(const sym::TrigPoly& p) const;
  /// q̇, q̈ replaced by the body rates ω, α.
  sym::TrigPoly rates(const sym::TrigPoly& p0) const;
  /// (T⁻ᵀ f)_g for a vector f over the kernel coordinates.
  sym::TrigPoly force(const std::vector<sym::TrigPoly>& f, int g) const;
  /// ∂p/∂φ_h = Σ_k (T⁻¹)_kh ∂p/∂q_k.
  sym::TrigPoly diff_angle(const sym::TrigPoly& p, int h) const;
  /// α_k as a polynomial variable.
  sym::TrigPoly alpha(int k) const;
  /// The polynomial variable of ω_k.
  int omega_var(int k) const;

  std::vector<sym::TrigPoly> M;  ///< n×n row-major (n = km.n)
  std::vector<sym::TrigPoly> b;  ///< b_body, in ω

 private:
  const SupportPhase& phase_;
  const KernelModel& km_;
  const sym::TrigSpace& S_;
  std::vector<sym::TrigPoly> rate_w_, rate_a_;  // q̇_k, q̈_k in ω, α
};

}  // namespace bipedlqr::gen
