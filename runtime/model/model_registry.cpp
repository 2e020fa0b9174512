#include "runtime/model/model_registry.h"

#include <algorithm>
#include <mutex>

#include "compiled_models.h"  // written by CMake from models/: BIPEDLQR_COMPILED_MODELS
#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"

namespace bipedlqr {

const std::vector<const Model*>& models() {
  static const std::vector<const Model*> all{BIPEDLQR_COMPILED_MODELS};
  return all;
}

namespace {
std::mutex registered_mutex;
std::vector<const Model*>& registered() {
  static std::vector<const Model*> loaded;
  return loaded;
}
}  // namespace

void register_model(const Model& model) {
  const std::lock_guard<std::mutex> lock(registered_mutex);
  auto& loaded = registered();
  for (const Model*& m : loaded)
    if (std::string(m->name) == model.name) {
      m = &model;
      return;
    }
  loaded.push_back(&model);
}

std::vector<const Model*> registered_models() {
  const std::lock_guard<std::mutex> lock(registered_mutex);
  return registered();
}

const Model& find_model(const std::string& name) {
  std::string known;
  {
    const std::lock_guard<std::mutex> lock(registered_mutex);
    for (const Model* m : registered()) {
      if (name == m->name) return *m;
      known += std::string(known.empty() ? "" : ", ") + m->name;
    }
  }
  for (const Model* m : models()) {
    if (name == m->name) return *m;
    known += std::string(known.empty() ? "" : ", ") + m->name;
  }
  throw InvalidArgument("unknown model '" + name + "' (known: " + known + ")");
}

const Variant& find_variant(const Model& model, const std::string& name) {
  for (int i = 0; i < model.num_variants; ++i)
    if (name == model.variants[i].name) return model.variants[i];
  const auto& compiled = models();
  const bool loaded = std::find(compiled.begin(), compiled.end(), &model) == compiled.end();
  throw InvalidArgument("model " + std::string(model.name) + " has no variant '" + name + "' (see `bipedlqr variants " +
                        (loaded ? std::string("--model-file <its table>") : "--model " + std::string(model.name)) +
                        "`)");
}

std::map<std::string, double> model_torque_limits(const Model& model) {
  std::map<std::string, double> limits;
  for (int i = 0; i < model.num_joints; ++i)
    if (model.torque_limits[i] > 0) limits[model.joint_names[i]] = model.torque_limits[i];
  return limits;
}

namespace {
constexpr EnumName<VariantKind> kVariantKindNames[] = {
    {VariantKind::full, "full"}, {VariantKind::free, "free"}, {VariantKind::locked, "locked"}};
}  // namespace

const char* to_string(VariantKind kind) { return enum_to_string(kVariantKindNames, kind); }

}  // namespace bipedlqr
