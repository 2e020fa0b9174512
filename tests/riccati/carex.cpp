#include "tests/riccati/carex.h"

#include <fstream>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace bipedlqr::testing {
namespace {

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error("CAREX data not found: cannot open " + path +
                             " (the repository ships the data in tests/data/carex; "
                             "configure with -DBIPEDLQR_CAREX_DIR=<folder> to point elsewhere)");
  }
  return nlohmann::json::parse(in);
}

Eigen::MatrixXd matrix(const nlohmann::json& rows, Eigen::Index r, Eigen::Index c, const std::string& what) {
  if (!rows.is_array() || static_cast<Eigen::Index>(rows.size()) != r) {
    throw std::runtime_error("CAREX: " + what + " does not have " + std::to_string(r) + " rows");
  }
  Eigen::MatrixXd M(r, c);
  for (Eigen::Index i = 0; i < r; ++i) {
    const auto& row = rows[static_cast<size_t>(i)];
    if (!row.is_array() || static_cast<Eigen::Index>(row.size()) != c) {
      throw std::runtime_error("CAREX: " + what + " row " + std::to_string(i) + " does not have " + std::to_string(c) +
                               " entries");
    }
    for (Eigen::Index j = 0; j < c; ++j) {
      const auto& v = row[static_cast<size_t>(j)];
      M(i, j) = v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
    }
  }
  return M;
}

double number_or_nan(const nlohmann::json& v) {
  return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
}

}  // namespace

std::string carex_directory() { return BIPEDLQR_CAREX_DIR; }

bool carex_available() { return static_cast<bool>(std::ifstream(carex_directory() + "/index.json")); }

std::vector<std::string> carex_case_names() {
  const nlohmann::json index = read_json(carex_directory() + "/index.json");
  std::vector<std::string> names;
  for (const auto& c : index.at("cases")) names.push_back(c.at("name").get<std::string>());
  return names;
}

CarexCase load_carex(const std::string& name) {
  const std::string path = carex_directory() + "/" + name + ".json";
  const nlohmann::json j = read_json(path);
  CarexCase c;
  c.name = j.at("name").get<std::string>();
  c.description = j.at("description").get<std::string>();
  const Eigen::Index n = j.at("n").get<Eigen::Index>(), m = j.at("m").get<Eigen::Index>();
  c.A = matrix(j.at("A"), n, n, path + " A");
  c.B = matrix(j.at("B"), n, m, path + " B");
  c.Q = matrix(j.at("Q"), n, n, path + " Q");
  c.R = matrix(j.at("R"), m, m, path + " R");
  if (j.value("X_exact_known", false)) c.X_exact = matrix(j.at("X_exact"), n, n, path + " X_exact");
  const auto& s = j.at("slicot_sb02od");
  c.sb02od_info = s.at("info").get<int>();
  c.sb02od_nres = number_or_nan(s.at("nres"));
  c.sb02od_rcond = number_or_nan(s.at("rcond"));
  if (c.sb02od_info == 0 && !s.at("X").is_null()) c.sb02od_X = matrix(s.at("X"), n, n, path + " X");
  return c;
}

}  // namespace bipedlqr::testing
