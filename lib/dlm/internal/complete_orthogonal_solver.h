// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Minimum-norm least-squares solves with a square matrix S that need not be symmetric, for the
/// first-order multiplier at rank loss (S = C G⁻¹ Cᵀ with an unsymmetric leading matrix G;
/// docs/notes/rank_deficient.md). A complete orthogonal decomposition, as LAPACK's dgelsy forms
/// it, with dlm's one rank threshold τ = relative_pivot · |R₁₁|
/// (LinearSolverOptions::relative_pivot):
///
///     QR with column pivoting   S P = Q R,  |R₁₁| ≥ |R₂₂| ≥ …      (LAPACK dgeqp3)
///     numerical rank            r = #{k : |R_kk| > τ}
///     RZ of the leading rows    R(1:r, :) = [T 0] Z,  T r×r        (LAPACK dtzrzf)
///     solution                  z = S⁺ b = P Zᵀ [T⁻¹ (Qᵀ b)(1:r); 0]  (dormqr, dormrz)
///
/// z is the minimiser of ‖S z − b‖₂ of least norm. Each solve returns the relative residual of
/// minimum_norm_solver.h. All storage is sized by Resize; Factorize and SolveInPlace allocate
/// nothing.
#ifndef DLM_COMPLETE_ORTHOGONAL_SOLVER_H_
#define DLM_COMPLETE_ORTHOGONAL_SOLVER_H_

#include <vector>

#include "dlm/internal/minimum_norm_solver.h"

namespace dlm {

/// z = S⁺ b for a square S (see the top of this file). The pivots |R_kk| play the part of the
/// pivots d_k of the pivoted Cholesky of a symmetric S (LeastSquaresSolver, which symmetric S keep
/// using): both scale like the singular values of S. Chosen over dgelsy itself, whose rank rule
/// is an incremental condition estimate rather than the pivot threshold of every other dlm path
/// and which refactorises for every right-hand side, and over Eigen's
/// CompleteOrthogonalDecomposition, whose solve allocates. Cost: 4n³/3 flops for the QR (about
/// twice an LU), so it runs only when the ordinary LU refuses S.
class CompleteOrthogonalSolver : public MinimumNormSolver {
 public:
  /// Storage for n×n matrices.
  explicit CompleteOrthogonalSolver(int n = 0) { Resize(n); }
  /// Sizes the storage for n×n matrices (allocates; not for the hot path).
  void Resize(int n);

  /// Factorises S (n×n): S P = Q R truncated at the first |R_kk| ≤ relative_pivot · |R₁₁|,
  /// then R(1:r, :) = [T 0] Z. Returns the numerical rank r (0 ≤ r ≤ n). Allocates nothing.
  int Factorize(const Eigen::Ref<const Matrix>& S, double relative_pivot) override;

 private:
  /// z = P Zᵀ [T⁻¹ (Qᵀ b)(1:r); 0] (A_ holds Q's reflectors below the diagonal, [T 0] Z above).
  void SolveColumn(VectorRef z) override;

  std::vector<int> jpvt_;      ///< n, dgeqp3's column pivots (1-based): z_{jpvt_k − 1} = w_k
  std::vector<double> tau_q_;  ///< n, the Householder scalars of Q
  std::vector<double> tau_z_;  ///< n, the Householder scalars of Z
  std::vector<double> work_;   ///< LAPACK workspace (dgeqp3, dtzrzf, dormqr, dormrz)
};

}  // namespace dlm

#endif  // DLM_COMPLETE_ORTHOGONAL_SOLVER_H_
