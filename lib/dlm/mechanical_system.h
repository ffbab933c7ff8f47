// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// The model interface of a constrained mechanical system (docs/method.md §1), with n = nq()
/// positions x, velocities y, m = nc() holonomic and nv() velocity-level constraints:
///     ẋ = y,   M(x) ẏ = B(x,y,t) + F(t),   0 = P(x,t),   0 = A(x,t) y − b(x,t),
/// C = P_x (m×n), d = −P_t. State layout, residual order and multiplier signs: MechanicalSystem.
/// A complete model is Rod in adapters/examples/erk_plugin_pendulum.cc (or write P once and let
/// dlm derive C, d and Ċy − ḋ: autodiff_system.h). Using one:
/// \code
///   Rod rod;
///   dlm::Vector x(2), y(2), P(rod.nc());
///   x << 1.0, 0.0;
///   y << 0.0, 0.0;
///   dlm::CheckState(rod, x, y, "start value");  // throws dlm::Error for a bad size, NaN or Inf
///   rod.Constraint(0.0, x, P);                   // P = 0: the start is on the manifold
/// \endcode
// clang-format on
#ifndef DLM_MECHANICAL_SYSTEM_H_
#define DLM_MECHANICAL_SYSTEM_H_

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "dlm/core_export.h"

namespace dlm {

/// A dense vector of doubles.
using Vector = Eigen::VectorXd;
/// A dense column-major matrix of doubles.
using Matrix = Eigen::MatrixXd;
/// A writable view of a vector (an output argument of the model's functions).
using VectorRef = Eigen::Ref<Vector>;
/// A writable view of a matrix (an output argument of the model's functions).
using MatrixRef = Eigen::Ref<Matrix>;
/// A read-only view of a vector (an input argument of the model's functions).
using ConstVectorRef = const Eigen::Ref<const Vector>&;

/// Where one evaluation pass MechanicalSystem::Evaluate writes, and what it is asked for: every
/// non-null pointer requests its quantity at (t, x, y), null ones are not computed. The storage
/// is the caller's (owned by the right-hand side, allocated once), column-major, n = nq(),
/// m = nc(). Velocity-level constraints (A, b, Ȧy − ḃ) keep their per-quantity members.
struct DLM_CORE_EXPORT EvaluationOutputs {
  double* M = nullptr;    ///< M(x,t), n×n
  double* f = nullptr;    ///< B(x,y,t) + F(t), n
  double* P = nullptr;    ///< P(x,t), m
  double* C = nullptr;    ///< C = P_x, m×n with leading dimension ld_C
  int ld_C = 0;           ///< leading dimension of C (≥ m; 0 means m)
  double* d = nullptr;    ///< d = −P_t, m
  double* acc = nullptr;  ///< Ċy − ḋ, m
};

/// What MechanicalSystem::EvaluateTangents writes at (t, x, y): the second-order terms of the
/// Newton matrix of an implicit integrator (IDA's Jacobian), for the caller's a (n) and w (m).
/// Every non-null output is requested; storage is the caller's, column-major, n = nq(), m = nc().
struct DLM_CORE_EXPORT TangentOutputs {
  const double* a = nullptr;  ///< n: the acceleration in K (required with K)
  const double* w = nullptr;  ///< m: the multipliers in H (required with H)
  double* K = nullptr;        ///< ∂(M(x,t) a − f(x,y,t))/∂x, n×n
  double* f_y = nullptr;      ///< ∂f/∂y, n×n (f = B + F)
  double* H = nullptr;        ///< ∂(C(x,t)ᵀ w)/∂x = Σ_r w_r ∂²P_r/∂x², n×n
  double* G = nullptr;        ///< ∂(C(x,t) y − d(x,t))/∂x, m×n
};

/// A holonomically constrained mechanical system with a dense constraint Jacobian. Every
/// evaluation writes into caller-owned, correctly sized storage and must not allocate.
///
/// State layout (the SUNDIALS state vector, used everywhere in dlm): components 0 … n−1 are the
/// positions x, n … 2n−1 the velocities y. Constraint residuals, in the order every output uses:
/// P₀ … P_{m−1} (positions), then V₀ … V_{m−1} = C y − d followed by V_m … V_{m+nv−1} = A y − b
/// (velocities). Multiplier signs (docs/method.md §3): with Y = M⁻¹ the constraint force is Cᵀλ,
/// and ẋ = y + X Cᵀ μ; for the pendulum hanging at rest, λ = −m g/(2l).
///
/// The stacked Jacobian [C; A] should have full row rank; where it does not (redundant
/// constraints, a singular configuration), the run stops with the rank found unless
/// MultiplierOptions::rank_deficient asks for the minimum-norm multipliers, which need the
/// dependent rows to be consistent (docs/rank_loss.md). A model is constant during a run: it
/// describes sizes, mass, forces and constraints and keeps no per-run state (that lives in the
/// stepping right-hand side, constrained_rhs.h).
class DLM_CORE_EXPORT MechanicalSystem {
 public:
  virtual ~MechanicalSystem() = default;

  /// n: number of positions (and of velocities).
  virtual int nq() const = 0;
  /// m: number of holonomic constraints P.
  virtual int nc() const = 0;

