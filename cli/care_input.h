// The reader of `bipedlqr care --input`: JSON text → the system the command solves. Kept apart
// from the command (and from cli_common.h, which needs the compiled models) so that the fuzz
// harness (fuzz/fuzz_care_input.cpp) links it alone.
#pragma once

#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace bipedlqr::cli {

using nlohmann::json;

/// The system of a `care --input` object: A, B, Q, R and, when the input has it, N.
struct CareInput {
  Eigen::MatrixXd A, B, Q, R, N;
  bool has_n = false;
};

/// Parses the text of a `care --input` (or `dare --input`) file; `where` ("--input FILE") begins
/// every message, and `command` ("care", "dare") is the one the refusal of "E" names.
/// Throws InvalidArgument (exit 2) and nothing else: not JSON, a duplicate key in any object, a
/// number beyond the range of double, not an object, an unknown key, "E", a missing or malformed
/// matrix (a row that is not a list, an empty row, rows of different lengths). Sizes, symmetry and
/// finiteness are the solver's to check.
CareInput parse_care_input(const std::string& text, const std::string& where, const std::string& command = "care");

/// The matrix under `key`: a non-empty list of equally long, non-empty lists of numbers. Throws
/// InvalidArgument.
Eigen::MatrixXd matrix_from_json(const json& j, const std::string& key);

}  // namespace bipedlqr::cli
