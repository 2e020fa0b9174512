#include "cli/cli_common.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "runtime/common/error.h"
#include "runtime/report/atomic_file.h"
#include "runtime/report/json_values.h"

namespace bipedlqr::cli {

namespace fs = std::filesystem;

json to_json(const Eigen::MatrixXd& M) { return report::json_matrix(M); }

json to_json(const Eigen::VectorXd& v) { return report::json_vector(v); }

json to_json(const Eigen::VectorXcd& v) {
  json j = json::array();
  for (long i = 0; i < v.size(); ++i) j.push_back({report::json_number(v[i].real()), report::json_number(v[i].imag())});
  return j;
}

std::string read_input(const std::string& path, const std::string& option) {
  std::stringstream ss;
  if (path == "-") {
    ss << std::cin.rdbuf();
    if (std::cin.bad()) throw InvalidArgument(option + ": cannot read standard input");
    return ss.str();
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InvalidArgument(option + ": '" + path + "' is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidArgument(option + ": cannot read '" + path + "'");
  ss << in.rdbuf();
  return ss.str();
}

namespace {
bool writable_directory(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && ::access(dir.c_str(), W_OK | X_OK) == 0;
}
}  // namespace

void check_output_file(const std::string& path, const std::string& option) {
  if (path.empty()) throw InvalidArgument(option + ": the path is empty");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InvalidArgument(option + ": '" + path + "' is a directory, not a file");
  fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) parent = ".";
  if (!fs::exists(parent, ec))
    throw InvalidArgument(option + ": cannot write '" + path + "': the directory '" + parent.string() +
                          "' does not exist");
  if (!writable_directory(parent))
    throw InvalidArgument(option + ": cannot write '" + path + "': '" + parent.string() +
                          "' is not a writable directory");
}

void check_output_directory(const std::string& directory, const std::string& option) {
  if (directory.empty()) throw InvalidArgument(option + ": the directory is empty");
  std::error_code ec;
  fs::path p = fs::absolute(directory, ec);
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) throw InvalidArgument(option + ": '" + directory + "' exists and is not a directory");
    if (!writable_directory(p)) throw InvalidArgument(option + ": the directory '" + directory + "' is not writable");
    return;
  }
  // It will be created: its nearest existing ancestor must be a directory we can write into.
  fs::path ancestor = p.parent_path();
  while (!ancestor.empty() && !fs::exists(ancestor, ec) && ancestor != ancestor.parent_path())
    ancestor = ancestor.parent_path();
  if (!writable_directory(ancestor))
    throw InvalidArgument(option + ": cannot create '" + directory + "': '" + ancestor.string() +
                          "' is not a writable directory");
}

void write_file(const std::string& path, const std::string& content) { report::write_file_atomic(path, content); }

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

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string::size_type start = 0;
  while (true) {
    const auto at = text.find(separator, start);
    parts.push_back(text.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return parts;
    start = at + 1;
  }
}

double parse_number(const std::string& text, const std::string& option) {
  try {
    size_t used = 0;
    const double x = std::stod(text, &used);
    if (used == text.size() && std::isfinite(x)) return x;
  } catch (const std::exception&) {}
  throw InvalidArgument(option + ": '" + text + "' is not a finite number");
}

std::vector<double> parse_list(const std::string& text, const std::string& option) {
  if (text.empty()) throw InvalidArgument(option + ": empty list");
  std::vector<double> v;
  for (const std::string& item : split(text, ',')) {
    if (item.empty()) throw InvalidArgument(option + ": an empty item in the list '" + text + "'");
    try {
      v.push_back(parse_number(item, option));
    } catch (const InvalidArgument&) {
      throw InvalidArgument(option + ": '" + item + "' is not a finite number in the list '" + text + "'");
    }
  }
  return v;
}

}  // namespace bipedlqr::cli
