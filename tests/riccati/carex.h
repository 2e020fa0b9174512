// Loader for SLICOT's CAREX benchmark collection as stored in tests/data/carex (JSON
// written by its gen_carex.c from BB01AD, with SB02OD's reference solution and residual).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace bipedlqr::testing {

/// One CAREX case: 0 = Q + AᵀX + XA − XBR⁻¹BᵀX, A n×n, B n×m, Q n×n, R m×m.
struct CarexCase {
  std::string name;         ///< file stem, e.g. "carex-2-1-eps1e-08"
  std::string description;  ///< BB01AD's CHPAR
  Eigen::MatrixXd A, B, Q, R;
  std::optional<Eigen::MatrixXd> X_exact;   ///< BB01AD's exact solution, when known
  int sb02od_info = 0;                      ///< SLICOT SB02OD's INFO (0 = success)
  double sb02od_nres = 0;                   ///< SB02OD's nres (NaN when it failed)
  double sb02od_rcond = 0;                  ///< SB02OD's RCOND (NaN when it failed)
  std::optional<Eigen::MatrixXd> sb02od_X;  ///< SB02OD's solution, when it succeeded
};

/// The folder holding carex-*.json and index.json: the compile definition BIPEDLQR_CAREX_DIR.
std::string carex_directory();

/// True if carex_directory()/index.json exists.
bool carex_available();

/// Names of all cases listed in index.json, in its order. Throws std::runtime_error naming the
/// path if the folder or the index is missing.
std::vector<std::string> carex_case_names();

/// Loads one case by name. Throws std::runtime_error naming the file on any problem.
CarexCase load_carex(const std::string& name);

}  // namespace bipedlqr::testing
