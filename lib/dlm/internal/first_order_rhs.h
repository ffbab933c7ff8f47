// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The right-hand side of a first-order constrained system (docs/method.md §1, §3; paper §3), its
/// multiplier solved in every evaluation:
///
///     discrete:  λ = −(C Z Cᵀ)⁻¹ (C G⁻¹ (B + F) − d + P_n/h)
///     classical: λ = −(C Z Cᵀ)⁻¹ (C G⁻¹ (B + F) − d)                 (Ṗ = 0)
///     Baumgarte: λ = −(C Z Cᵀ)⁻¹ (C G⁻¹ (B + F) − d + α P)           (Ṗ + α P = 0)
///
///     ẋ = G⁻¹ (B + F) + Z Cᵀ λ
///
/// Z ∈ {I, G⁻¹, user SPD}. G and C Z Cᵀ are factorised by LU (G need not be symmetric); rank
/// loss: FirstOrderRhs. All storage is sized in the constructor (the least-squares solvers when
/// least squares is asked for); evaluations allocate nothing.
#ifndef DLM_FIRST_ORDER_RHS_H_
#define DLM_FIRST_ORDER_RHS_H_

#include "dlm/internal/complete_orthogonal_solver.h"
#include "dlm/internal/dense_lu.h"
#include "dlm/first_order_system.h"
#include "dlm/internal/least_squares_solver.h"
#include "dlm/multiplier_options.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

/// The RHS of a FirstOrderSystem with its multiplier (formulas at the top of this file). When the
/// LU refuses C Z Cᵀ (redundant constraints, a singular configuration) and
/// MultiplierOptions::rank_deficient is kLeastSquares, λ is the minimum-norm least-squares
/// solution λ = −(C Z Cᵀ)⁺ b instead: by LeastSquaresSolver (pivoted Cholesky) where C Z Cᵀ is
/// symmetric (Z = I or user SPD), by CompleteOrthogonalSolver (QR with column pivoting) where it
/// need not be (Z = G⁻¹); an inconsistent set (‖S λ + b‖ / max(‖b‖, β) above
/// inconsistency_tolerance, β = ‖C‖ ‖G⁻¹(B + F)‖ + ‖d‖ + ‖P_n‖/h or α ‖P‖) is reported, never
/// averaged (docs/notes/rank_deficient.md).
class FirstOrderRhs : public SteppedRhs {
 public:
  /// Throws Error(kIllInput) for invalid options or sizes. The model must outlive this object.
  FirstOrderRhs(const FirstOrderSystem& system, const MultiplierOptions& options);

  /// The model.
  const FirstOrderSystem& system() const { return system_; }

  int state_size() const override { return nx_; }
  int num_position_residuals() const override { return nc_; }
  int num_velocity_residuals() const override { return 0; }
  int num_lambda() const override { return nc_; }

  /// P = P(x,t) (m); V is empty.
  void Violations(double t, const double* state, VectorRef P, VectorRef V) override;
  void EvaluateForOutput(double t, const double* state) override;
  /// P_eff = P(x) − C (x − a) + γ d (no velocity rows; see SteppedRhs::CorrectorTerms).
  void CorrectorTerms(double t, const double* state, const double* a, double gamma,
                      VectorRef P_eff, VectorRef V_eff) override;
  /// out = w − Z Cᵀ (C Z Cᵀ)⁻¹ C w (see SteppedRhs::ProjectOntoTangent).
  void ProjectOntoTangent(double t, const double* state, const double* w, double* out) override;
  const Vector& lambda() const override { return lambda_; }
  /// Always empty: the first-order class has no position multiplier μ.
  const Vector& mu() const override { return mu_; }

 private:
  void Compute(double t, const double* state, double* state_dot, bool count) override;
  void Factorize(DenseLu& lu, const Matrix& A, const char* name, double t, bool count);
  void FactorizeG(double t, ConstVectorRef x, bool count);
  /// Factorises S = C Z Cᵀ; true when the LU refused it and the least-squares solver took over.
  bool FactorizeS(double t, bool count);
  /// The rank-loss branch of FactorizeS: the rank-revealing factorisation, or the error.
  bool FactorizeSRefused(double t, bool count);
  /// λ ← S⁺ λ (λ holding the right-hand side b), reporting an inconsistent set.
  void LambdaAtRankLoss(double t);
  /// The least-squares solver for this S: least_squares_ (symmetric) or orthogonal_.
  MinimumNormSolver& LeastSquares() {
    if (symmetric_S_) return least_squares_;
    return orthogonal_;
  }

  const FirstOrderSystem& system_;
  const MultiplierOptions options_;
  const int nx_, nc_;

  Matrix G_;  ///< n×n
  DenseLu lu_G_;
  Matrix C_;  ///< m×n
  Matrix W_;  ///< n×m, Z Cᵀ
  Matrix S_;  ///< m×m, C Z Cᵀ
  DenseLu lu_S_;
  bool symmetric_S_;                     ///< Z = I or user SPD: C Z Cᵀ symmetric semidefinite
  LeastSquaresSolver least_squares_;     ///< symmetric S at rank loss
  CompleteOrthogonalSolver orthogonal_;  ///< unsymmetric S (Z = G⁻¹) at rank loss
  Matrix user_weight_;
  Vector f_;       ///< n: B + F, then G⁻¹ (B + F)
  Vector d_;       ///< m
  Vector P_;       ///< m (Baumgarte)
  Vector lambda_;  ///< m
  Vector mu_;      ///< empty
  Vector scratch_dot_;
  Vector corrector_w_;  ///< n: x − a at a corrector
};

}  // namespace dlm

#endif  // DLM_FIRST_ORDER_RHS_H_
