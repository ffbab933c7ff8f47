// SPDX-License-Identifier: BSD-3-Clause
// The column loop, the relative residual and the inconsistency report shared by the
// minimum-norm least-squares solvers (minimum_norm_solver.h).
#include "dlm/internal/minimum_norm_solver.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

void MinimumNormSolver::ResizeCommon(int n) {
  n_ = n;
  rank_ = 0;
  S_ = Matrix::Zero(n, n);
  A_ = Matrix::Zero(n, n);
  c_ = Vector::Zero(n);
  b_ = Vector::Zero(n);
}

double MinimumNormSolver::SolveInPlace(MatrixRef B, const double* scales) {
  double worst = 0.0;
  for (Eigen::Index col = 0; col < B.cols(); ++col) {
    auto z = B.col(col);
    b_ = z;
    if (rank_ == 0) {
      z.setZero();
    } else {
      SolveColumn(z);
    }
    // ‖S z − b‖ / max(‖b‖, β) with c_ as scratch.
    c_.noalias() = S_ * z;
    c_ -= b_;
    const double norm_b = std::max(b_.norm(), scales != nullptr ? scales[col] : 0.0);
    const double residual = c_.norm();
    if (residual > 0.0) worst = std::max(worst, norm_b > 0.0 ? residual / norm_b : HUGE_VAL);
  }
  return worst;
}

void SolveMinimumNorm(MinimumNormSolver& solver, MatrixRef B, const double* scales,
                      double tolerance, const char* name, const char* which, double t) {
  const double residual = solver.SolveInPlace(B, scales);
  if (residual <= tolerance) return;
  std::ostringstream os;
  os << "at t = " << t << ": the constraints are inconsistent: " << name << " (" << solver.size()
     << "×" << solver.size() << ") has numerical rank " << solver.rank()
     << " and the least-squares residual of " << which << " is |S z - b|/|b| = " << residual
     << ", above the tolerance " << tolerance
     << " (MultiplierOptions::inconsistency_tolerance): redundant constraints that contradict "
        "each other (no motion satisfies all of them); correct or remove the dependent ones";
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

}  // namespace dlm
