// The models compiled into this build (every link table in models/) and the ones a program loads
// at run time (runtime/model/model_library.h), each with its generated variants, seen through the
// one interface of generated/variant_registry.h.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "leines2010/variant_registry.h"

namespace bipedlqr {

using generated::Model;
using generated::Variant;
using generated::VariantKind;

/// Every compiled model, the default (leines2010) first.
const std::vector<const Model*>& models();
/// Every model register_model made known, in the order they were first registered. Thread-safe.
std::vector<const Model*> registered_models();
/// Makes `model` (which must outlive every use, e.g. a loaded library's) known to find_model, ahead
/// of a compiled model of the same name: a table loaded from a file is the one the user asked for.
/// A second model of the same name replaces the first. Thread-safe.
void register_model(const Model& model);
/// The model of that name, registered or compiled; throws InvalidArgument listing the known names.
const Model& find_model(const std::string& name);
/// The variant of that name; throws InvalidArgument listing the model's variants.
const Variant& find_variant(const Model& model, const std::string& name);
/// "full", "free", "locked".
const char* to_string(VariantKind kind);
/// The actuator torque limits (N·m) the model's link table gives, by joint; joints without one are
/// not listed.
std::map<std::string, double> model_torque_limits(const Model& model);

}  // namespace bipedlqr
