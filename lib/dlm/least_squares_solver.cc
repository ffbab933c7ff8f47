// SPDX-License-Identifier: BSD-3-Clause
// Minimum-norm least squares with a positive semidefinite S: pivoted Cholesky and a QR of the
// factor, both from LAPACK.
#include "dlm/internal/least_squares_solver.h"

#include <algorithm>
#include <cmath>

#include "dlm/internal/lapack_routines.h"

namespace dlm {

void LeastSquaresSolver::Resize(int n) {
  ResizeCommon(n);
  piv_.assign(n, 0);
  tau_.assign(n, 0.0);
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

void LeastSquaresSolver::SolveColumn(VectorRef z) {
  const int n = n_, r = rank_, one = 1;
  const int lwork = static_cast<int>(work_.size());
  for (int k = 0; k < n; ++k) c_[k] = b_[piv_[k] - 1];  // c = Pᵀ b
  int info = 0;
  dormqr_("L", "T", &n, &one, &r, A_.data(), &n, tau_.data(), c_.data(), &n, work_.data(), &lwork,
          &info, 1, 1);  // c = Qᵀ Pᵀ b
  const auto R = A_.topLeftCorner(r, r).triangularView<Eigen::Upper>();
  R.solveInPlace(c_.head(r));              // R⁻¹ (Qᵀ Pᵀ b)₁
  R.transpose().solveInPlace(c_.head(r));  // R⁻ᵀ R⁻¹ (Qᵀ Pᵀ b)₁
  c_.tail(n - r).setZero();
  dormqr_("L", "N", &n, &one, &r, A_.data(), &n, tau_.data(), c_.data(), &n, work_.data(), &lwork,
          &info, 1, 1);                                // Q [·; 0]
  for (int k = 0; k < n; ++k) z[piv_[k] - 1] = c_[k];  // z = P c
}

const char* const kRankDeficientHint =
    "; for the minimum-norm multipliers of a redundant or singular set pass --rank-deficient "
    "least-squares (MultiplierOptions::rank_deficient)";

}  // namespace dlm
