// SPDX-License-Identifier: BSD-3-Clause
// The planar pendulum of the paper (docs/method.md §5, docs/problems.md §1): a mass m on a massless
// rod of length l pinned at the origin, gravity g in −x₂.
//
//   x = (x₁, x₂), y = (y₁, y₂);  M = m I;  B = (0, −m g);  P = x₁² + x₂² − l²
//   C = (2x₁, 2x₂);  d = 0;  Ċ y = 2 (y₁² + y₂²)
//
// Defaults m = 1, l = 1, g = 9.8, x = (1, 0), y = (0, 0). Reference: PendulumExact
// (pendulum_exact.h), the closed-form libration in Jacobi elliptic functions. C, d and Ċy are
// derived from P by automatic differentiation (autodiff_system.h).
#ifndef DLM_COMPARISONS_PROBLEMS_PENDULUM_H_
#define DLM_COMPARISONS_PROBLEMS_PENDULUM_H_

#include "dlm/autodiff_system.h"
#include "problems/problem.h"

namespace dlm {

class Pendulum : public AutoDiffMechanicalSystem<Pendulum> {
 public:
  // m > 0 (mass), l > 0 (rod length), g (gravity, along −x₂).
  Pendulum(double m, double l, double g);

  void Mass(double t, ConstVectorRef x, MatrixRef M) const override;
  bool HasConstantMass() const override { return true; }
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override;
  // M and f from Mass and Forces; P, C = 2 (x₁, x₂), d = 0, Ċy = 2 (y₁² + y₂²) in one pass.
  void Evaluate(double t, ConstVectorRef x, ConstVectorRef y,
                const EvaluationOutputs& out) const override;
  // Scleronomic (d = 0), and K = 0, ∂f/∂y = 0, H = 2 w I, ∂(C y)/∂x = 2 yᵀ: for Pendulum
  // itself; a derived class (which may override any member) gets the defaults.
  bool IsRheonomic() const override;
  bool HasTangents() const override;
  void EvaluateTangents(double t, ConstVectorRef x, ConstVectorRef y,
                        const TangentOutputs& out) const override;
  // P = x₁² + x₂² − l².
  template <typename T>
  void EvalP(const T* x, const T&, T* P) const {
    P[0] = x[0] * x[0] + x[1] * x[1] - l_ * l_;
  }

  double m() const { return m_; }
  double l() const { return l_; }
  double g() const { return g_; }

 private:
  double m_, l_, g_;
};

// The registry entry "pendulum".
ProblemSpec PendulumProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_PENDULUM_H_
