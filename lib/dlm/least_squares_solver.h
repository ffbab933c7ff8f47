/// \file
/// Minimum-norm least-squares solves with a symmetric positive SEMIdefinite S, for the
/// multipliers at rank loss (S = J Z Jᵀ when the constraints are redundant or the configuration
/// is singular; docs/notes/rank_deficient.md). With τ = relative_pivot · max_j S_jj (the one
/// rank threshold of dlm, SpdSolverOptions::relative_pivot):
///
///     pivoted Cholesky   Pᵀ S P = L Lᵀ,  L n×r      (LAPACK dpstrf: stops at the first pivot
///                                                    ≤ τ, so r is the numerical rank)
///     QR of the factor   L = Q R,  R r×r            (LAPACK dgeqrf, applied by dormqr)
///     solution           z = S⁺ b = P Q R⁻ᵀ R⁻¹ Qᵀ Pᵀ b
///
/// z is the minimiser of ‖S z − b‖₂ of least norm (S⁺ = L⁺ᵀ L⁺ with L⁺ = R⁻¹ Qᵀ); the QR keeps
/// the condition number at cond(L) = √cond(S) instead of forming Lᵀ L. Each solve also returns
/// the relative residual ‖S z − b‖₂ / max(‖b‖₂, β), with β the size of the terms b was summed
/// from (given by the caller: b itself may cancel to round-off, e.g. C y − d at a consistent
/// start): round-off when b is in the range of S (a consistent redundant set), of order one
/// when it is not (an inconsistent set). Chosen over Eigen's
/// CompleteOrthogonalDecomposition because its solve allocates a copy of the right-hand side and
/// Householder workspace in every call; here all storage is sized by Resize and Factorize and
/// Solve allocate nothing. Cost: n³/3 + 2 n r² − 2r³/3 flops per factorisation (about 3 times
/// the ordinary Cholesky at r = n), which is why it runs only when the ordinary factorisation
/// refuses S.
#ifndef DLM_LEAST_SQUARES_SOLVER_H_
#define DLM_LEAST_SQUARES_SOLVER_H_

#include <Eigen/Dense>
#include <vector>

#include "dlm/mechanical_system.h"

namespace dlm {

/// z = S⁺ b for symmetric positive semidefinite S (see the top of this file).
class LeastSquaresSolver {
 public:
  /// Storage for n×n matrices.
  explicit LeastSquaresSolver(int n = 0) { Resize(n); }
  /// Sizes the storage for n×n matrices (allocates; not for the hot path).
  void Resize(int n);
  /// The n of the n×n matrices it factorises.
  int size() const { return n_; }

  /// Factorises S (n×n; only the lower triangle is read, the full S is kept for the residual):
  /// Pᵀ S P = L Lᵀ truncated at the first pivot ≤ relative_pivot · max_j S_jj, then L = Q R.
  /// Returns the numerical rank r (0 ≤ r ≤ n). Allocates nothing.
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
  Matrix S_;                  ///< n×n, the full S (for the residual)
  Matrix A_;                  ///< n×n, dpstrf's work copy; then L = Q R in its first r columns
  std::vector<int> piv_;      ///< n, dpstrf's pivots (1-based): (Pᵀ b)_k = b[piv_k − 1]
  std::vector<double> tau_;   ///< n, the Householder scalars of Q
  std::vector<double> work_;  ///< LAPACK workspace (dpstrf 2n, dgeqrf, dormqr)
  Vector c_, b_;              ///< n, a column in the pivoted order; the right-hand side
};

/// The sentence every refusal of a rank-deficient J Z Jᵀ ends with: how to get the
/// minimum-norm multipliers instead (the `dlm run` flag and the MultiplierOptions field).
extern const char* const kRankDeficientHint;

/// B ← S⁺ B with the factorised `least_squares` (of S, named `name` in messages, e.g. "J Y Jᵀ")
/// for the multiplier(s) `which` at time t; `scales` as for LeastSquaresSolver::SolveInPlace.
/// Throws Error(kSingularMatrix) stating the rank, the size and the residual when ‖S z − b‖/‖b‖
/// exceeds `tolerance` (an inconsistent set); never returns an averaged solution of contradicting
/// constraints. Allocates only when it throws.
void SolveMinimumNorm(LeastSquaresSolver& least_squares, MatrixRef B, const double* scales,
                      double tolerance, const char* name, const char* which, double t);

/// ‖S z − b‖₂ / max(‖b‖₂, β), with S z − b formed in `scratch` (n entries): the relative
/// residual of a least-squares solve (HUGE_VAL for a nonzero residual over a zero denominator,
/// 0 for a zero residual). Allocates nothing.
double RelativeResidual(const Matrix& S, ConstVectorRef z, ConstVectorRef b, double beta,
                        VectorRef scratch);

/// Throws Error(kSingularMatrix): the constraints are inconsistent, S (named `name`, n×n) has
/// numerical rank `rank` and the least-squares residual of `which` at time t is `residual`,
/// above `tolerance` (MultiplierOptions::inconsistency_tolerance).
[[noreturn]] void ThrowInconsistent(double residual, double tolerance, int n, int rank,
                                    const char* name, const char* which, double t);

}  // namespace dlm

#endif  // DLM_LEAST_SQUARES_SOLVER_H_
