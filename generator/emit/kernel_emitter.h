// Emits one variant of a support phase as a C++17 header + source: flat straight-line kernels
// templated on the scalar type, depending on <cmath> only, with double and float instantiations.
// The kernels themselves are function_catalogue.h's; the registry of a model's variants is
// registry_emitter.h's.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "generator/dynamics/support_phase.h"
#include "generator/emit/cse_printer.h"
#include "generator/emit/sin_cos_header.h"
#include "generator/model/link_table.h"

namespace bipedlqr::gen {

inline constexpr const char* kGeneratorVersion = "0.2.0";

enum class VariantKind { full, free, locked };
/// "full", "free" or "locked", as the banners and the registry spell it.
const char* to_string(VariantKind kind);

struct VariantSpec {
  std::string name;  ///< e.g. "right_ssp_free_left_knee"
  int stance_foot = 0;
  VariantKind kind = VariantKind::full;
  std::vector<std::string> passive;  ///< joint names (free: zero torque; locked: held at a run-time angle)
};

struct EmitOptions {
  bool symbolic_parameters = false;  ///< link parameters as a run-time array instead of numbers
  std::string link_table_label;      ///< how the banner names the link table (a path)
  std::string model_namespace;       ///< bipedlqr::generated::<this>; empty: the model name as an identifier
  TrigImplementation trig = TrigImplementation::inline_table;  ///< what sin_cos.h does for double
};

/// The namespace component of the model's generated code (options.model_namespace or the model name).
std::string model_namespace(const LinkTable& table, const EmitOptions& options);

struct EmittedFunction {
  std::string name;
  OpCount ops;
};

struct EmittedVariant {
  VariantSpec spec;
  std::string phase;           ///< the support phase's name (SupportPhase::name), e.g. "right_ssp"
  std::string header, source;  ///< file contents
  std::vector<EmittedFunction> functions;
  // Facts for the registry.
  std::vector<std::string> coordinates, inputs, passive, points, links, params;
  int num_q = 0, num_u = 0;
  bool has_reduced = false;
  /// The phase the biped stands in after this phase's touchdown (the swing foot's), and the
  /// relabelling R into its coordinates, q_to = R q (num_q×num_q row-major, relabelling.h); empty for a
  /// locked variant, whose coordinates are not the phase's. Set by the caller, which knows both phases.
  std::string touchdown_phase;
  std::vector<int> touchdown_relabel;
};

/// Called as each variant starts (from the emitting threads, one call at a time); false stops the
/// emission: no further variant starts.
using VariantStarting = std::function<bool(const VariantSpec&)>;

/// Every variant of `specs` (all of one phase), in the order of specs, on up to `threads` threads
/// (0: one per hardware thread). The output does not depend on the number of threads. The phase's
/// full variant is printed first, and each free variant reuses its body frame and the kernels that do
/// not depend on the motors (the same text). nullopt when `starting` stopped it. Throws
/// std::invalid_argument on a bad passive set, for the first failing spec in order.
std::optional<std::vector<EmittedVariant>> emit_variants(const LinkTable& table, const SupportPhase& phase,
                                                         const std::vector<VariantSpec>& specs,
                                                         const EmitOptions& options, int threads = 0,
                                                         const VariantStarting& starting = {});

}  // namespace bipedlqr::gen
