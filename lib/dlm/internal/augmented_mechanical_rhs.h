// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The multipliers of docs/method.md §3 for mechanical systems with a sparse constant mass that is
/// not block-diagonal (the banded consistent masses of natural coordinates, IFToMM A02): with
/// Y = M⁻¹, C M⁻¹ Cᵀ would be dense, so instead of forming it the augmented system
///
///     [M  Jᵀ] [u]   [g]                 w = (J M⁻¹ Jᵀ)⁻¹ (J M⁻¹ g − h)
///     [J  0 ] [w] = [h]    has          u = M⁻¹ (g − Jᵀ w)
///
/// and is solved with SuiteSparse KLU (the SUNDIALS way: analyse once, refactor with the kept
/// pivot sequence, a full factorisation when klu_l_rcond drops below
/// linear_solver.klu_rcond_threshold). Two right-hand sides, one factorisation:
///
///     λ column:  g = B + F,  h = −(Ċy − ḋ + V_n/h)     ⇒  u = ẏ,      w = −λ
///     μ column:  g = 0,      h = −(C y − d + P_n/h)    ⇒  u = ẋ − y,  w = −μ
///
/// (classical: no μ, no V_n/h; Baumgarte: h = −(Ċy − ḋ + 2αV + β²P)). X = Y = M⁻¹ only, holonomic
/// constraints only (nv = 0). Rank loss: AugmentedMechanicalRhs.
#ifndef DLM_AUGMENTED_MECHANICAL_RHS_H_
#define DLM_AUGMENTED_MECHANICAL_RHS_H_

#include <klu.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "dlm/internal/dense_cholesky.h"
#include "dlm/internal/least_squares_solver.h"
#include "dlm/mechanical_system.h"
#include "dlm/internal/mechanical_workspace.h"
#include "dlm/multiplier_options.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

/// The RHS of a MechanicalSystem with a declared sparse Jacobian and sparse constant mass, on
/// the augmented system (see the top of this file). The first evaluation's full factorisation
/// allocates KLU's numeric object; later ones refactor in place (allocation-free while the pivot
/// sequence holds).
///
/// Rank loss: the augmented matrix counts as singular when KLU finds a zero pivot or
/// klu_l_rcond ≤ linear_solver.relative_pivot (the one rank threshold, here on the pivots of
/// K). Then, with rank_deficient = kLeastSquares, the evaluation is redone densely:
/// S = J M⁻¹ Jᵀ and the minimum-norm multipliers by LeastSquaresSolver (the dense storage, about
/// n² + 3 m² doubles, is sized at the first rank loss); otherwise Error(kSingularMatrix) with
/// the rank of S.
class AugmentedMechanicalRhs : public SteppedRhs, private internal::MechanicalWorkspace {
 public:
  /// Throws Error(kIllInput) when the model declares no sparse Jacobian or sparse constant mass,
  /// has velocity-level constraints, for weights other than inverse-mass, or invalid options.
  AugmentedMechanicalRhs(const MechanicalSystem& system, const MultiplierOptions& options);
  /// Frees KLU's symbolic and numeric objects.
  ~AugmentedMechanicalRhs() override;
  /// Not copyable (owns KLU objects).
  AugmentedMechanicalRhs(const AugmentedMechanicalRhs&) = delete;
  /// Not copyable (owns KLU objects).
  AugmentedMechanicalRhs& operator=(const AugmentedMechanicalRhs&) = delete;

  int state_size() const override { return 2 * nq_; }
  int num_position_residuals() const override { return nc_; }
  int num_velocity_residuals() const override { return nc_; }
  int num_lambda() const override { return nc_; }

  void Violations(double t, const double* state, VectorRef P, VectorRef V) override;
  void EvaluateForOutput(double t, const double* state) override;
  /// [Ċy − ḋ; Ȧy − ḃ] at (t, state), from the model (for CorrectorTerms).
  void AccelerationTerms(double t, const double* state, VectorRef acc) override;
  const Vector& lambda() const override { return lambda_; }
  const Vector& mu() const override { return mu_; }
  std::string LinearSolverDescription() const override {
    return "klu on the augmented system [M Jᵀ; J 0] (sparse mass, " + std::to_string(nq_ + nc_) +
           "×" + std::to_string(nq_ + nc_) + ", " + std::to_string(Ki_.size()) + " entries)";
  }

 private:
  void Compute(double t, const double* state, double* state_dot, bool count) override;
  /// f_ = B + F at (t, state): the model's Forces, or M a from the free motion's a = M⁻¹ (B + F)
  /// (its ẋ then in free_dot_).
  void LoadForces(double t, const double* state);
  /// Refills J's entries of K and factorises it; false when K counts as singular.
  bool FactorizeAugmented(bool count);
  /// The evaluation by dense least squares at rank loss (or the diagnosis when not allowed).
  void ComputeDense(double t, const double* state, double* state_dot, bool count);
  /// rhs_λ's h = −(acc + …) and, with μ, rhs_μ's h, from the current J, y, acc, d.
  void ConstraintRightHandSides(double t, const double* state, bool with_mu, VectorRef h_lambda,
                                VectorRef h_mu);

  const MechanicalSystem& system_;
  const MultiplierOptions options_;
  std::vector<std::pair<std::int64_t, std::int64_t>> pattern_J_;
  std::vector<double> J_;              ///< J's values in pattern order
  std::vector<std::pair<std::int64_t, std::int64_t>> pattern_M_;  ///< M's entries (constant)
  std::vector<double> M_values_;       ///< M's values in pattern order
  Vector free_dot_;                    ///< 2n: the free motion (ẋ, M⁻¹ (B + F)), when set
  std::vector<std::int64_t> Kp_, Ki_;  ///< K in CSC, (n + m)×(n + m)
  std::vector<double> Kx_;
  std::vector<std::int64_t> J_in_K_;  ///< 2 per J entry: its positions (lower, upper) in Kx_
  klu_l_common common_;
  klu_l_symbolic* symbolic_ = nullptr;
  klu_l_numeric* numeric_ = nullptr;

  // f_, acc_, d_, P_, V_, lambda_, mu_, scratch_dot_ and the sizes (nv = 0): MechanicalWorkspace.
  Vector Jy_;   ///< m: J y
  Matrix rhs_;  ///< (n + m)×2: column 0 μ, column 1 λ

  /// Dense storage for rank loss, sized at the first one.
  Matrix M_dense_, J_dense_, W_, S_;
  DenseCholesky chol_M_;
  LeastSquaresSolver least_squares_;
};

}  // namespace dlm

#endif  // DLM_AUGMENTED_MECHANICAL_RHS_H_
