// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// The first-order constrained system of docs/method.md §1 (paper §3):
///
///     G(x,t) ẋ = B(x,t) + F(t),    0 = P(x,t)
///
/// with state x ∈ Rⁿ, m ≤ n constraints, G non-singular, C = P_x (m×n, full row rank) and
/// d = −P_t. The constrained motion is G ẋ = B + F + G Z Cᵀ λ with weighting Z (docs/method.md §2).
/// State layout: x₀ … x_{n−1}; residual outputs P₀ … P_{m−1} (no velocity constraints). A
/// complete model: CircleFlow in comparisons/problems/circle_flow.h. Using one:
/// \code
///   dlm::CircleFlow flow(2.0, 0.7, 0.4);  // ω, a, κ
///   auto rhs = dlm::MakeConstrainedRhs(flow, dlm::MultiplierOptions());  // constrained_rhs.h
/// \endcode
// clang-format on
#ifndef DLM_FIRST_ORDER_SYSTEM_H_
#define DLM_FIRST_ORDER_SYSTEM_H_

#include "dlm/core_export.h"
#include "dlm/mechanical_system.h"

namespace dlm {

/// The model interface of a first-order constrained system G ẋ = B + F, 0 = P(x,t).
class DLM_CORE_EXPORT FirstOrderSystem {
 public:
  virtual ~FirstOrderSystem() = default;

  /// n: size of the state x.
  virtual int nx() const = 0;
  /// m: number of constraints P.
  virtual int nc() const = 0;
  /// G(x,t), n×n, non-singular.
  virtual void LeadingMatrix(double t, ConstVectorRef x, MatrixRef G) const = 0;
  /// True when G does not depend on (x,t): it is then factorised once per run.
  virtual bool HasConstantLeadingMatrix() const { return false; }
  /// B(x,t) + F(t), n.
  virtual void Forces(double t, ConstVectorRef x, VectorRef f) const = 0;
  /// P(x,t), m.
  virtual void Constraint(double t, ConstVectorRef x, VectorRef P) const = 0;
  /// C = ∂P/∂x, m×n.
  virtual void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const = 0;
  /// d = −∂P/∂t, m; zero by default.
  virtual void ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const;
};

}  // namespace dlm

#endif  // DLM_FIRST_ORDER_SYSTEM_H_
