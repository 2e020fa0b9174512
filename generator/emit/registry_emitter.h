// The registry of a model's generated code: registry.h and registry.cpp list every emitted variant
// with its phase, passive set, kind, sizes, names, operation counts and double-precision function
// pointers, so that a program can pick a variant at run time; variant_registry.h is the
// model-independent type of that list, identical for every model so that several models' registries
// can meet in one program.
#pragma once

#include <string>
#include <vector>

#include "generator/emit/kernel_emitter.h"
#include "generator/model/link_table.h"

namespace bipedlqr::gen {

/// The text of the three files.
struct EmittedRegistry {
  std::string header, source, types_header;
};

/// The registry of `variants` (from emit_variant with the same table and options), in their order.
EmittedRegistry emit_registry(const LinkTable& table, const std::vector<EmittedVariant>& variants,
                              const EmitOptions& options);

/// library_entry.cpp (bipedgen --library-entry): extern "C" bipedlqr_model_abi_version() and
/// bipedlqr_model_registry(), the entry points of a shared-object model library.
std::string emit_library_entry(const LinkTable& table, const EmitOptions& options);

}  // namespace bipedlqr::gen
