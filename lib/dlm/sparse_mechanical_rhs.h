/// \file
/// The multipliers of docs/method.md §3 for mechanical systems declaring their structure: a sparse
/// constraint Jacobian J = [C; A] and a block-diagonal mass. Nothing of size n² or m·n is
/// stored: J is kept as its nonzero values, S = J Y Jᵀ (and C X Cᵀ) is formed by a ProductPlan
/// computed once, and solved by an SpdSolver back end (dense, klu, cholesky, banded, auto) that
/// analyses once and factorises in every evaluation. The formulas are those of MechanicalRhs:
///
///     discrete:  μ = −(C X Cᵀ)⁻¹ (C y − d + P_n/h),   λ = −(J Y Jᵀ)⁻¹ (J M⁻¹ f + acc + V_n/h)
///     classical: μ = 0,   λ = −(J Y Jᵀ)⁻¹ (J M⁻¹ f + acc)
///     Baumgarte: μ = 0,   λ with + 2α V + β² [P; 0]
///     ẋ = y + X Cᵀ μ,   ẏ = M⁻¹ f + Y Jᵀ λ          (X, Y ∈ {I, M⁻¹})
///
/// When X = Y and there are no velocity-level rows, one factorisation serves both multipliers
/// and their right-hand sides are solved together (one two-column solve). J is also kept row by
/// row (CSR) and column by column (CSC) as index lists fixed with the pattern, so that both
/// right-hand sides are built in one pass over the rows of J and both corrections X Cᵀ μ and
/// Y Jᵀ λ (with ẋ, ẏ and the finiteness check) in one pass over its columns; the classical
/// formulation runs the same passes with one column less. With the banded back end on a path
/// graph with diagonal mass, all of it is two fused sweeps instead (TridiagonalSweeps).
/// Evaluations allocate nothing.
#ifndef DLM_SPARSE_MECHANICAL_RHS_H_
#define DLM_SPARSE_MECHANICAL_RHS_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dlm/block_diagonal_mass.h"
#include "dlm/mechanical_system.h"
#include "dlm/multiplier_options.h"
#include "dlm/product_plan.h"
#include "dlm/spd_solver.h"
#include "dlm/stepped_rhs.h"
#include "dlm/tridiagonal_sweeps.h"

namespace dlm {

/// The RHS of a MechanicalSystem with declared structure, on sparse linear algebra (see the top
/// of this file).
class SparseMechanicalRhs : public SteppedRhs {
 public:
  /// Throws Error(kIllInput) when the model declares no sparse Jacobian or no block-diagonal
  /// mass, for user-supplied weights (not supported here), or for invalid options.
  SparseMechanicalRhs(const MechanicalSystem& system, const MultiplierOptions& options);

  int state_size() const override { return 2 * nq_; }
  int num_position_residuals() const override { return nc_; }
  int num_velocity_residuals() const override { return nk_; }
  int num_lambda() const override { return nk_; }

  void Violations(double t, const double* state, VectorRef P, VectorRef V) override;
  void EvaluateForOutput(double t, const double* state) override;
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

 private:
  void Compute(double t, const double* state, double* state_dot, bool count) override;
  void FactorizeMass(double t, ConstVectorRef x, bool count);
  void Factorize(SpdSolver& solver, const SparseMatrix& S, const char* name, double t,
                 bool count);
  /// The CSR and CSC index lists of J from pattern_ (construction only; allocates). Throws
  /// Error(kIllInput) for an entry outside the nk×nq matrix.
  void BuildRowAndColumnLists();
  /// out = J v (rows [0, rows) of J), with J's current values.
  void MultiplyJ(const double* v, double* out, std::int64_t rows) const;
  /// The pass over the rows of J: column 1 of rhs_ ← J f + acc (+ V_n/h), and when `with_mu`
  /// column 0 ← C y − d + P_n/h (rows < nc; the rest zero); h⁻¹ = `inverse_h`.
  void BuildRightHandSides(const double* y, double inverse_h, bool with_mu);
  /// The pass over the columns of J, for the solutions z of rhs_ (λ = −z₁, μ = −z₀):
  /// ẏ = f − Y Jᵀ z₁ and ẋ = y − X Cᵀ z₀ (ẋ = y without `with_mu`). Returns false when a
  /// component of ẋ or ẏ is not finite.
  bool ApplyCorrections(const double* y, double* x_dot, double* y_dot, bool with_mu) const;
  /// The evaluation through the fused sweeps (sweeps_ set); with_mu as in Compute.
  void ComputeBySweeps(double t, const double* state, double* state_dot, bool count,
                       bool with_mu);
  /// Throws Error(kSingularMatrix) for a pivot the sweeps refused, diagnosed by the banded back
  /// end on the same S (failure path only; allocates).
  void ReportSweepPivot(double t);
  /// Throws Error(kNonFinite) naming the first non-finite component of state_dot.
  void ReportNonFinite(double t, const double* state_dot) const;

  const MechanicalSystem& system_;
  const MultiplierOptions options_;
  const int nq_, nc_, nv_, nk_;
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
  std::string fusion_;  ///< " with fused tridiagonal sweeps (…)", " (not fused: why)" or empty

  Vector f_;            ///< n: B + F, then M⁻¹ (B + F)
  Vector acc_;          ///< nk
  Vector d_, b_;        ///< nc, nv
  Vector P_, V_;        ///< stage residuals (Baumgarte)
  Matrix rhs_;          ///< nk×2: column 0 μ (first nc rows), column 1 λ
  Vector lambda_, mu_;
  Vector scratch_dot_;  ///< 2n
};

}  // namespace dlm

#endif  // DLM_SPARSE_MECHANICAL_RHS_H_