  /// M(x,t), symmetric positive definite, n×n.
  virtual void Mass(double t, ConstVectorRef x, MatrixRef M) const = 0;
  /// True when M does not depend on (x,t): it is then factorised once per run.
  virtual bool HasConstantMass() const { return false; }
  /// B(x,y,t) + F(t), the applied forces (everything but the constraint forces), n.
  virtual void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const = 0;
  /// P(x,t), m.
  virtual void Constraint(double t, ConstVectorRef x, VectorRef P) const = 0;
  /// C = ∂P/∂x, m×n.
  virtual void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const = 0;
  /// d = −∂P/∂t, m; zero for scleronomic constraints (the default).
  virtual void ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const;
  /// True when P may depend on t explicitly (rheonomic); false promises d = −P_t ≡ 0
  /// (scleronomic), so that callers may skip ConstraintTimeTerm and Evaluate's d. Default true.
  virtual bool IsRheonomic() const { return true; }
  /// Ċ y − ḋ along ẋ = y: the part of P̈ that does not contain ẏ, P̈ = C ẏ + (Ċ y − ḋ), m.
  virtual void AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                                VectorRef a) const = 0;

  /// One pass at (t, x, y) that writes everything `out` requests (EvaluationOutputs), sharing
  /// intermediate quantities (trigonometry, relative positions) between M, B + F, P, C, d and
  /// Ċy − ḋ. The default calls Mass, Forces, Constraint, ConstraintJacobian, ConstraintTimeTerm
  /// and AccelerationTerm for the requested ones; an override must agree with them to
  /// round-off, write every requested output, allocate nothing; one call per RHS and step start.
  /// Computing a quantity here hides a derived class's override of its member: make it final.
  virtual void Evaluate(double t, ConstVectorRef x, ConstVectorRef y,
                        const EvaluationOutputs& out) const;

  /// True when EvaluateTangents is implemented (false by default: callers then take difference
  /// quotients of Evaluate). Models with velocity-level constraints are not covered by it.
  virtual bool HasTangents() const { return false; }
  /// The requested second-order terms at (t, x, y) (TangentOutputs); must agree with difference
  /// quotients of Mass, Forces, ConstraintJacobian and ConstraintTimeTerm, write every requested
  /// output, allocate nothing. The default throws Error(kIllInput).
  virtual void EvaluateTangents(double t, ConstVectorRef x, ConstVectorRef y,
                                const TangentOutputs& out) const;

  /// nv: number of velocity-level (nonholonomic) constraints A(x,t) y = b(x,t); 0 by default.
  virtual int nv() const { return 0; }
  /// A(x,t), nv×n.
  virtual void VelocityConstraintMatrix(double t, ConstVectorRef x, MatrixRef A) const;
  /// b(x,t), nv.
  virtual void VelocityConstraintRhs(double t, ConstVectorRef x, VectorRef b) const;
  /// Ȧ y − ḃ along ẋ = y: the part of d/dt (A y − b) that does not contain ẏ, nv.
  virtual void VelocityAccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                                        VectorRef a) const;

  /// --- Structure, declared once (optional): what the sparse back ends need. ---------------
  ///
  /// A model that declares the sparsity of J = [C; A] can be integrated without dense n×n or
  /// m×n storage (SparseMechanicalRhs); one that also declares a block-diagonal mass is solved
  /// block by block. The dense members above stay the reference for small sizes.

  /// True when JacobianPattern and JacobianValues are implemented.
  virtual bool HasSparseJacobian() const { return false; }
  /// The structurally nonzero entries (row, column) of J = [C; A] ((nc + nv)×n), in the order in
  /// which JacobianValues writes their values. Called once per run; may allocate.
  virtual void JacobianPattern(std::vector<std::pair<std::int64_t, std::int64_t>>* entries) const;
  /// The values of those entries at (t, x), in pattern order; must not allocate.
  virtual void JacobianValues(double t, ConstVectorRef x, double* values) const;
  /// b when M is block diagonal with b×b blocks on the diagonal (b = 1: diagonal); 0 when M is a
  /// general dense matrix (the default). n must be a multiple of b.
  virtual int MassBlockSize() const { return 0; }
  /// The n/b diagonal blocks of M (each b×b, column-major, one after the other: n·b values);
  /// for MassBlockSize() > 0; must not allocate.
  virtual void MassBlocks(double t, ConstVectorRef x, double* blocks) const;
  /// True when M is a general sparse constant matrix declared by MassPattern and MassValues
  /// (banded consistent masses of natural coordinates): with HasSparseJacobian, the sparse path
  /// then solves the augmented system [M Jᵀ; J 0] (AugmentedMechanicalRhs).
  virtual bool HasSparseMass() const { return false; }
  /// The structurally nonzero entries (row, column) of M, both triangles, in the order in which
  /// MassValues writes them. Called once per run; may allocate.
  virtual void MassPattern(std::vector<std::pair<std::int64_t, std::int64_t>>* entries) const;
  /// The values of those entries at (t, x), in pattern order; must not allocate.
  virtual void MassValues(double t, ConstVectorRef x, double* values) const;
};

/// Throws Error(kIllInput) when x or y do not have nq() entries or hold NaN or Inf; `what` names
/// the vectors in the message ("start value", say).
DLM_CORE_EXPORT void CheckState(const MechanicalSystem& system, ConstVectorRef x, ConstVectorRef y,
                const char* what);
/// V = [C y − d; A y − b] at (t, x, y), with caller-owned scratch J ((nc+nv)×n), d (nc), b (nv).
DLM_CORE_EXPORT void VelocityResiduals(const MechanicalSystem& system, double t, ConstVectorRef x,
                       ConstVectorRef y, MatrixRef J, VectorRef d, VectorRef b, VectorRef V);
/// The same for one vector `v` called `name` that must have `expected` entries.
DLM_CORE_EXPORT void CheckState(int expected, ConstVectorRef v, const char* name, const char* what);

}  // namespace dlm

#endif  // DLM_MECHANICAL_SYSTEM_H_
