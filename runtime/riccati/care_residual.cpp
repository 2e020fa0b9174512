#include "runtime/riccati/care_residual.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>

#include "runtime/common/error.h"

namespace bipedlqr {
namespace {

using LongDouble = long double;

void check_size(const char* name, const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Index rows, Eigen::Index cols) {
  if (X.rows() != rows || X.cols() != cols) {
    throw InvalidArgument("CareResidual::evaluate: " + std::string(name) + " is " + std::to_string(X.rows()) + "x" +
                          std::to_string(X.cols()) + ", expected " + std::to_string(rows) + "x" + std::to_string(cols));
  }
}

const double* column(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Index j) {
  return X.data() + j * X.outerStride();
}

// [lo, hi): the span of the nonzero entries of x (empty: lo = hi = 0).
void nonzero_span(const double* x, Eigen::Index n, int* lo, int* hi) {
  Eigen::Index first = 0, last = n;
  while (first < n && x[first] == 0) ++first;
  while (last > first && x[last - 1] == 0) --last;
  *lo = static_cast<int>(first == n ? 0 : first);
  *hi = static_cast<int>(first == n ? 0 : last);
}

// Σ x(k)·y(k) over n entries accumulated in long double, with two independent accumulators: enough
// to overlap the x87 adds (consecutive dot products overlap too), and few enough that the callers'
// own accumulators stay in the eight x87 registers.
template <typename X, typename Y>
inline __attribute__((always_inline)) LongDouble dot_by(X x, Y y, Eigen::Index n) {
  LongDouble s0 = 0, s1 = 0;
  Eigen::Index k = 0;
  for (; k + 2 <= n; k += 2) {
    s0 += x(k) * y(k);
    s1 += x(k + 1) * y(k + 1);
  }
  if (k < n) s0 += x(k) * y(k);
  return s0 + s1;
}

// x·y over n entries.
template <typename T>
inline __attribute__((always_inline)) LongDouble dot(const T* x, const T* y, Eigen::Index n) {
  return dot_by([x](Eigen::Index k) { return static_cast<LongDouble>(x[k]); }, [y](Eigen::Index k) { return y[k]; }, n);
}

// The same sum for x = xh + xl, y = yh + yl given as exact pairs of doubles.
inline __attribute__((always_inline)) LongDouble dot_pairs(const double* xh, const double* xl, const double* yh,
                                                           const double* yl, Eigen::Index n) {
  return dot_by([xh, xl](Eigen::Index k) { return static_cast<LongDouble>(xh[k]) + xl[k]; },
                [yh, yl](Eigen::Index k) { return static_cast<LongDouble>(yh[k]) + yl[k]; }, n);
}

}  // namespace

CareResidual::CareResidual(Eigen::Index n, Eigen::Index m)
    : n_(n),
      m_(m),
      denominator_(std::numeric_limits<double>::quiet_NaN()),
      P_(n, n),
      Wh_(m, n),
      Wl_(m, n),
      Fh_(m, n),
      Fl_(m, n),
      r_inv_(m, 2),
      W_(m, n),
      F_(m, n),
      R_(m, m),
      M_(n, n),
      a_lo_(n),
      a_hi_(n),
      b_lo_(m),
      b_hi_(m),
      pivot_(m) {
  if (n < 1 || m < 1) {
    throw InvalidArgument("CareResidual: n and m must be positive, got n = " + std::to_string(n) +
                          ", m = " + std::to_string(m));
  }
}

double CareResidual::evaluate(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                              const Eigen::Ref<const Eigen::MatrixXd>& N, const Eigen::Ref<const Eigen::MatrixXd>& P,
                              Eigen::MatrixXd* residual, Eigen::MatrixXd* K) {
  const Eigen::Index n = n_, m = m_;
  check_size("A", A, n, n);
  check_size("B", B, n, m);
  check_size("Q", Q, n, n);
  check_size("R", R, m, m);
  const bool has_n = N.size() != 0;
  if (has_n) check_size("N", N, n, m);
  check_size("P", P, n, n);
  if (residual != nullptr && (residual->rows() != n || residual->cols() != n)) {
    throw InvalidArgument("CareResidual::evaluate: residual output must be n x n");
  }
  if (K != nullptr && (K->rows() != m || K->cols() != n)) {
    throw InvalidArgument("CareResidual::evaluate: K output must be m x n");
  }
  denominator_ = std::numeric_limits<double>::quiet_NaN();
  if (!P.allFinite()) return std::numeric_limits<double>::quiet_NaN();

  // Every product is a dot product of two contiguous columns accumulated in long double, so the
  // accumulators stay in x87 registers and the double operands load cheaply. P_ holds Pᵀ; for a
  // symmetric P (the usual case) P itself serves, and AᵀP = (PA)ᵀ.
  bool symmetric = true;
  for (Eigen::Index j = 0; j < n && symmetric; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) {
      if (P(i, j) != P(j, i)) {
        symmetric = false;
        break;
      }
    }
  }
  if (!symmetric) P_ = P.transpose();
  const auto column_of_pt = [&](Eigen::Index i) { return symmetric ? column(P, i) : &P_(0, i); };

