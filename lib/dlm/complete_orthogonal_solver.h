/// \file
/// Minimum-norm least-squares solves with a square matrix S that need not be symmetric, for the
/// first-order multiplier at rank loss (S = C G⁻¹ Cᵀ with an unsymmetric leading matrix G;
/// docs/notes/rank_deficient.md). A complete orthogonal decomposition, as LAPACK's dgelsy forms
/// it, with dlm's one rank threshold τ = relative_pivot · |R₁₁| (SpdSolverOptions::relative_pivot):
///
///     QR with column pivoting   S P = Q R,  |R₁₁| ≥ |R₂₂| ≥ …      (LAPACK dgeqp3)
///     numerical rank            r = #{k : |R_kk| > τ}
///     RZ of the leading rows    R(1:r, :) = [T 0] Z,  T r×r        (LAPACK dtzrzf)
///     solution                  z = S⁺ b = P Zᵀ [T⁻¹ (Qᵀ b)(1:r); 0]  (dormqr, dormrz)
///
/// z is the minimiser of ‖S z − b‖₂ of least norm. The pivots |R_kk| play the part of the pivots
/// d_k of the pivoted Cholesky of a symmetric S (LeastSquaresSolver, which symmetric S keep
/// using): both scale like the singular values of S. Each solve returns the relative residual
/// ‖S z − b‖₂ / max(‖b‖₂, β) (β the size of the terms b was summed from, given by the caller).
/// Chosen over dgelsy itself, whose rank rule is an incremental condition estimate rather than
/// the pivot threshold of every other dlm path and which refactorises for every right-hand side,
/// and over Eigen's CompleteOrthogonalDecomposition, whose solve allocates. All storage is sized
/// by Resize; Factorize and SolveInPlace allocate nothing. Cost: 4n³/3 flops for the QR (about
/// twice an LU), so it runs only when the ordinary LU refuses S.
#ifndef DLM_COMPLETE_ORTHOGONAL_SOLVER_H_
#define DLM_COMPLETE_ORTHOGONAL_SOLVER_H_

#include <Eigen/Dense>
#include <vector>

#include "dlm/mechanical_system.h"

namespace dlm {

/// z = S⁺ b for a square S (see the top of this file).
class CompleteOrthogonalSolver {
 public:
  /// Storage for n×n matrices.
  explicit CompleteOrthogonalSolver(int n = 0) { Resize(n); }
  /// Sizes the storage for n×n matrices (allocates; not for the hot path).
  void Resize(int n);
  /// The n of the n×n matrices it factorises.
  int size() const { return n_; }

  /// Factorises S (n×n): S P = Q R truncated at the first |R_kk| ≤ relative_pivot · |R₁₁|,
  /// then R(1:r, :) = [T 0] Z. Returns the numerical rank r (0 ≤ r ≤ n). Allocates nothing.
  int Factorize(const Eigen::Ref<const Matrix>& S, double relative_pivot);
  /// The numerical rank r found by the last Factorize.
  int rank() const { return rank_; }
  /// B ← S⁺ B, column by column, for the last factorised S. Returns the largest relative
  /// residual ‖S z − b‖₂ / max(‖b‖₂, β_j) over the columns j, with β_j = scales[j] (0 when
  /// `scales` is null; a residual with a zero denominator counts as infinite). Allocates nothing.
  double SolveInPlace(MatrixRef B, const double* scales = nullptr);

 private:
  int n_ = 0;
  int rank_ = 0;
  Matrix S_;                   ///< n×n, S (for the residual)
  Matrix A_;                   ///< n×n, Q's reflectors below the diagonal, [T 0] Z above
  std::vector<int> jpvt_;      ///< n, dgeqp3's column pivots (1-based): z_{jpvt_k − 1} = w_k
  std::vector<double> tau_q_;  ///< n, the Householder scalars of Q
  std::vector<double> tau_z_;  ///< n, the Householder scalars of Z
  std::vector<double> work_;   ///< LAPACK workspace (dgeqp3, dtzrzf, dormqr, dormrz)
  Vector c_, b_;               ///< n, a column in the transformed basis; the right-hand side
};

/// B ← S⁺ B with the factorised `solver` (of S, named `name` in messages, e.g. "C Z Cᵀ") for the
/// multiplier(s) `which` at time t; throws Error(kSingularMatrix) with the rank, the size and
/// the residual when it exceeds `tolerance` (an inconsistent set), as the symmetric
/// SolveMinimumNorm (least_squares_solver.h) does. Allocates only when it throws.
void SolveMinimumNorm(CompleteOrthogonalSolver& solver, MatrixRef B, const double* scales,
                      double tolerance, const char* name, const char* which, double t);

}  // namespace dlm

#endif  // DLM_COMPLETE_ORTHOGONAL_SOLVER_H_
