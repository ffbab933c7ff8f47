// SPDX-License-Identifier: BSD-3-Clause
// Minimum-norm least squares with a square, possibly unsymmetric S: a complete orthogonal
// decomposition from LAPACK's QR with column pivoting and RZ factorisation.
#include "dlm/internal/complete_orthogonal_solver.h"

#include <algorithm>
#include <cmath>

#include "dlm/internal/lapack_routines.h"

namespace dlm {

void CompleteOrthogonalSolver::Resize(int n) {
  ResizeCommon(n);
  jpvt_.assign(n, 0);
  tau_q_.assign(n, 0.0);
  tau_z_.assign(n, 0.0);
  // Workspace: the largest of the optimal sizes LAPACK reports for the four calls on n×n (the
  // RZ for its largest case, n − 1 rows) and one column.
  int lwork = std::max(1, 3 * n + 1);
  if (n > 0) {
    const int query = -1, one = 1, lda = n, rows = std::max(1, n - 1), rest = n - rows;
    double best = 0.0;
    int info = 0;
    dgeqp3_(&n, &n, A_.data(), &lda, jpvt_.data(), tau_q_.data(), &best, &query, &info);
    lwork = std::max(lwork, static_cast<int>(best));
    dtzrzf_(&rows, &n, A_.data(), &lda, tau_z_.data(), &best, &query, &info);
    lwork = std::max(lwork, static_cast<int>(best));
    dormqr_("L", "T", &n, &one, &n, A_.data(), &lda, tau_q_.data(), c_.data(), &lda, &best, &query,
            &info, 1, 1);
    lwork = std::max(lwork, static_cast<int>(best));
    dormrz_("L", "T", &n, &one, &rows, &rest, A_.data(), &lda, tau_z_.data(), c_.data(), &lda,
            &best, &query, &info, 1, 1);
    lwork = std::max(lwork, static_cast<int>(best));
  }
  work_.assign(lwork, 0.0);
}

int CompleteOrthogonalSolver::Factorize(const Eigen::Ref<const Matrix>& S, double relative_pivot) {
  const int n = n_, lwork = static_cast<int>(work_.size());
  S_ = S;
  A_ = S;
  rank_ = 0;
  if (n == 0 || !S_.allFinite()) return rank_;
  std::fill(jpvt_.begin(), jpvt_.end(), 0);  // every column free to move
  int info = 0;
  dgeqp3_(&n, &n, A_.data(), &n, jpvt_.data(), tau_q_.data(), work_.data(), &lwork, &info);
  if (info != 0) return rank_;
  const double tol = relative_pivot * std::abs(A_(0, 0));
  while (rank_ < n && std::abs(A_(rank_, rank_)) > tol) ++rank_;
  const int r = rank_;
  if (r > 0 && r < n) {
    dtzrzf_(&r, &n, A_.data(), &n, tau_z_.data(), work_.data(), &lwork, &info);
  }
  return rank_;
}

void CompleteOrthogonalSolver::SolveColumn(VectorRef z) {
  const int n = n_, r = rank_, one = 1, rest = n - rank_;
  const int lwork = static_cast<int>(work_.size());
  c_ = b_;
  int info = 0;
  dormqr_("L", "T", &n, &one, &n, A_.data(), &n, tau_q_.data(), c_.data(), &n, work_.data(), &lwork,
          &info, 1, 1);                                                            // c = Qᵀ b
  A_.topLeftCorner(r, r).triangularView<Eigen::Upper>().solveInPlace(c_.head(r));  // T⁻¹
  c_.tail(rest).setZero();
  if (rest > 0) {
    dormrz_("L", "T", &n, &one, &r, &rest, A_.data(), &n, tau_z_.data(), c_.data(), &n,
            work_.data(), &lwork, &info, 1, 1);  // Zᵀ [T⁻¹ (Qᵀ b)(1:r); 0]
  }
  for (int k = 0; k < n; ++k) z[jpvt_[k] - 1] = c_[k];  // z = P c
}

}  // namespace dlm
