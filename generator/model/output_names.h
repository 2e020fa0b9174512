// The names bipedgen's output is made of, and the one check of whether a name can be a C++
// identifier of the generated code. The model's name becomes a namespace (bipedlqr::generated::
// <model>), each support phase and variant a nested namespace and a file name (<foot>_ssp,
// <foot>_ssp_free_<joint>, <foot>_ssp_locked_<j1>_<j2>…); the link table's validation and bipedgen's
// options are both checked with identifier_problem.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace bipedlqr::gen {

/// Whether s is a name of the link table's kind: letters, digits, '_', not starting with a digit.
bool is_identifier(const std::string& s);

/// Why `id` cannot be an identifier (a namespace, a variable) of the generated code; "" if it can.
/// Refused: what is not is_identifier, C++ keywords and alternative tokens, names reserved to the
/// implementation (a double underscore anywhere, or '_' and a capital letter), macros that the
/// standard library (<cmath>, errno) or GCC/Clang predefine (NAN, INFINITY, M_PI…, linux, unix),
/// and the names the generated code refers to from inside a model's namespace (std, Model,
/// Variant, VariantKind), which a namespace of that name would hide or clash with.
std::string identifier_problem(const std::string& id);

/// A C++ identifier from a model name ("leines2010-anatomical" → "leines2010_anatomical"; a
/// leading digit gets "m_").
std::string cpp_identifier(const std::string& name);

/// The support phase standing on the foot named `foot`: "<foot>_ssp".
std::string phase_name(const std::string& foot);

/// The variant of `phase` with the joints `passive` free (swinging, zero torque) or locked:
/// "<phase>_free_<j1>_<j2>…" or "<phase>_locked_<j1>_<j2>…".
std::string passive_variant_name(const std::string& phase, bool locked, const std::vector<std::string>& passive);

/// The names one generation defines, gathered before anything is written so that two sources can
/// never make one name: each variant's namespace and the registry's array of its passive joints,
/// <variant>_passive (identifiers in the model's namespace, beside the registry's and sin_cos.h's
/// own), and its files <variant>.h and <variant>.cpp (beside registry.h/.cpp, variant_registry.h
/// and sin_cos.h), compared ignoring case, as some file systems do.
class OutputNames {
 public:
  OutputNames();
  /// Adds the names of variant `name`, which `origin` describes for messages (e.g. "the full model
  /// of foot 'right' (line 20)"). Returns "" or why they cannot be added: an identifier that
  /// identifier_problem refuses, a file name longer than 255 bytes, or a clash, naming both sources.
  std::string add_variant(const std::string& name, const std::string& origin);

 private:
  struct Taken {
    std::string name;  ///< as added
    std::string what;  ///< e.g. "the variant name of the full model of foot 'right' (line 20)"
  };
  std::map<std::string, Taken> identifiers_;  ///< by identifier
  std::map<std::string, Taken> files_;        ///< by file name in lower case
};

}  // namespace bipedlqr::gen
