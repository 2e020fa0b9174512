// sin_cos.h, the one trigonometric function the kernels of a model call: sin and cos of one angle.
// For double it is evaluated inline (a table-based reduction, no libm call) unless the libm
// version is asked for; other scalar types always go to std::sin / std::cos (or ADL overloads).
#pragma once

#include <string>

namespace bipedlqr::gen {

enum class TrigImplementation {
  inline_table,  ///< double: inline table-based sin/cos (≤ 1.25 ulp); other scalars: std::sin / std::cos
  libm,          ///< every scalar: std::sin / std::cos
};

/// The text of sin_cos.h for the namespace bipedlqr::generated::<model_namespace>; `source` names
/// the link table and model for the banner.
std::string emit_sin_cos_header(const std::string& model_namespace, const std::string& source,
                                TrigImplementation implementation);

}  // namespace bipedlqr::gen
