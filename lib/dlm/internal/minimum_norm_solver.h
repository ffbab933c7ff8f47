// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The common part of dlm's minimum-norm least-squares solvers z = S⁺ b for the multipliers at
/// rank loss (docs/notes/rank_deficient.md): LeastSquaresSolver (symmetric positive
/// semidefinite S: pivoted Cholesky) and CompleteOrthogonalSolver (any square S: QR with column
/// pivoting). Both find the numerical rank r by dlm's one pivot rule (LinearSolverOptions::
/// relative_pivot) and return, with every solve, the relative residual
///
///     ‖S z − b‖₂ / max(‖b‖₂, β)
///
/// with β the size of the terms b was summed from (given by the caller: b itself may cancel to
/// round-off, e.g. C y − d at a consistent start): round-off when b is in the range of S (a
/// consistent redundant set), of order one when it is not (an inconsistent set). All storage is
/// sized by the derived classes' Resize; Factorize and SolveInPlace allocate nothing.
#ifndef DLM_MINIMUM_NORM_SOLVER_H_
#define DLM_MINIMUM_NORM_SOLVER_H_

#include <Eigen/Dense>

#include "dlm/mechanical_system.h"

namespace dlm {

/// z = S⁺ b for an n×n S, the factorisation left to the derived class (see the top of this file).
class MinimumNormSolver {
 public:
  virtual ~MinimumNormSolver() = default;

  /// The n of the n×n matrices it factorises.
  int size() const { return n_; }
  /// The numerical rank r found by the last Factorize.
  int rank() const { return rank_; }
  /// Factorises S (n×n) and returns its numerical rank r (0 ≤ r ≤ n). Allocates nothing.
  virtual int Factorize(const Eigen::Ref<const Matrix>& S, double relative_pivot) = 0;
  /// B ← S⁺ B, column by column, for the last factorised S. Returns the largest relative
  /// residual ‖S z − b‖₂ / max(‖b‖₂, β_j) over the columns j, with β_j = scales[j] (0 when
  /// `scales` is null; a residual with a zero denominator counts as infinite). Allocates nothing.
  double SolveInPlace(MatrixRef B, const double* scales = nullptr);

 protected:
  /// Sizes the common storage for n×n matrices, rank 0 (allocates; not for the hot path).
  void ResizeCommon(int n);
  /// z ← S⁺ b_ for the last factorised S of rank r > 0 (b_ holds b; c_ is free scratch).
  virtual void SolveColumn(VectorRef z) = 0;

  int n_ = 0;     ///< the size of S
  int rank_ = 0;  ///< the numerical rank of the last factorised S
  Matrix S_;      ///< n×n, S (for the residual)
  Matrix A_;      ///< n×n, the derived class's factorisation
  Vector c_;      ///< n, scratch of the derived class's SolveColumn
  Vector b_;      ///< n, the right-hand side of the column being solved
};

/// B ← S⁺ B with the factorised `solver` (of S, named `name` in messages, e.g. "J Y Jᵀ") for the
/// multiplier(s) `which` at time t; `scales` as for MinimumNormSolver::SolveInPlace.
/// Throws Error(kSingularMatrix) stating the rank, the size and the residual when ‖S z − b‖/‖b‖
/// exceeds `tolerance` (an inconsistent set); never returns an averaged solution of contradicting
/// constraints. Allocates only when it throws.
void SolveMinimumNorm(MinimumNormSolver& solver, MatrixRef B, const double* scales,
                      double tolerance, const char* name, const char* which, double t);

}  // namespace dlm

#endif  // DLM_MINIMUM_NORM_SOLVER_H_
