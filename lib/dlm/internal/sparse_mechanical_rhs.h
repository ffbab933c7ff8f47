// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The multipliers of docs/method.md §3 for mechanical systems declaring their structure: a sparse
/// constraint Jacobian J = [C; A] and a block-diagonal mass. Nothing of size n² or m·n is
/// stored: J is kept as its nonzero values, S = J Y Jᵀ (and C X Cᵀ) is formed by a ProductPlan
/// computed once, and solved by the linear solver of options.linear_solver (an SpdSolver back
/// end: dense, klu, cholesky, banded, auto) that analyses once and factorises in every
/// evaluation. The formulas are those of MechanicalRhs:
///
///     discrete:  μ = −(C X Cᵀ)⁻¹ (C y − d + P_n/h),   λ = −(J Y Jᵀ)⁻¹ (J M⁻¹ f + acc + V_n/h)
///     classical: μ = 0,   λ = −(J Y Jᵀ)⁻¹ (J M⁻¹ f + acc)
///     Baumgarte: μ = 0,   λ with + 2α V + β² [P; 0]
///     ẋ = y + X Cᵀ μ,   ẏ = M⁻¹ f + Y Jᵀ λ          (X, Y ∈ {I, M⁻¹})
///
/// Evaluations allocate nothing. The passes over J, the fused sweeps and rank loss:
/// SparseMechanicalRhs.
#ifndef DLM_SPARSE_MECHANICAL_RHS_H_
#define DLM_SPARSE_MECHANICAL_RHS_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dlm/internal/block_diagonal_mass.h"
#include "dlm/internal/least_squares_solver.h"
#include "dlm/mechanical_system.h"
#include "dlm/internal/mechanical_workspace.h"
#include "dlm/multiplier_options.h"
#include "dlm/internal/product_plan.h"
#include "dlm/internal/spd_solver.h"
#include "dlm/stepped_rhs.h"
#include "dlm/internal/tridiagonal_sweeps.h"

namespace dlm {

/// The RHS of a MechanicalSystem with declared structure, on sparse linear algebra (see the top
/// of this file).
///
/// When X = Y and there are no velocity-level rows, one factorisation serves both multipliers
/// and their right-hand sides are solved together (one two-column solve). J is also kept row by
/// row (CSR) and column by column (CSC) as index lists fixed with the pattern, so that both
/// right-hand sides are built in one pass over the rows of J and both corrections X Cᵀ μ and
/// Y Jᵀ λ (with ẋ, ẏ and the finiteness check) in one pass over its columns; the classical
/// formulation runs the same passes with one column less. With the banded back end on a path
/// graph with diagonal mass, all of it is two fused sweeps instead (TridiagonalSweeps).
///
/// Rank loss (options.rank_deficient = kLeastSquares): when a back end (or the fused sweeps)
/// refuses S, S is copied into a dense matrix and solved for the minimum-norm multipliers by
/// the LeastSquaresSolver of the dense path (pivoted Cholesky and QR, LAPACK), up to
/// kLeastSquaresLimit rows; why dense and not a sparse rank-revealing factorisation:
/// docs/notes/rank_deficient.md. The work is done only in evaluations where the ordinary
/// factorisation refused S — at the instants a mechanism passes a singular configuration — and
/// the first of them sizes the dense storage (allocates once, 3 n² doubles); a persistently
/// redundant set of n rows costs n³/3 flops per evaluation.
class SparseMechanicalRhs : public SteppedRhs, private internal::MechanicalWorkspace {
 public:
  /// Throws Error(kIllInput) when the model declares no sparse Jacobian or no block-diagonal
  /// mass, for user-supplied weights (not supported here: MakeConstrainedRhs takes the dense
  /// path for them), or for invalid options.
  SparseMechanicalRhs(const MechanicalSystem& system, const MultiplierOptions& options);

  int state_size() const override { return 2 * nq_; }
  int num_position_residuals() const override { return nc_; }
  int num_velocity_residuals() const override { return nk_; }
  int num_lambda() const override { return nk_; }

  void Violations(double t, const double* state, VectorRef P, VectorRef V) override;
  void EvaluateForOutput(double t, const double* state) override;
  /// [Ċy − ḋ; Ȧy − ḃ] at (t, state), from the model (for CorrectorTerms).
  void AccelerationTerms(double t, const double* state, VectorRef acc) override;
  const Vector& lambda() const override { return lambda_; }
  const Vector& mu() const override { return mu_; }

  /// The back end that solves J Y Jᵀ (after `auto` resolved), and why it was chosen; with the
  /// banded back end also whether the fused tridiagonal sweeps replace it, e.g. "banded
  /// (requested) with fused tridiagonal sweeps (path graph, diagonal mass)".
  const char* solver_name() const;
  std::string LinearSolverDescription() const override {
    return std::string(solver_name()) + " (" + solver_reason_ + ")" + fusion_;
  }
  /// Why the back end was chosen (for --stats).
  const std::string& solver_reason() const { return solver_reason_; }
  /// The back ends' own counters (analyses, factorisations, solves).
  const SpdSolverStats& solver_stats() const;
  /// The largest S solved by least squares at rank loss (dense storage of 3 n² doubles).
  static constexpr int kLeastSquaresLimit = 4000;

