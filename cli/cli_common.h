// Helpers shared by the bipedlqr subcommands: JSON of matrices, option lists, model lookup.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "runtime/model/model_registry.h"

namespace bipedlqr::cli {

using nlohmann::json;

/// A subcommand: its CLI11 node and what it does once parsed.
struct Command {
  CLI::App* app = nullptr;
  std::function<void()> run;
};

json to_json(const Eigen::MatrixXd& M);   ///< nested row-major lists (report::json_matrix; non-finite: null)
json to_json(const Eigen::VectorXd& v);   ///< a list (report::json_vector)
json to_json(const Eigen::VectorXcd& v);  ///< a list of [re, im] pairs
Eigen::MatrixXd matrix_from_json(const json& j, const std::string& key);  ///< throws InvalidArgument

/// Reads a whole file; throws InvalidArgument naming it.
std::string read_file(const std::string& path);
/// Writes atomically (temp file + rename); throws InvalidArgument naming it.
void write_file(const std::string& path, const std::string& content);

/// Prints a matrix with row and column labels.
void print_matrix(const std::string& title, const Eigen::MatrixXd& M, const std::vector<std::string>& rows,
                  const std::vector<std::string>& cols, int precision = 4);

/// "1,2,3" → vector; throws InvalidArgument naming the option.
std::vector<double> parse_list(const std::string& text, const std::string& option);

}  // namespace bipedlqr::cli
