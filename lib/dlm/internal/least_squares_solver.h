// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Minimum-norm least-squares solves with a symmetric positive SEMIdefinite S, for the
/// multipliers at rank loss (S = J Z Jᵀ when the constraints are redundant or the configuration
/// is singular; docs/notes/rank_deficient.md). With τ = relative_pivot · max_j S_jj (the one
/// rank threshold of dlm, LinearSolverOptions::relative_pivot):
///
///     pivoted Cholesky   Pᵀ S P = L Lᵀ,  L n×r      (LAPACK dpstrf: stops at the first pivot
///                                                    ≤ τ, so r is the numerical rank)
///     QR of the factor   L = Q R,  R r×r            (LAPACK dgeqrf, applied by dormqr)
///     solution           z = S⁺ b = P Q R⁻ᵀ R⁻¹ Qᵀ Pᵀ b
///
/// z is the minimiser of ‖S z − b‖₂ of least norm (S⁺ = L⁺ᵀ L⁺ with L⁺ = R⁻¹ Qᵀ); the QR keeps
/// the condition number at cond(L) = √cond(S) instead of forming Lᵀ L. Each solve returns the
/// relative residual of minimum_norm_solver.h. All storage is sized by Resize; Factorize and
/// Solve allocate nothing.
#ifndef DLM_LEAST_SQUARES_SOLVER_H_
#define DLM_LEAST_SQUARES_SOLVER_H_

#include <vector>

#include "dlm/internal/minimum_norm_solver.h"

namespace dlm {

/// z = S⁺ b for symmetric positive semidefinite S (see the top of this file). Chosen over Eigen's
/// CompleteOrthogonalDecomposition, whose solve allocates a copy of the right-hand side and
/// Householder workspace in every call (docs/notes/rank_deficient.md). Cost: n³/3 + 2 n r² −
/// 2r³/3 flops per factorisation (about 3 times the ordinary Cholesky at r = n), which is why it
/// runs only when the ordinary factorisation refuses S.
class LeastSquaresSolver : public MinimumNormSolver {
 public:
  /// Storage for n×n matrices.
  explicit LeastSquaresSolver(int n = 0) { Resize(n); }
  /// Sizes the storage for n×n matrices (allocates; not for the hot path).
  void Resize(int n);

  /// Factorises S (n×n; only the lower triangle is read, the full S is kept for the residual):
  /// Pᵀ S P = L Lᵀ truncated at the first pivot ≤ relative_pivot · max_j S_jj, then L = Q R.
  /// Returns the numerical rank r (0 ≤ r ≤ n). Allocates nothing.
  int Factorize(const Eigen::Ref<const Matrix>& S, double relative_pivot) override;

 private:
  /// z = P Q R⁻ᵀ R⁻¹ Qᵀ Pᵀ b (A_ holds L = Q R in its first r columns).
  void SolveColumn(VectorRef z) override;

  std::vector<int> piv_;      ///< n, dpstrf's pivots (1-based): (Pᵀ b)_k = b[piv_k − 1]
  std::vector<double> tau_;   ///< n, the Householder scalars of Q
  std::vector<double> work_;  ///< LAPACK workspace (dpstrf 2n, dgeqrf, dormqr)
};

/// The sentence every refusal of a rank-deficient J Z Jᵀ ends with: how to get the
/// minimum-norm multipliers instead (the `dlm run` flag and the MultiplierOptions field).
extern const char* const kRankDeficientHint;

}  // namespace dlm

#endif  // DLM_LEAST_SQUARES_SOLVER_H_
