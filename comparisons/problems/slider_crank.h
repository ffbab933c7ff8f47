// SPDX-License-Identifier: BSD-3-Clause
// A slider-crank mechanism with a DRIVING (rheonomic) constraint (docs/problems.md §5.2): a
// closed kinematic loop whose motion is prescribed, so that the constraints alone determine the
// positions and the multipliers are the joint reactions and the driving torque. Three rigid
// bodies in the vertical x₁-x₂ plane, gravity g in −x₂: the crank (mass m1, length r, angle φ
// about the fixed pivot O = 0), the connecting rod (mass m2, length L, centre (x₂c, y₂c), angle
// θ) and the slider (mass m3 at (s, 0)). x = (φ, x₂c, y₂c, θ, s), y likewise; M, B and P at Mass,
// Forces and EvalP (C, d = (0, 0, 0, 0, ω) and Ċy − ḋ by automatic differentiation); five
// constraints on five coordinates: zero degrees of freedom; C is non-singular for r < L.
// Defaults r = 0.1, L = 0.3, ω = 2π (one turn per second), m1 = 1, m2 = 1, m3 = 0.5, g = 9.81;
// start at t = 0 on the exact motion (ExactState, SliderPosition: the reference). The driving
// torque is λ₅ (output column lambda4; with Y = M⁻¹ the constraint force on φ from P₅ is λ₅),
// and the power balance dE/dt = λ₅ ω holds (Energy). Measured steps: docs/problems.md §5.2.
#ifndef DLM_COMPARISONS_PROBLEMS_SLIDER_CRANK_H_
#define DLM_COMPARISONS_PROBLEMS_SLIDER_CRANK_H_

#include "dlm/autodiff_system.h"
#include "problems/problem.h"

namespace dlm {

class SliderCrank : public AutoDiffMechanicalSystem<SliderCrank> {
 public:
  // 0 < r < L, ω finite, m1, m2, m3 > 0, g finite. Throws Error(kIllInput) otherwise.
  SliderCrank(double r, double L, double omega, double m1, double m2, double m3, double g);

  // M = diag(J1, m2, m2, J2, m3): J1 = m1 r²/3 the crank about O (a uniform rod, its pin
  // A = r (cos φ, sin φ)), J2 = m2 L²/12 the connecting rod about its centre.
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override;
  bool HasConstantMass() const override { return true; }
  // B = (−m1 g (r/2) cos φ, 0, −m2 g, 0, 0).
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override;
  //   P₁ = x₂c − (L/2) cos θ − r cos φ    P₂ = y₂c − (L/2) sin θ − r sin φ     (the crank pin)
  //   P₃ = x₂c + (L/2) cos θ − s          P₄ = y₂c + (L/2) sin θ               (the slider pin)
  //   P₅ = φ − ω t                                                            (the drive)
  template <typename T>
  void EvalP(const T* x, const T& t, T* P) const {
    using std::cos;
    using std::sin;
    const T& phi = x[0];
    const T& theta = x[3];
    const double half = 0.5 * L_;
    P[0] = x[1] - half * cos(theta) - r_ * cos(phi);
    P[1] = x[2] - half * sin(theta) - r_ * sin(phi);
    P[2] = x[1] + half * cos(theta) - x[4];
    P[3] = x[2] + half * sin(theta);
    P[4] = phi - omega_ * t;
  }

  // The exact slider position s(t) = r cos ωt + √(L² − r² sin² ωt).
  double SliderPosition(double t) const;
  // The exact positions and velocities at t (φ = ωt, sin θ = −(r/L) sin ωt, cos θ > 0); at
  // t = 0: φ = 0, θ = 0, (x₂c, y₂c) = (r + L/2, 0), s = r + L, φ̇ = ω, θ̇ = −r ω/L,
  // (ẋ₂c, ẏ₂c) = (0, r ω/2), ṡ = 0.
  void ExactState(double t, VectorRef x, VectorRef y) const;
  // E = ½ yᵀM y + m1 g (r/2) sin φ + m2 g y₂c; along the exact motion dE/dt = λ₅ ω.
  double Energy(ConstVectorRef x, ConstVectorRef y) const;

  double omega() const { return omega_; }

 private:
  double r_, L_, omega_, m1_, m2_, m3_, g_;
};

// The registry entry "slider-crank".
ProblemSpec SliderCrankProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_SLIDER_CRANK_H_
