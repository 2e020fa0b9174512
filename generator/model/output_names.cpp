#include "generator/model/output_names.h"

#include <cctype>
#include <set>

namespace bipedlqr::gen {

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

std::string identifier_problem(const std::string& id) {
  if (!is_identifier(id)) return "is not a C++ identifier (letters, digits, '_')";
  static const std::set<std::string> keywords = {
      "alignas",     "alignof",   "and",        "and_eq",    "asm",      "auto",         "bitand",
      "bitor",       "bool",      "break",      "case",      "catch",    "char",         "char8_t",
      "char16_t",    "char32_t",  "class",      "compl",     "concept",  "const",        "consteval",
      "constexpr",   "constinit", "const_cast", "continue",  "co_await", "co_return",    "co_yield",
      "decltype",    "default",   "delete",     "do",        "double",   "dynamic_cast", "else",
      "enum",        "explicit",  "export",     "extern",    "false",    "float",        "for",
      "friend",      "goto",      "if",         "inline",    "int",      "long",         "mutable",
      "namespace",   "new",       "noexcept",   "not",       "not_eq",   "nullptr",      "operator",
      "or",          "or_eq",     "private",    "protected", "public",   "register",     "reinterpret_cast",
      "requires",    "return",    "short",      "signed",    "sizeof",   "static",       "static_assert",
      "static_cast", "struct",    "switch",     "template",  "this",     "thread_local", "throw",
      "true",        "try",       "typedef",    "typeid",    "typename", "union",        "unsigned",
      "using",       "virtual",   "void",       "volatile",  "wchar_t",  "while",        "xor",
      "xor_eq"};
  if (keywords.count(id)) return "is a C++ keyword";
  if (id.find("__") != std::string::npos ||
      (id.size() > 1 && id[0] == '_' && std::isupper(static_cast<unsigned char>(id[1]))))
    return "is reserved in C++ (a double underscore, or '_' and a capital letter)";
  // <cmath>'s macros (C's <math.h>, and POSIX's M_ constants, which glibc defines by default in
  // C++), errno, and what GCC and Clang predefine in their GNU modes (-std=gnu++17, CMake's default).
  static const std::set<std::string> macros = {
      "HUGE_VAL",    "HUGE_VALF",    "HUGE_VALL",      "INFINITY",         "NAN",          "FP_INFINITE",  "FP_NAN",
      "FP_NORMAL",   "FP_SUBNORMAL", "FP_ZERO",        "FP_FAST_FMA",      "FP_FAST_FMAF", "FP_FAST_FMAL", "FP_ILOGB0",
      "FP_ILOGBNAN", "MATH_ERRNO",   "MATH_ERREXCEPT", "math_errhandling", "NULL",         "errno",        "linux",
      "unix",        "i386"};
  if (macros.count(id) || id.rfind("M_", 0) == 0) return "is a macro of the C++ library or the compiler";
  // Inside bipedlqr::generated::<model> the kernels call std::sin and the registry names its types
  // unqualified: a namespace std there would be found first, one of the types' names would clash.
  static const std::set<std::string> used = {"std", "Model", "Variant", "VariantKind"};
  if (used.count(id)) return "is a name the generated code refers to (std, Model, Variant, VariantKind)";
  return "";
}

std::string cpp_identifier(const std::string& name) {
  std::string id;
  for (char c : name) id += (std::isalnum(static_cast<unsigned char>(c)) ? c : '_');
  if (id.empty() || std::isdigit(static_cast<unsigned char>(id[0]))) id = "m_" + id;
  return id;
}

std::string phase_name(const std::string& foot) { return foot + "_ssp"; }

std::string passive_variant_name(const std::string& phase, bool locked, const std::vector<std::string>& passive) {
  std::string name = phase + (locked ? "_locked" : "_free");
  for (const std::string& j : passive) name += "_" + j;
  return name;
}

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

OutputNames::OutputNames() {
  // registry.cpp's and sin_cos.h's names in the model's namespace, and the files beside the variants'.
  for (const char* id : {"model", "kVariants", "kJointNames", "kTorqueLimits", "SinCos", "sin_cos", "sin_cos_detail"})
    identifiers_[id] = {id, "a name of bipedgen's own in the model's namespace"};
  for (const char* file : {"registry.h", "registry.cpp", "variant_registry.h", "sin_cos.h"})
    files_[file] = {file, "a file of bipedgen's own"};
}

std::string OutputNames::add_variant(const std::string& name, const std::string& origin) {
  const std::string array = name + "_passive";
  for (const std::string& id : {name, array})
    if (const std::string why = identifier_problem(id); !why.empty())
      return "the name '" + id + "' of " + origin + " " + why;
  if (name.size() + 4 > 255) return "the file name '" + name + ".cpp' of " + origin + " is longer than 255 bytes";
  const std::pair<std::string, std::string> ids[] = {{name, "the variant name"}, {array, "the registry's array"}};
  for (const auto& [id, what] : ids)
    if (const auto it = identifiers_.find(id); it != identifiers_.end())
      return what + " '" + id + "' of " + origin + " is also " + it->second.what;
  const std::string files[] = {name + ".h", name + ".cpp"};
  for (const std::string& file : files)
    if (const auto it = files_.find(lower(file)); it != files_.end())
      return "the file '" + file + "' of " + origin + " and '" + it->second.name + "', " + it->second.what +
             ", differ only in case (one file where case is ignored)";
  identifiers_[name] = {name, "the variant name of " + origin};
  identifiers_[array] = {array, "the name of the registry's array of the passive joints of " + origin};
  for (const std::string& file : files) files_[lower(file)] = {file, "the file of " + origin};
  return "";
}

}  // namespace bipedlqr::gen
