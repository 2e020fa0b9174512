// Helpers shared by the bipedlqr subcommands: JSON of matrices, input files, output paths checked
// before the work, number lists, model lookup.
//
// Exit statuses (cli/main.cpp maps the library's errors to them, and only there):
//   0 success; 1 an internal error; 2 bad input: an option, a value, an input file, an output path
//   that cannot be written; 3 a numerical refusal (no stabilizing solution); 130 interrupted
//   (Ctrl-C) after the partial results were written.
#pragma once

#include <complex>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "runtime/model/model_registry.h"

namespace bipedlqr::cli {

using nlohmann::json;

inline constexpr int kExitInterrupted = 130;

/// A subcommand: its CLI11 node and what it does once parsed; run() returns the exit status.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

json to_json(const Eigen::MatrixXd& M);   ///< nested row-major lists (report::json_matrix; non-finite: null)
json to_json(const Eigen::VectorXd& v);   ///< a list (report::json_vector)
json to_json(const Eigen::VectorXcd& v);  ///< a list of [re, im] pairs

/// A whole input file, or standard input for "-". Throws InvalidArgument naming `option` and the path.
std::string read_input(const std::string& path, const std::string& option);

/// Refuses, before any work, an output file that cannot be written: an empty path, a directory, a
/// parent directory that is missing or not writable. Throws InvalidArgument naming `option`.
void check_output_file(const std::string& path, const std::string& option);
/// Refuses, before any work, an output directory that cannot be made or written: a path that is a
/// file, or whose nearest existing ancestor is not a writable directory. Creates nothing.
void check_output_directory(const std::string& directory, const std::string& option);
/// Writes atomically (report::write_file_atomic); throws IoError naming the path.
void write_file(const std::string& path, const std::string& content);

/// Prints a matrix with row and column labels.
void print_matrix(const std::string& title, const Eigen::MatrixXd& M, const std::vector<std::string>& rows,
                  const std::vector<std::string>& cols, int precision = 4);

/// "1,2,3" → {1, 2, 3}: finite numbers, no empty items. Throws InvalidArgument naming the option.
std::vector<double> parse_list(const std::string& text, const std::string& option);
/// One finite number. Throws InvalidArgument naming the option.
double parse_number(const std::string& text, const std::string& option);
/// Splits at `separator`, keeping empty items.
std::vector<std::string> split(const std::string& text, char separator);

}  // namespace bipedlqr::cli
