// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The right-hand side of a constrained mechanical system with its multipliers solved in every
/// evaluation (docs/method.md §3): the discrete multiplier (formulation B, the method), the
/// classical one (formulation A) or the classical one with Baumgarte stabilisation (§7.8), with
/// holonomic and velocity-level constraints and the weightings X, Y. Dense linear algebra.
#ifndef DLM_MECHANICAL_RHS_H_
#define DLM_MECHANICAL_RHS_H_

#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "dlm/internal/dense_cholesky.h"
#include "dlm/internal/dense_multiplier_kernel.h"
#include "dlm/internal/least_squares_solver.h"
#include "dlm/mechanical_system.h"
#include "dlm/internal/mechanical_workspace.h"
#include "dlm/multiplier_options.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

/// With J = [C; A] (the m holonomic rows, then the nv velocity-level rows), f = B + F and the
/// residuals V = [C y − d; A y − b], an evaluation at (t, x, y) computes
///
///     discrete:  μ = −(C X Cᵀ)⁻¹ (C y − d + P_n/h)
///                λ = −(J Y Jᵀ)⁻¹ (J M⁻¹ f + [Ċy − ḋ; Ȧy − ḃ] + V_n/h)
///     classical: μ = 0,   λ = −(J Y Jᵀ)⁻¹ (J M⁻¹ f + [Ċy − ḋ; Ȧy − ḃ])
///     Baumgarte: μ = 0,   λ as classical with + 2α V + β² [P; 0] added in the parentheses
///
///     ẋ = y + X Cᵀ μ,   ẏ = M⁻¹ f + Y Jᵀ λ
///
/// With X = Y (both identity or both M⁻¹) C X Cᵀ is the leading block of J Y Jᵀ and shares its
/// Cholesky factorisation. The model is evaluated by ONE MechanicalSystem::Evaluate pass per
/// right-hand side (M, B + F, C, d, Ċy − ḋ), and the linear algebra is a DenseMultiplierKernel:
/// at compile-time sizes for small systems, at run-time sizes otherwise. All storage is sized in
/// the constructor; evaluations allocate nothing. The model must outlive this object.
///
/// Rank loss (options.rank_deficient = kLeastSquares): when the kernel refuses J Y Jᵀ (or
/// C X Cᵀ), the same formulas are solved for the minimum-norm multipliers z = S⁺ b
/// (LeastSquaresSolver: pivoted Cholesky and QR, LAPACK) on the kernel's refused matrix; a
/// residual ‖S z − b‖/‖b‖ above options.inconsistency_tolerance stops the evaluation as an
/// inconsistent set. That path is out of line and cold: the full-rank one does not pay for it.
class MechanicalRhs : public SteppedRhs, private internal::MechanicalWorkspace {
 public:
  /// Throws Error(kIllInput) for invalid options or inconsistent model sizes.
  MechanicalRhs(const MechanicalSystem& system, const MultiplierOptions& options);

  /// The model.
  const MechanicalSystem& system() const { return system_; }
  /// The options it was built with.
  const MultiplierOptions& options() const { return options_; }
  /// Number of positions (the state is (x, y), 2 nq entries).
  int nq() const { return nq_; }

  int state_size() const override { return 2 * nq_; }
  int num_position_residuals() const override { return nc_; }
  int num_velocity_residuals() const override { return nc_ + nv_; }
  int num_lambda() const override { return nc_ + nv_; }

  /// True when the linear algebra runs at compile-time sizes (MakeDenseMultiplierKernel).
  bool fixed_size_kernel() const { return kernel_->fixed_size(); }

  /// P = P(x,t) (m) and V = [C y − d; A y − b] (m + nv) at (t, state).
  void Violations(double t, const double* state, VectorRef P, VectorRef V) override;
  void EvaluateForOutput(double t, const double* state) override;
  /// [Ċy − ḋ; Ȧy − ḃ] at (t, state), from the model (for CorrectorTerms).
  void AccelerationTerms(double t, const double* state, VectorRef acc) override;
  const Vector& lambda() const override { return lambda_; }
  const Vector& mu() const override { return mu_; }

