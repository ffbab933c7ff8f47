// SPDX-License-Identifier: BSD-3-Clause
// A planar double pendulum of two point masses on massless rods, the first pinned at the
// origin, gravity g in −x₂ (a chaotic, closed-chain-free two-body benchmark).
//
//   x = (p₁ₓ, p₁ᵧ, p₂ₓ, p₂ᵧ), y likewise;  M = diag(m₁, m₁, m₂, m₂);  B = (0, −m₁g, 0, −m₂g)
//   P₁ = |p₁|² − l₁²,  P₂ = |p₂ − p₁|² − l₂²        (C, Ċy by automatic differentiation)
//
// Defaults m₁ = m₂ = 1, l₁ = l₂ = 1, g = 9.81; start p₁ = (l₁ sin θ₀, −l₁ cos θ₀),
// p₂ = p₁ + l₂ (sin θ₀, −cos θ₀) with θ₀ = π/2 (both rods horizontal), at rest. Reference: the
// same system in absolute rod angles (minimal coordinates) and its energy, which is conserved.
#ifndef DLM_COMPARISONS_PROBLEMS_DOUBLE_PENDULUM_H_
#define DLM_COMPARISONS_PROBLEMS_DOUBLE_PENDULUM_H_

#include "dlm/autodiff_system.h"
#include "problems/problem.h"

namespace dlm {

class DoublePendulum : public AutoDiffMechanicalSystem<DoublePendulum> {
 public:
  DoublePendulum(double m1, double m2, double l1, double l2, double g);

  void Mass(double t, ConstVectorRef x, MatrixRef M) const override;
  bool HasConstantMass() const override { return true; }
  bool IsRheonomic() const override { return false; }  // P does not contain t
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override;
  // P₁ = |p₁|² − l₁², P₂ = |p₂ − p₁|² − l₂².
  template <typename T>
  void EvalP(const T* x, const T&, T* P) const {
    P[0] = x[0] * x[0] + x[1] * x[1] - l1_ * l1_;
    const T dx = x[2] - x[0], dy = x[3] - x[1];
    P[1] = dx * dx + dy * dy - l2_ * l2_;
  }
  // Kinetic plus potential energy ½ yᵀM y + g Σ mᵢ xᵢ,₂, conserved by the exact motion.
  double Energy(ConstVectorRef x, ConstVectorRef y) const;

  double m1() const { return m1_; }
  double m2() const { return m2_; }
  double l1() const { return l1_; }
  double l2() const { return l2_; }
  double g() const { return g_; }

 private:
  double m1_, m2_, l1_, l2_, g_;
};

// The registry entry "double-pendulum".
ProblemSpec DoublePendulumProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_DOUBLE_PENDULUM_H_
