// Minimum-norm least squares with a positive semidefinite S: pivoted Cholesky and a QR of the
// factor, both from LAPACK.
#include "dlm/least_squares_solver.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dlm/error.h"
#include "dlm/lapack_routines.h"

namespace dlm {

void LeastSquaresSolver::Resize(int n) {
  n_ = n;
  rank_ = 0;
  S_ = Matrix::Zero(n, n);
  A_ = Matrix::Zero(n, n);
  piv_.assign(n, 0);
  tau_.assign(n, 0.0);
  c_ = Vector::Zero(n);
  b_ = Vector::Zero(n);
  // Workspace: the larger of dpstrf's 2n and the optimal sizes LAPACK reports for dgeqrf on
  // n×n and for dormqr with one column.
  int lwork = std::max(1, 2 * n);
  if (n > 0) {
    const int query = -1, one = 1, lda = n;
    double best = 0.0;
    int info = 0;
    dgeqrf_(&n, &n, A_.data(), &lda, tau_.data(), &best, &query, &info);
    lwork = std::max(lwork, static_cast<int>(best));
    dormqr_("L", "T", &n, &one, &n, A_.data(), &lda, tau_.data(), c_.data(), &lda, &best, &query,
            &info, 1, 1);
    lwork = std::max(lwork, static_cast<int>(best));
  }
  work_.assign(lwork, 0.0);
}

int LeastSquaresSolver::Factorize(const Eigen::Ref<const Matrix>& S, double relative_pivot) {
  const int n = n_;
  S_ = S.selfadjointView<Eigen::Lower>();
  A_ = S_;
  const double largest = n > 0 ? S_.diagonal().maxCoeff() : 0.0;
  rank_ = 0;
  if (!(largest > 0.0) || !std::isfinite(largest)) return rank_;  // S = 0 (or not finite): r = 0
  const double tol = relative_pivot * largest;
  int info = 0;
  dpstrf_("L", &n, A_.data(), &n, piv_.data(), &rank_, &tol, work_.data(), &info, 1);
  if (info < 0) rank_ = 0;
  const int r = rank_;
  if (r == 0) return rank_;
  // L is the lower trapezoid of the first r columns; the rest of A_ is dpstrf's scratch.
  for (int j = 0; j < r; ++j) A_.col(j).head(j).setZero();
  const int lwork = static_cast<int>(work_.size());
  dgeqrf_(&n, &r, A_.data(), &n, tau_.data(), work_.data(), &lwork, &info);
  return rank_;
}

double LeastSquaresSolver::SolveInPlace(MatrixRef B, const double* scales) {
  const int n = n_, r = rank_, one = 1;
  const int lwork = static_cast<int>(work_.size());
  double worst = 0.0;
  for (Eigen::Index col = 0; col < B.cols(); ++col) {
    auto z = B.col(col);
    b_ = z;
    if (r == 0) {
      z.setZero();
    } else {
      for (int k = 0; k < n; ++k) c_[k] = b_[piv_[k] - 1];  // c = Pᵀ b
      int info = 0;
      dormqr_("L", "T", &n, &one, &r, A_.data(), &n, tau_.data(), c_.data(), &n, work_.data(),
              &lwork, &info, 1, 1);  // c = Qᵀ Pᵀ b
      const auto R = A_.topLeftCorner(r, r).triangularView<Eigen::Upper>();
      R.solveInPlace(c_.head(r));              // R⁻¹ (Qᵀ Pᵀ b)₁
      R.transpose().solveInPlace(c_.head(r));  // R⁻ᵀ R⁻¹ (Qᵀ Pᵀ b)₁
      c_.tail(n - r).setZero();
      dormqr_("L", "N", &n, &one, &r, A_.data(), &n, tau_.data(), c_.data(), &n, work_.data(),
              &lwork, &info, 1, 1);                        // Q [·; 0]
      for (int k = 0; k < n; ++k) z[piv_[k] - 1] = c_[k];  // z = P c
    }
    worst = std::max(worst, RelativeResidual(S_, z, b_, scales != nullptr ? scales[col] : 0.0, c_));
  }
  return worst;
}

const char* const kRankDeficientHint =
    "; for the minimum-norm multipliers of a redundant or singular set pass --rank-deficient "
    "least-squares (MultiplierOptions::rank_deficient)";

void SolveMinimumNorm(LeastSquaresSolver& least_squares, MatrixRef B, const double* scales,
                      double tolerance, const char* name, const char* which, double t) {
  const double residual = least_squares.SolveInPlace(B, scales);
  if (residual <= tolerance) return;
  ThrowInconsistent(residual, tolerance, least_squares.size(), least_squares.rank(), name, which,
                    t);
}

double RelativeResidual(const Matrix& S, ConstVectorRef z, ConstVectorRef b, double beta,
                        VectorRef scratch) {
  scratch.noalias() = S * z;
  scratch -= b;
  const double norm_b = std::max(b.norm(), beta);
  const double residual = scratch.norm();
  if (!(residual > 0.0)) return 0.0;
  return norm_b > 0.0 ? residual / norm_b : HUGE_VAL;
}

void ThrowInconsistent(double residual, double tolerance, int n, int rank, const char* name,
                       const char* which, double t) {
  std::ostringstream os;
  os << "at t = " << t << ": the constraints are inconsistent: " << name << " (" << n << "×" << n
     << ") has numerical rank " << rank << " and the least-squares residual of " << which
     << " is |S z - b|/|b| = " << residual << ", above the tolerance " << tolerance
     << " (MultiplierOptions::inconsistency_tolerance): redundant constraints that contradict "
        "each other (no motion satisfies all of them); correct or remove the dependent ones";
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

}  // namespace dlm