 private:
  void Compute(double t, const double* state, double* state_dot, bool count) override;
  /// Factorises M_ (the model's M at the stage) in the kernel; throws when it is refused.
  void FactorizeMass(double t, bool count);
  /// Throws Error(kSingularMatrix) for the refused matrix `refused` called `name`, ending with
  /// kRankDeficientHint when `hint` (a constraint matrix, not M).
  [[noreturn]] void ThrowRefused(const Eigen::Ref<const Matrix>& refused, const char* name,
                                 double t, bool hint) const;
  /// After the kernel refused `refused` (named `name`): with `least_squares` given (rank loss
  /// allowed) factorises it there, counts the rank when `count` and returns true; otherwise
  /// throws as ThrowRefused. Out of line and cold.
  bool FactorizeRefused(LeastSquaresSolver* least_squares, const Eigen::Ref<const Matrix>& refused,
                        const char* name, double t, bool count);
  /// The least-squares counterpart of DenseMultiplierKernel::Solve, when J Y Jᵀ
  /// (`velocity_deficient`) or C X Cᵀ (`position_deficient`) was refused: μ (when `with_mu`)
  /// and λ from mu_ and lambda_ (holding ρ_μ, ρ_λ), the accepted system through the kernel,
  /// the refused one as z = −S⁺ ρ; then ẋ += W_x μ, ẏ += W_y λ. Out of line and cold.
  void SolveAtRankLoss(double t, ConstVectorRef y, bool with_mu, bool velocity_deficient,
                       bool position_deficient, double* x_dot, double* y_dot);
  /// μ ← −(C Y Cᵀ)⁺ μ at rank loss of J Y Jᵀ with X = Y (its leading block, on its own when
  /// nv > 0).
  void SharedMuAtRankLoss(double t, ConstVectorRef y);
  /// b ← S⁺ b with the least-squares factor of S (named `name`) for the multiplier `which`;
  /// throws Error(kSingularMatrix) with the residual when the set is inconsistent.
  void SolveLeastSquares(LeastSquaresSolver& least_squares, VectorRef b, double scale,
                         const char* name, const char* which, double t) {
    SolveMinimumNorm(least_squares, b, &scale, options_.inconsistency_tolerance, name, which, t);
  }
  /// The sizes of the terms the right-hand sides of μ (‖C‖ ‖y‖ + ‖d‖ + ‖P_n‖/h) and of λ
  /// (‖J‖ ‖M⁻¹f‖ + ‖acc‖ + ‖V_n‖/h + Baumgarte terms) are summed from, at the current stage.
  double MuScale(ConstVectorRef y) const;
  /// See MuScale.
  double LambdaScale() const;
  /// The user's X or Y (Weighting::kUser; `matrix` is options_.x_matrix or y_matrix) at (t, x),
  /// written into user_weight_; returns its values.
  const double* UserWeight(const WeightFn& matrix, double t, ConstVectorRef x);

  const MechanicalSystem& system_;
  const MultiplierOptions options_;
  const bool x_shares_y_;  ///< X = Y: one factorisation serves μ and λ
  std::string s_y_name_;   ///< "C M⁻¹ Cᵀ", "[C; A] Y [C; A]ᵀ", … for messages

  /// Workspace, sized once.
  std::unique_ptr<DenseMultiplierKernel> kernel_;  ///< factorisations and solves
  Matrix M_;                                       ///< n×n mass matrix
  Matrix J_;                                       ///< nk×n, [C; A]
  Matrix user_weight_;                             ///< n×n, a user-supplied X or Y
  LeastSquaresSolver least_squares_y_;             ///< J Y Jᵀ at rank loss (kLeastSquares only)
  LeastSquaresSolver least_squares_x_;             ///< C X Cᵀ at rank loss (kLeastSquares only)
  DenseCholesky chol_S_x_;  ///< C Y Cᵀ, the leading block of a refused J Y Jᵀ (nv > 0)
  // f_, acc_, d_, b_, P_, V_, lambda_, mu_, scratch_dot_ and the sizes: MechanicalWorkspace.
};

}  // namespace dlm

#endif  // DLM_MECHANICAL_RHS_H_
