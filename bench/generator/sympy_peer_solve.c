/* The solve a SymPy user writes by hand next to the generated M and F: a plain Cholesky
 * factorization M = L Lᵀ, then L y = F and Lᵀ q̈ = y. Compiled at -O2 like the generated C. */
#include <math.h>

#include "sympy_peer.h"

void sympy_peer_cholesky_solve5(const double* M, const double* F, double* qdd) {
  double L[5][5];
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j <= i; ++j) {
      double s = M[i * 5 + j];
      for (int k = 0; k < j; ++k) s -= L[i][k] * L[j][k];
      if (i == j)
        L[i][i] = sqrt(s);
      else
        L[i][j] = s / L[j][j];
    }
  }
  double y[5];
  for (int i = 0; i < 5; ++i) {
    double s = F[i];
    for (int k = 0; k < i; ++k) s -= L[i][k] * y[k];
    y[i] = s / L[i][i];
  }
  for (int i = 4; i >= 0; --i) {
    double s = y[i];
    for (int k = i + 1; k < 5; ++k) s -= L[k][i] * qdd[k];
    qdd[i] = s / L[i][i];
  }
}
