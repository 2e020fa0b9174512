// Straight-line LDLᵀ of a symmetric positive-definite n×n matrix, P M Pᵀ = L diag(d) Lᵀ with L
// unit lower triangular, written out as C++ statements for the size and the structural zeros known
// at generation time (internal to generator/emit). There are no loops, and nothing is computed for
// an entry of L that stays structurally zero: the generated kernels factor D (or M, D_uu) numerically
// instead of inverting it symbolically, which would swell the code. No pivoting for stability is
// needed because M is positive definite; the pivot order P is minimum degree (ties: a pivot whose
// diagonal is still M_jj, then the lower index), which keeps the zeros of a tree's branches.
//
// Names use the matrix's own indices, not pivot positions: d<j>, inv_d<j>, L<ij> (row i, column j of
// M), and Ld<ij> = L<ij>·d<j> where that is not simply the entry M<ij> itself; <ij> is spelled as
// matrix_entry_name does. The statements declare `const S` values, S the kernel's scalar type.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "generator/emit/cse_printer.h"

namespace bipedlqr::gen {

/// The name of entry (i, j) of an n×n matrix: M10, or M10_2 when n > 10.
std::string matrix_entry_name(const std::string& prefix, int i, int j, int n);

class UnrolledLdlt {
 public:
  /// entry(i, j) for i >= j spells M_ij; zero(i, j) says it is structurally zero (the diagonal must
  /// not be). Both are called for 0 <= j <= i < n only.
  UnrolledLdlt(int n, std::function<std::string(int, int)> entry, std::function<bool(int, int)> zero);

  /// Chooses the pivot order and prints the factorization's statements to pr, with their operation
  /// counts. Call once, before solve().
  void factor(CsePrinter& pr);

  /// Lines solving M x = r with the factor: r[i] spells r_i ("" for a structural zero), x_i is
  /// written as `target[i] = ...;` and read back as ref[i]; intermediates are const S <tmp><i>.
  /// Returns the lines (not printed, so that a caller can repeat them per right-hand side) and their
  /// operation count. r, target and ref hold n entries each.
  std::pair<std::vector<std::string>, OpCount> solve(const std::vector<std::string>& r,
                                                     const std::vector<std::string>& target,
                                                     const std::vector<std::string>& ref, const std::string& tmp) const;

  /// Pivot position → matrix index (P), once factor() has chosen it.
  const std::vector<int>& pivot_order() const { return order_; }

 private:
  std::string name(const std::string& prefix, int i, int j) const;
  std::string l_name(int r, int c) const;  // by pivot positions
  bool zero_at(int r, int c) const;
  void order_pivots();

  int n_;
  std::function<std::string(int, int)> entry_;
  std::function<bool(int, int)> zero_;
  std::vector<int> order_;                    // pivot position → matrix index
  std::vector<std::vector<bool>> nz_;         // by pivot positions: L non-zero (row > column)
  std::vector<std::vector<std::string>> ld_;  // by pivot positions: spelling of L·d
};

}  // namespace bipedlqr::gen