 private:
  void Compute(double t, const double* state, double* state_dot, bool count) override;
  void FactorizeMass(double t, ConstVectorRef x, bool count);
  /// Factorises S with `solver`; when it refuses S and rank loss is allowed, factorises the
  /// dense copy of S with least_squares_[which] (0: J Y Jᵀ, 1: C X Cᵀ) and returns true.
  /// Otherwise throws Error(kSingularMatrix) with the back end's diagnosis.
  bool Factorize(SpdSolver& solver, const SparseMatrix& S, const char* name, double t,
                 bool count, int which = 0);
  /// B ← S⁺ B with least_squares_[which] (see Factorize); throws for an inconsistent set.
  /// The columns of B are those of rhs_ from column `first_column` on (their term sizes, as in
  /// MechanicalRhs: ‖C‖ ‖y‖ + ‖d‖ + ‖P_n‖/h for μ, ‖J‖ ‖M⁻¹f‖ + ‖acc‖ + ‖V_n‖/h + … for λ).
  void SolveLeastSquares(int which, MatrixRef B, int first_column, const double* y,
                         const char* name, const char* multipliers, double t);
  /// The CSR and CSC index lists of J from pattern_ (construction only; allocates). Throws
  /// Error(kIllInput) for an entry outside the nk×nq matrix.
  void BuildRowAndColumnLists();
  /// out = J v (rows [0, rows) of J), with J's current values.
  void MultiplyJ(const double* v, double* out, std::int64_t rows) const;
  /// The pass over the rows of J: column 1 of rhs_ ← J f + acc (+ V_n/h), and when `with_mu`
  /// column 0 ← C y − d + P_n/h (rows < nc; the rest zero); h⁻¹ = `inverse_h`.
  void BuildRightHandSides(const double* y, double inverse_h, bool with_mu);
  /// The pass over the columns of J, for the solutions z of rhs_ (λ = −z₁, μ = −z₀):
  /// ẏ = f − Y Jᵀ z₁ and ẋ = x_free − X Cᵀ z₀ (ẋ = x_free without `with_mu`), where x_free is y
  /// or the free motion's ẋ (it may be x_dot itself). Returns false when a component of ẋ or ẏ
  /// is not finite.
  bool ApplyCorrections(const double* x_free, double* x_dot, double* y_dot, bool with_mu) const;
  /// The evaluation through the fused sweeps (sweeps_ set); with_mu as in Compute. Returns
  /// false, having written nothing, when the sweeps refused a pivot and rank loss is allowed
  /// (the general path then solves by least squares).
  bool ComputeBySweeps(double t, const double* state, double* state_dot, bool count,
                       bool with_mu);
  /// Throws Error(kSingularMatrix) for a pivot the sweeps refused, diagnosed by the banded back
  /// end on the same S (failure path only; allocates).
  void ReportSweepPivot(double t);

  const MechanicalSystem& system_;
  const MultiplierOptions options_;
  const bool shared_;  ///< X = Y and nv = 0: one factorisation, one two-column solve

  std::vector<std::pair<std::int64_t, std::int64_t>> pattern_;  ///< of J, in value order
  std::vector<double> J_;                                       ///< J's values
  /// CSR of J: row r holds J_[row_value_[p]] at column row_col_[p], p in [row_first_[r],
  /// row_first_[r+1]); row_value_ is empty when it is the identity (pattern in row order).
  /// All index lists are 32-bit (J has fewer than 2^31 nonzeros, checked): at 10⁵ links and
  /// more the passes are bound by the bytes they move.
  std::vector<std::int32_t> row_first_, row_col_, row_value_;
  /// CSC of J: column c holds J_[col_value_[p]] in row col_row_[p], p in [col_first_[c],
  /// col_first_[c+1]), the holonomic rows (< nc) first, up to col_holonomic_end_[c].
  std::vector<std::int32_t> col_first_, col_holonomic_end_, col_row_, col_value_;
  BlockDiagonalMass mass_;
  std::vector<double> mass_blocks_;
  std::optional<ProductPlan> plan_y_, plan_x_;
  std::unique_ptr<SpdSolver> solver_y_, solver_x_;
  /// The fused tridiagonal sweeps, when the banded back end applies to a path graph with a
  /// diagonal mass (X = Y or classical, no velocity-level rows); solver_y_ then only diagnoses.
  std::unique_ptr<TridiagonalSweeps> sweeps_;
  std::string solver_reason_;
  /// At rank loss: the dense copy of S and its least-squares factor, for J Y Jᵀ (0) and
  /// C X Cᵀ (1); sized at the first rank-deficient evaluation.
  Matrix dense_S_[2];
  LeastSquaresSolver least_squares_[2];
  std::string fusion_;  ///< " with fused tridiagonal sweeps (…)", " (not fused: why)" or empty

  // f_, acc_, d_, b_, P_, V_, lambda_, mu_, scratch_dot_ and the sizes: MechanicalWorkspace.
  Matrix rhs_;         ///< nk×2: column 0 μ (first nc rows), column 1 λ
  Vector free_x_dot_;  ///< n with the fused sweeps (the free motion's ẋ), else empty
};

}  // namespace dlm

#endif  // DLM_SPARSE_MECHANICAL_RHS_H_
