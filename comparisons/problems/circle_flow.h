// SPDX-License-Identifier: BSD-3-Clause
// A FIRST-ORDER constrained system (docs/method.md §1, paper §3) with closed-form solution, a flow
// in the plane that rotates and spirals outwards, held on the unit circle.
//
//   x = (x₁, x₂);  G(x) = (1 + |x|²) I + κ J  (J = [[0, −1], [1, 0]]; not symmetric for κ ≠ 0)
//   B = G (ω J x + a x),  so that unconstrained ẋ = ω J x + a x;   P = |x|² − 1
//
// With Z = G⁻¹ (default) the constraint force G Z Cᵀ λ = Cᵀ λ is radial in G-metric terms and
// the constrained motion on the circle is a uniform rotation at rate ω' = ω + a κ / 2 (with
// Z = I it is ω): x(t) = (cos(ω' t + φ₀), sin(ω' t + φ₀)). Start x = (1, 0); defaults ω = 2,
// a = 0.7, κ = 0.4. C and d by automatic differentiation.
#ifndef DLM_COMPARISONS_PROBLEMS_CIRCLE_FLOW_H_
#define DLM_COMPARISONS_PROBLEMS_CIRCLE_FLOW_H_

#include "dlm/autodiff_system.h"
#include "problems/problem.h"

namespace dlm {

class CircleFlow : public AutoDiffFirstOrderSystem<CircleFlow> {
 public:
  CircleFlow(double omega, double a, double kappa);

  void LeadingMatrix(double t, ConstVectorRef x, MatrixRef G) const override;
  void Forces(double t, ConstVectorRef x, VectorRef f) const override;
  // P = |x|² − 1.
  template <typename T>
  void EvalP(const T* x, const T&, T* P) const {
    P[0] = x[0] * x[0] + x[1] * x[1] - 1.0;
  }
  // The angular rate of the constrained motion for Z = G⁻¹ (true) or Z = I (false).
  double RotationRate(bool z_is_inverse_g) const;

 private:
  double omega_, a_, kappa_;
};

// The registry entry "circle-flow".
ProblemSpec CircleFlowProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_CIRCLE_FLOW_H_