  // The dot products run over the nonzero span of each column of A and B: state-space models
  // of mechanical systems are half zeros (A = [0 I; × ×], B = [0; ×]).
  for (Eigen::Index j = 0; j < n; ++j) nonzero_span(column(A, j), n, &a_lo_(j), &a_hi_(j));
  for (Eigen::Index j = 0; j < m; ++j) nonzero_span(column(B, j), n, &b_lo_(j), &b_hi_(j));

  // F = R⁻¹Wᵀ by Gaussian elimination with partial pivoting: R = ΠLU (multipliers in R_'s strict
  // lower triangle, U⁻¹'s diagonal on its diagonal), then applied to each column of Wᵀ in the
  // order the elimination would have applied it. Exact zeros of L and U are skipped (a diagonal
  // R, the usual case, needs one multiplication per entry).
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < m; ++i) R_(i, j) = R(i, j);
  }
  LongDouble* const r = R_.data();
  bool lower = false, upper = false;
  for (Eigen::Index k = 0; k < m; ++k) {
    Eigen::Index p = k;
    for (Eigen::Index i = k + 1; i < m; ++i) {
      if (std::fabs(r[i + k * m]) > std::fabs(r[p + k * m])) p = i;
    }
    if (r[p + k * m] == 0) return std::numeric_limits<double>::infinity();
    pivot_(k) = static_cast<int>(p);
    if (p != k) {  // the multipliers of earlier steps (columns < k) stay where they were used
      lower = true;
      for (Eigen::Index j = k; j < m; ++j) std::swap(r[k + j * m], r[p + j * m]);
    }
    for (Eigen::Index i = k + 1; i < m; ++i) {
      const LongDouble l = r[i + k * m] / r[k + k * m];
      r[i + k * m] = l;
      if (l == 0) continue;
      lower = true;
      for (Eigen::Index j = k + 1; j < m; ++j) r[i + j * m] -= l * r[k + j * m];
    }
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) upper = upper || r[i + j * m] != 0;
  }
  for (Eigen::Index i = 0; i < m; ++i) r[i + i * m] = 1 / r[i + i * m];  // multiply, not divide

  // Column i: Wᵀ(:, i) = (PB + N)ᵀ(:, i), (PB)(i, j) = Pᵀ(:, i)·B(:, j), and F(:, i). Both are
  // kept as exact pairs hi + lo of doubles for the products W F below: loading an x87 80-bit value
  // costs more than two double loads and an add. A pair is exact while the value lies in
  // [2^-1000, DBL_MAX] (or is 0); otherwise the 80-bit copies W_, F_ serve. With a diagonal R
  // (the usual case) F = diag(R)⁻¹Wᵀ needs no 80-bit copies unless a pair is inexact.
  const auto store = [](LongDouble x, double* hi, double* lo) {
    const double h = static_cast<double>(x);
    *hi = h;
    *lo = static_cast<double>(x - h);
  };
  // Checked on the high parts after they are written, in one pass.
  const auto exact = [](const Eigen::MatrixXd& X) {
    bool ok = true;
    for (Eigen::Index k = 0; k < X.size(); ++k) {
      const double a = std::fabs(X.data()[k]);
      ok &= a <= std::numeric_limits<double>::max() && (a >= 0x1p-1000 || a == 0);
    }
    return ok;
  };
  bool pairs_exact = true;
  const auto w_entry = [&](const double* p, Eigen::Index i, Eigen::Index j) {
    const Eigen::Index lo = b_lo_(j), len = b_hi_(j) - lo;
    return dot(p + lo, column(B, j) + lo, len) + (has_n ? static_cast<LongDouble>(N(i, j)) : 0);
  };
  const bool diagonal = !lower && !upper;
  if (diagonal) {
    for (Eigen::Index j = 0; j < m; ++j) store(r[j + j * m], &r_inv_(j, 0), &r_inv_(j, 1));
    pairs_exact = exact(r_inv_);
    for (Eigen::Index i = 0; i < n && pairs_exact; ++i) {
      const double* p = column_of_pt(i);
      for (Eigen::Index j = 0; j < m; ++j) {
        const LongDouble w = w_entry(p, i, j);
        store(w, &Wh_(j, i), &Wl_(j, i));
        store(w * (static_cast<LongDouble>(r_inv_(j, 0)) + r_inv_(j, 1)), &Fh_(j, i), &Fl_(j, i));
      }
    }
    pairs_exact = pairs_exact && exact(Wh_) && exact(Fh_);
  }
  if (!diagonal || !pairs_exact) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double* p = column_of_pt(i);
      LongDouble* const w = &W_(0, i);
      LongDouble* const f = &F_(0, i);
      for (Eigen::Index j = 0; j < m; ++j) w[j] = w_entry(p, i, j);
      for (Eigen::Index j = 0; j < m; ++j) f[j] = w[j];
      for (Eigen::Index k = 0; lower && k < m; ++k) {
        if (pivot_(k) != k) std::swap(f[k], f[pivot_(k)]);
        const LongDouble fk = f[k];
        for (Eigen::Index j = k + 1; j < m; ++j) {
          const LongDouble l = r[j + k * m];
          if (l != 0) f[j] -= l * fk;
        }
      }
      for (Eigen::Index j = m - 1; j >= 0; --j) {
        LongDouble s = f[j];
        for (Eigen::Index k = j + 1; upper && k < m; ++k) s -= r[j + k * m] * f[k];
        f[j] = s * r[j + j * m];
      }
      if (diagonal) continue;  // the pairs from above are inexact: the 80-bit copies serve
      for (Eigen::Index j = 0; j < m; ++j) {
        store(w[j], &Wh_(j, i), &Wl_(j, i));
        store(f[j], &Fh_(j, i), &Fl_(j, i));
      }
    }
    if (!diagonal) pairs_exact = exact(Wh_) && exact(Fh_);
  }
  if (diagonal && !pairs_exact) {
    // K below is F rounded to double, from the 80-bit copies.
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < m; ++i) Fh_(i, j) = static_cast<double>(F_(i, j));
    }
  }
  // S(i, j) = Wᵀ(:, i)·F(:, j), the same long-double products from either copy.
  const auto s_entry = [&](Eigen::Index i, Eigen::Index j) {
    return pairs_exact ? dot_pairs(&Wh_(0, i), &Wl_(0, i), &Fh_(0, j), &Fl_(0, j), m) : dot(&W_(0, i), &F_(0, j), m);
  };

  // Res = M + Mᵀ − S + Q with M = PA and S = W F = (PB + N) R⁻¹ (BᵀP + Nᵀ),
  // S(i, j) = Wᵀ(:, i)·F(:, j). With a symmetric P, M + Mᵀ and S are symmetric and one pass over
  // the upper triangle gives both residual entries (i, j), (j, i), M(i, j) = P(:, i)·A(:, j)
  // and M(j, i) computed where they are used.
  LongDouble res2 = 0, q2 = 0, m2 = 0, s2 = 0;
  double* const res_out = residual != nullptr ? residual->data() : nullptr;
  const Eigen::Index res_ld = residual != nullptr ? residual->rows() : 0;
  if (symmetric) {
    // ‖Q‖_F² in its own pass (same order): four 80-bit accumulators and the temporaries of the
    // loop below would not fit the eight x87 registers, and spilling them costs more than the loop.
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < j; ++i) {
        const LongDouble qij = Q(i, j), qji = Q(j, i);
        q2 += qij * qij + qji * qji;
      }
      const LongDouble q = Q(j, j);
      q2 += q * q;
    }
    for (Eigen::Index j = 0; j < n; ++j) {
      const Eigen::Index lo_j = a_lo_(j), len_j = a_hi_(j) - lo_j;
      const double* a_j = column(A, j) + lo_j;
      const double* p_j = column(P, j);
      for (Eigen::Index i = 0; i < j; ++i) {
        const Eigen::Index lo_i = a_lo_(i), len_i = a_hi_(i) - lo_i;
        const LongDouble t = dot(column(P, i) + lo_j, a_j, len_j) + dot(p_j + lo_i, column(A, i) + lo_i, len_i);
        const LongDouble sij = s_entry(i, j);
        m2 += 2 * t * t;
        s2 += 2 * sij * sij;
        const LongDouble d = t - sij;
        const LongDouble rij = d + Q(i, j), rji = d + Q(j, i);
        res2 += rij * rij + rji * rji;
        if (res_out != nullptr) {
          res_out[i + j * res_ld] = static_cast<double>(rij);
          res_out[j + i * res_ld] = static_cast<double>(rji);
        }
      }
      const LongDouble t = 2 * dot(p_j + lo_j, a_j, len_j), sjj = s_entry(j, j);
      m2 += t * t;
      s2 += sjj * sjj;
      const LongDouble r_jj = t - sjj + Q(j, j);
      res2 += r_jj * r_jj;
      if (res_out != nullptr) res_out[j + j * res_ld] = static_cast<double>(r_jj);
    }
  } else {
    // M = PA, (PA)(i, j) = Pᵀ(:, i)·A(:, j), plus (AᵀP)(i, j) = A(:, i)·P(:, j).
    for (Eigen::Index j = 0; j < n; ++j) {
      const Eigen::Index lo = a_lo_(j), len = a_hi_(j) - lo;
      const double* a = column(A, j) + lo;
      for (Eigen::Index i = 0; i < n; ++i) M_(i, j) = dot(column_of_pt(i) + lo, a, len);
    }
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Index lo = a_lo_(i), len = a_hi_(i) - lo;
        M_(i, j) += dot(column(A, i) + lo, column(P, j) + lo, len);
      }
    }
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const LongDouble sij = s_entry(i, j), q = Q(i, j);
        const LongDouble r_ij = M_(i, j) - sij + q;
        res2 += r_ij * r_ij;
        q2 += q * q;
        m2 += M_(i, j) * M_(i, j);
        s2 += sij * sij;
        if (res_out != nullptr) res_out[i + j * res_ld] = static_cast<double>(r_ij);
      }
    }
  }
  if (K != nullptr) *K = Fh_;  // F rounded to double
  const LongDouble denominator = std::sqrt(q2) + std::sqrt(m2) + std::sqrt(s2);
  denominator_ = static_cast<double>(denominator);
  if (denominator == 0) return res2 == 0 ? 0.0 : std::numeric_limits<double>::infinity();
  return static_cast<double>(std::sqrt(res2) / denominator);
}

