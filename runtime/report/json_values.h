// Numbers, vectors and matrices as JSON values for the documents bipedlqr writes: a non-finite
// number is null (JSON has no NaN or infinity); matrices are row-major lists of rows. For the
// documents bipedlqr reads back (shards, checkpoints, parts), json_exact keeps every double's bits.
#pragma once

#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "runtime/common/error.h"

namespace bipedlqr::report {

inline nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

inline nlohmann::json json_vector(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(json_number(v[i]));
  return a;
}

inline nlohmann::json json_matrix(const Eigen::MatrixXd& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(json_number(M(i, j)));
    rows.push_back(row);
  }
  return rows;
}

/// A double as JSON that parses back to the same bits (exact_double): a number (nlohmann writes the
/// shortest text that round-trips), or "nan", "inf", "-inf" for a non-finite one (null would lose which).
inline nlohmann::json json_exact(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf";
}
/// null when there is none.
inline nlohmann::json json_exact(const std::optional<double>& v) {
  return v ? json_exact(*v) : nlohmann::json(nullptr);
}

/// The double json_exact wrote. Throws InvalidArgument for another string, nlohmann's type_error
/// for a value that is neither a number nor a string.
inline double exact_double(const nlohmann::json& v) {
  if (v.is_string()) {
    const std::string t = v.get<std::string>();
    if (t == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (t == "inf" || t == "-inf") return (t == "inf" ? 1 : -1) * std::numeric_limits<double>::infinity();
    throw InvalidArgument("not a number: \"" + t + "\"");
  }
  return v.get<double>();
}
/// exact_double, or none for null.
inline std::optional<double> exact_optional(const nlohmann::json& v) {
  return v.is_null() ? std::nullopt : std::optional<double>(exact_double(v));
}

}  // namespace bipedlqr::report
