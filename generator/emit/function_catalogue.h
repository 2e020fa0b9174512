// The kernel functions of one variant (internal to generator/emit): mass_matrix,
// mass_matrix_partials, coriolis_matrix, gravity, bias, inverse_dynamics, forward_dynamics,
// dynamics_jacobian, reduced_model (free variants only), kinetic_energy, potential_energy,
// joint_positions, link_endpoints, center_of_mass, swing_foot_jacobian, com_jacobian and
// total_mass, in that order. Each is a function template on the scalar type S whose doc comment
// states its sizes and units; its body is printed from the
// body-frame model (body_frame.h) with common-subexpression temporaries (cse_printer.h) and one
// sin_cos call per coordinate (trig_table.h). The joint-space kernels map the body frame back through
// T by subtree sums, the bias and inverse dynamics are printed both as body-frame sums and as the
// recursive Newton–Euler algorithm and the shorter is kept, and solves with M use an unrolled LDLᵀ
// (unrolled_ldlt.h) rather than a symbolic inverse.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "generator/dynamics/support_phase.h"
#include "generator/emit/body_frame.h"
#include "generator/emit/cse_printer.h"
#include "generator/emit/kernel_emitter.h"
#include "generator/emit/kernel_model.h"
#include "generator/model/link_table.h"

namespace bipedlqr::gen {

/// One printed kernel function.
struct PrintedFunction {
  std::string declaration, definition, signature;
  OpCount ops;
};

/// What a free variant shares with the full variant of its phase: the same bodies, so the same body
/// frame, and the same text for every kernel that does not depend on which joints have a motor (all
/// but forward_dynamics, dynamics_jacobian and reduced_model). The full variant records it; its free
/// variants reuse it (read-only, so from several threads at once).
struct SharedKernels {
  std::unique_ptr<KernelModel> model;  ///< the full variant's kernel model, which `frame` refers to
  std::unique_ptr<BodyFrame> frame;
  std::map<std::string, PrintedFunction> functions;  ///< by function name
};

struct KernelFunctions {
  std::string declarations;                ///< for the header: each function's doc comment and declaration
  std::string definitions;                 ///< for the source: the template definitions
  std::vector<EmittedFunction> functions;  ///< name and operation count, in emission order
  std::vector<std::string> signatures;     ///< each function's signature in S, for the instantiations
};

/// The kernel functions of `spec` on `phase`, km its kernel model (make_kernel_model). With `record`
/// (a full variant) the shared kernels are stored there; with `reuse` (a free variant of the same
/// phase, whose full variant recorded it) they are taken from there instead of printed again.
KernelFunctions emit_kernel_functions(const LinkTable& table, const SupportPhase& phase, const VariantSpec& spec,
                                      const EmitOptions& options, const KernelModel& km,
                                      const SharedKernels* reuse = nullptr, SharedKernels* record = nullptr);

}  // namespace bipedlqr::gen
