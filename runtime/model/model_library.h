// Models loaded at run time from a shared object: a model library is the kernels bipedgen emits for
// one link table plus the C entry points of its library_entry.cpp (bipedgen --library-entry), built
// by bipedlqr_add_model_library() in CMake or by build_model_library (model_cache.h). Only two
// extern "C" functions cross the boundary — the registry's layout version and a pointer to the
// registry — so the library and the program need not share a C++ ABI, only the plain structs of
// variant_registry.h, whose layout version must match.
#pragma once

#include <string>

#include "runtime/model/model_registry.h"

namespace bipedlqr {

/// Loads the model library at `path` (dlopen; it stays loaded for the life of the process, as the
/// model's function pointers must), checks it and registers its model (register_model). Loading the
/// same file again returns the same model. Throws InvalidArgument naming the path and the cause:
/// the file cannot be loaded (the loader's message), lacks the entry points (not a model library),
/// was built for another registry layout (kRegistryAbiVersion), or holds an inconsistent registry
/// (no variants, no support phase, a null kernel).
const Model& load_model_library(const std::string& path);

}  // namespace bipedlqr
