// Text helpers that several emitters of generator/emit share (internal: not part of bipedgen_core's
// interface).
#pragma once

#include <string>
#include <vector>

namespace bipedlqr::gen {

/// The items of v separated by sep.
inline std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

/// The items of v as C++ string literals separated by ", "; an empty v gives one empty literal, so
/// that the array it initializes is never zero-sized (which C++ forbids).
inline std::string quoted_list(const std::vector<std::string>& v) {
  std::vector<std::string> q;
  for (const auto& s : v) q.push_back("\"" + s + "\"");
  return q.empty() ? "\"\"" : join(q, ", ");
}

}  // namespace bipedlqr::gen
