// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The dense linear algebra of one MechanicalRhs evaluation (docs/method.md §3), written once as
/// a template on the sizes and instantiated both at run-time sizes and, for small systems, at
/// compile-time sizes (fixed-size Eigen matrices and factorisations: no loops over run-time
/// sizes, no blocking logic), chosen by MakeDenseMultiplierKernel.
#ifndef DLM_DENSE_MULTIPLIER_KERNEL_H_
#define DLM_DENSE_MULTIPLIER_KERNEL_H_

#include <memory>

#include "dlm/mechanical_system.h"
#include "dlm/multiplier_options.h"
#include "dlm/internal/spd_solver.h"

namespace dlm {

/// B ← A⁻¹ B for the Cholesky factorisation `llt` of A. For at most 8 rows known at compile time
/// column by column: Eigen unrolls a triangular solve completely for a fixed-size vector of up
/// to 8 entries, while a matrix right-hand side goes through its blocked, run-time-sized solver
/// (a packed GEMM per block, far more instructions per RHS: docs/notes/small_systems.md).
template <class Llt, class Derived>
void SolveColumnsInPlace(const Llt& llt, Eigen::MatrixBase<Derived>& b) {
  constexpr int kRows = Derived::RowsAtCompileTime;
  if constexpr (kRows != Eigen::Dynamic && kRows <= 8) {
    for (Eigen::Index j = 0; j < b.cols(); ++j) {
      auto column = b.col(j);
      llt.solveInPlace(column);
    }
  } else {
    llt.solveInPlace(b);
  }
}

/// With n positions, k = nc + nv rows of J = [C; A] and m = nc holonomic ones:
///
///     M = L_M L_Mᵀ,   W_y = Y Jᵀ,  S_y = J W_y = L_y L_yᵀ,   W_x = X Cᵀ,  S_x = C W_x = L_x L_xᵀ
///     μ = −S_x⁻¹ ρ_μ,   λ = −S_y⁻¹ ρ_λ,   ẋ += W_x μ,   ẏ += W_y λ
///
/// (Y, X: the identity, M⁻¹ or a user's n×n matrix). With X = Y S_x is the leading m×m block
/// of S_y and L_x that of L_y: one factorisation serves both, and when nv = 0 the two
/// right-hand sides are solved together (one two-column solve). A factorisation is refused
/// (false) when Eigen's LLT fails or a pivot is at or below relative_pivot times the largest
/// diagonal entry (L_ii² ≤ τ max_j A_jj, dlm's one rank threshold), as in DenseCholesky; the
/// caller then reads the refused matrix (VelocitySystem, PositionSystem) and its weights for
/// the least-squares multipliers at rank loss. Storage is sized at construction; nothing is
/// allocated afterwards. Matrices are column-major; J has leading dimension k.
class DenseMultiplierKernel {
 public:
  virtual ~DenseMultiplierKernel() = default;
  /// True for an instantiation at compile-time sizes.
  virtual bool fixed_size() const = 0;
  /// Factorises M (n×n; the lower triangle is read). False when refused.
  virtual bool FactorizeMass(const double* M) = 0;
  /// v ← M⁻¹ v (n), with the last accepted factor of M.
  virtual void SolveMass(double* v) const = 0;
  /// The free motion: f ← M⁻¹ f (n), then x_dot = y and y_dot = f (before the multipliers add
  /// their corrections).
  virtual void FreeMotion(const double* y, double* f, double* x_dot, double* y_dot) const = 0;
  /// W_y = Y Jᵀ and S_y = J W_y, factorised; `user` is Y (n×n) for Weighting::kUser. False
  /// when S_y is refused.
  virtual bool FactorizeVelocitySystem(const double* J, Weighting y, const double* user) = 0;
  /// W_x = X Cᵀ and S_x = C W_x (C: the first m rows of J), factorised; for X ≠ Y only.
  virtual bool FactorizePositionSystem(const double* J, Weighting x, const double* user) = 0;
  /// The compensated right-hand sides (compensated_rhs.h): rho_lambda = J f + acc + h⁻¹ V_n (k)
  /// and, when rho_mu is not null, rho_mu = C y − d + h⁻¹ P_n (m); h⁻¹ = 0 leaves J f + acc and
  /// C y − d.
  virtual void RightHandSides(const double* J, const double* f, const double* y, const double* acc,
                              const double* V_n, const double* d, const double* P_n,
                              double inverse_h, double* rho_lambda, double* rho_mu) const = 0;
  /// In place: when rho_lambda is not null, rho_lambda ← λ = −S_y⁻¹ ρ_λ and y_dot += W_y λ;
  /// when rho_mu is not null, rho_mu ← μ = −S_x⁻¹ ρ_μ and x_dot += W_x μ. Each solve needs its
  /// system accepted (with X = Y, μ needs S_y).
  virtual void Solve(double* rho_mu, double* rho_lambda, double* x_dot, double* y_dot) = 0;
  /// S_y of the last FactorizeVelocitySystem (k×k), for the diagnosis or the least-squares
  /// solve of a refused one. A view of the kernel's storage: allocates nothing.
  virtual Eigen::Map<const Matrix> VelocitySystem() const = 0;
  /// S_x of the last FactorizePositionSystem (m×m, X ≠ Y only); see VelocitySystem.
  virtual Eigen::Map<const Matrix> PositionSystem() const = 0;
  /// W_y = Y Jᵀ (n×k) of the last FactorizeVelocitySystem; a view, allocates nothing.
  virtual Eigen::Map<const Matrix> VelocityWeight() const = 0;
  /// W_x = X Cᵀ (n×m): the first m columns of W_y when X = Y; a view, allocates nothing.
  virtual Eigen::Map<const Matrix> PositionWeight() const = 0;
};

/// The kernel for n positions, k rows of J, m of them holonomic; `shared` when X = Y (one
/// factorisation). Compile-time sizes for the (n, k) pairs listed in dense_multiplier_kernel.cc
/// when m = k (docs/notes/small_systems.md has the measurements that chose them) and
/// `allow_fixed_sizes`, run-time sizes otherwise; `relative_pivot` is the rank threshold τ
/// (MultiplierOptions::linear_solver.relative_pivot). Allocates (once).
std::unique_ptr<DenseMultiplierKernel> MakeDenseMultiplierKernel(
    int n, int k, int m, bool shared, bool allow_fixed_sizes = true,
    double relative_pivot = kDefaultRelativePivot);

}  // namespace dlm

#endif  // DLM_DENSE_MULTIPLIER_KERNEL_H_
