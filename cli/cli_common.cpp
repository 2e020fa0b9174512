#include "cli/cli_common.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "runtime/common/error.h"
#include "runtime/report/json_values.h"

namespace bipedlqr::cli {

json to_json(const Eigen::MatrixXd& M) { return report::json_matrix(M); }

json to_json(const Eigen::VectorXd& v) { return report::json_vector(v); }

json to_json(const Eigen::VectorXcd& v) {
  json j = json::array();
  for (long i = 0; i < v.size(); ++i) j.push_back({v[i].real(), v[i].imag()});
  return j;
}

Eigen::MatrixXd matrix_from_json(const json& j, const std::string& key) {
  if (!j.contains(key)) throw InvalidArgument("missing key '" + key + "'");
  const json& m = j.at(key);
  if (!m.is_array() || m.empty()) throw InvalidArgument("'" + key + "' must be a non-empty list of rows");
  const size_t cols = m.at(0).is_array() ? m.at(0).size() : 0;
  Eigen::MatrixXd M(m.size(), cols);
  for (size_t i = 0; i < m.size(); ++i) {
    if (!m[i].is_array() || m[i].size() != cols)
      throw InvalidArgument("'" + key + "' row " + std::to_string(i) + " must be a list of " + std::to_string(cols) +
                            " numbers");
    for (size_t k = 0; k < cols; ++k) {
      if (!m[i][k].is_number())
        throw InvalidArgument("'" + key + "'[" + std::to_string(i) + "][" + std::to_string(k) + "] is not a number");
      M(i, k) = m[i][k].get<double>();
    }
  }
  return M;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidArgument("cannot read '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << content;
    if (!out) throw InvalidArgument("cannot write '" + path + "'");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InvalidArgument("cannot write '" + path + "': " + ec.message());
}

void print_matrix(const std::string& title, const Eigen::MatrixXd& M, const std::vector<std::string>& rows,
                  const std::vector<std::string>& cols, int precision) {
  std::printf("%s\n%-14s", title.c_str(), "");
  for (long k = 0; k < M.cols(); ++k) std::printf(" %12s", k < static_cast<long>(cols.size()) ? cols[k].c_str() : "");
  std::printf("\n");
  for (long i = 0; i < M.rows(); ++i) {
    std::printf("%-14s", i < static_cast<long>(rows.size()) ? rows[i].c_str() : "");
    for (long k = 0; k < M.cols(); ++k) std::printf(" %12.*g", precision, M(i, k));
    std::printf("\n");
  }
}

std::vector<double> parse_list(const std::string& text, const std::string& option) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      double x = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(x)) throw std::invalid_argument(item);
      v.push_back(x);
    } catch (const std::exception&) {
      throw InvalidArgument(option + ": '" + item + "' is not a number in the list '" + text + "'");
    }
  }
  if (v.empty()) throw InvalidArgument(option + ": empty list");
  return v;
}

}  // namespace bipedlqr::cli
