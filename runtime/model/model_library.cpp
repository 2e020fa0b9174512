#include "runtime/model/model_library.h"

#include <dlfcn.h>

#include <map>
#include <mutex>

#include "runtime/common/error.h"

namespace bipedlqr {

namespace {

// What a registry must hold for the runtime to use it without checks in its inner loops.
std::string registry_problem(const Model& m) {
  if (!m.name || !m.link_table || !m.content_hash || !m.trunk_link) return "a null name";
  if (m.num_variants < 1 || !m.variants) return "no variants";
  if (m.num_joints < 0 || (m.num_joints > 0 && (!m.joint_names || !m.torque_limits))) return "no joint table";
  int phases = 0;
  for (int i = 0; i < m.num_variants; ++i) {
    const Variant& v = m.variants[i];
    if (!v.name || !v.phase) return "variant " + std::to_string(i) + " without a name";
    if (v.num_q < 1 || v.num_u < 0 || v.num_u > v.num_q || v.num_p < 0 || v.num_points < 0 || v.num_links < 1)
      return std::string("variant ") + v.name + " with impossible sizes";
    if (!v.mass_matrix || !v.mass_matrix_partials || !v.coriolis_matrix || !v.gravity || !v.bias ||
        !v.inverse_dynamics || !v.forward_dynamics || !v.dynamics_jacobian || !v.kinetic_energy ||
        !v.potential_energy || !v.joint_positions || !v.link_endpoints || !v.center_of_mass || !v.swing_foot_jacobian ||
        !v.com_jacobian || !v.total_mass || !v.touchdown_phase)
      return std::string("variant ") + v.name + " with a null kernel";
    if (!v.coordinate_names || !v.input_names || !v.input_coordinates || !v.link_names ||
        (v.num_points > 0 && !v.point_names))
      return std::string("variant ") + v.name + " without its names";
    if (v.kind == VariantKind::full) ++phases;
  }
  if (phases == 0) return "no support phase";
  return "";
}

}  // namespace

const Model& load_model_library(const std::string& path) {
  static std::mutex mutex;
  static std::map<void*, const Model*> loaded;  // by dlopen handle: one file, one model
  const std::lock_guard<std::mutex> lock(mutex);
  const std::string where = "model library " + path;
  // RTLD_LOCAL: the library's own symbols (its kernels, in a namespace a compiled-in model of the
  // same name also has) stay its own.
  void* handle =
      dlopen(path.find('/') == std::string::npos ? ("./" + path).c_str() : path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    throw InvalidArgument(where + ": cannot be loaded: " + (why ? why : "unknown error"));
  }
  if (const auto it = loaded.find(handle); it != loaded.end()) {
    dlclose(handle);  // the reference this call added
    return *it->second;
  }
  using AbiVersion = int (*)();
  using Registry = const void* (*)();
  const auto abi = reinterpret_cast<AbiVersion>(dlsym(handle, "bipedlqr_model_abi_version"));
  const auto registry = reinterpret_cast<Registry>(dlsym(handle, "bipedlqr_model_registry"));
  auto refuse = [&](const std::string& why) {
    dlclose(handle);
    throw InvalidArgument(where + ": " + why);
  };
  if (!abi || !registry)
    refuse(
        "is not a model library: it lacks the entry points bipedlqr_model_abi_version and "
        "bipedlqr_model_registry (build it with bipedlqr_add_model_library, or compile bipedgen "
        "--library-entry's library_entry.cpp into it)");
  if (const int version = abi(); version != generated::kRegistryAbiVersion)
    refuse("was built for registry layout " + std::to_string(version) + ", this program reads layout " +
           std::to_string(generated::kRegistryAbiVersion) + ": rebuild it with this version's bipedgen");
  const auto* model = static_cast<const Model*>(registry());
  if (!model) refuse("returned no registry");
  if (const std::string why = registry_problem(*model); !why.empty()) refuse("holds an inconsistent registry: " + why);
  loaded.emplace(handle, model);
  register_model(*model);
  return *model;
}

}  // namespace bipedlqr