double care_nres_floor(const Eigen::Ref<const Eigen::MatrixXd>& Ac, const Eigen::Ref<const Eigen::MatrixXd>& P,
                       double denominator) {
  const Eigen::Index n = P.rows();
  if (Ac.rows() != n || Ac.cols() != n || P.cols() != n) {
    throw InvalidArgument("care_nres_floor: Ac is " + std::to_string(Ac.rows()) + "x" + std::to_string(Ac.cols()) +
                          " and P " + std::to_string(P.rows()) + "x" + std::to_string(P.cols()) +
                          "; both must be n x n");
  }
  // var δP(i, j) = ulp(P(i, j))²/12 with ulp(x) = 2^(e − 52) for 2^e ≤ |x| < 2^(e+1): 2^e is x with
  // its sign and mantissa bits cleared (no libm call: this runs after every solve), squared in long
  // double, where even ulp(DBL_MIN)² is normal. A subnormal x counts as 0; inf and NaN give NaN.
  constexpr long double kUlpScale = 0x1p-104L / 12;  // (2^-52)²/12
  const auto variance = [&P](Eigen::Index i, Eigen::Index j) -> long double {
    const double x = P(i, j);
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    bits &= 0x7ff0000000000000ULL;
    if (bits == 0x7ff0000000000000ULL) return std::numeric_limits<long double>::quiet_NaN();
    double power;
    std::memcpy(&power, &bits, sizeof power);
    const long double p = power;
    return p * p * kUlpScale;
  };
  // E‖AcᵀδP + δPAc‖_F² with independent δP(i, j), i ≤ j. Entry (i, j), i ≠ j, is
  // Σ_k Ac(k, i)δP(k, j) + Σ_k δP(i, k)Ac(k, j), in which δP(i, j) appears twice (k = i, k = j):
  // variance Σ_k Ac(k, i)² v(k, j) + Σ_k Ac(k, j)² v(i, k) + 2Ac(i, i)Ac(j, j)v(i, j). The diagonal
  // entry 2Σ_k Ac(k, i)δP(k, i) has variance 4Σ_k Ac(k, i)² v(k, i). Summed:
  //   2Σ_k ‖Ac(k, :)‖² Σ_j v(k, j) + 2Σ_{k,i} Ac(k, i)² v(k, i) + 2Σ_{i≠j} Ac(i, i)Ac(j, j)v(i, j).
  long double rows = 0, diagonal = 0, cross = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    long double ac_row = 0, v_row = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      const long double a = Ac(k, j), v = variance(k, j);
      ac_row += a * a;
      v_row += v;
      // Σ_{k,i} Ac(k, i)² v(k, i), with (k, i) = (k, j).
      diagonal += a * a * v;
      if (j != k) cross += static_cast<long double>(Ac(k, k)) * Ac(j, j) * v;
    }
    rows += ac_row * v_row;
  }
  const long double total = 2 * (rows + diagonal + cross);
  if (!(denominator > 0)) return denominator == 0 ? std::numeric_limits<double>::infinity() : denominator;
  return static_cast<double>(std::sqrt(std::max<long double>(total, 0)) / denominator);
}

double care_relative_residual(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                              const Eigen::Ref<const Eigen::MatrixXd>& P) {
  return care_relative_residual(A, B, Q, R, Eigen::MatrixXd(), P);
}

double care_relative_residual(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                              const Eigen::Ref<const Eigen::MatrixXd>& N, const Eigen::Ref<const Eigen::MatrixXd>& P) {
  CareResidual residual(A.rows(), B.cols());
  return residual.evaluate(A, B, Q, R, N, P);
}

}  // namespace bipedlqr
