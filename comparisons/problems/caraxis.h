// SPDX-License-Identifier: BSD-3-Clause
// The car axis (docs/problems.md §4; the IVP Test Set problem "caraxis", after Rentrop, Roche and
// Steinebach 1989): an axis of length L carries a wheel at each end; the left wheel (xl, yl) is
// held at the fixed length L0 by a spring to the origin and the right one (xr, yr) by a spring
// to the point (xb, yb) of a bumpy road that moves with time. Two holonomic constraints, the
// first RHEONOMIC; index 3; interval [0, 3].
//
//   x = p = (xl, yl, xr, yr), y = ṗ likewise;  M = k I₄, k = Mc ε²/2;  M p̈ = f + Cᵀλ, 0 = Φ
//   yb(t) = r sin ωt,  xb(t) = √(L² − yb²)
//
// f at Forces, Φ at EvalP; C = G, d = −Φ_t and Ċy − ḋ by automatic differentiation of Φ(p, t).
// The collection writes k p̈ = f + Gᵀλ: its λ has dlm's sign. Defaults ε = 1e-2, Mc = 10, L = 1,
// L0 = 1/2, r = 0.1, ω = 10, g = 1; consistent start p = (0, 1/2, L, 1/2), ṗ = (−1/2, 0, −1/2, 0)
// (docs/problems.md §4). References: no printed solution is used; consistency of the start,
// self-convergence and bounded constraints. Recommended steps: docs/problems.md §4.
#ifndef DLM_COMPARISONS_PROBLEMS_CARAXIS_H_
#define DLM_COMPARISONS_PROBLEMS_CARAXIS_H_

#include "dlm/autodiff_system.h"
#include "problems/problem.h"

namespace dlm {

// final: Evaluate computes M and B + F itself (sharing the trigonometry), so a derived class
// that overrode Mass or Forces would not be seen by the one-pass RHS (MechanicalSystem::Evaluate).
class CarAxis final : public AutoDiffMechanicalSystem<CarAxis> {
 public:
  // eps > 0, Mc > 0, L > r > 0, L0 > 0, omega, g finite. Throws Error(kIllInput) otherwise.
  CarAxis(double eps, double Mc, double L, double L0, double r, double omega, double g);

  // M = k I₄.
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override;
  bool HasConstantMass() const override { return true; }
  // f(p, t), the springs and gravity, with Ll = √(xl² + yl²), Lr = √((xr−xb)² + (yr−yb)²):
  //   f = ((L0−Ll) xl/Ll, (L0−Ll) yl/Ll − k g, (L0−Lr)(xr−xb)/Lr, (L0−Lr)(yr−yb)/Lr − k g)
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override;
  // M, f, Φ, C, d = −Φ_t and Ċṗ − ḋ in one pass sharing yb(t), xb(t) and their derivatives
  // (ẏb = r ω cos ωt, ÿb = −ω² yb, ẋb = −yb ẏb/xb, ẍb = −(ẏb² + yb ÿb)/xb − (yb ẏb)²/xb³):
  //   C = [[xb, yb, 0, 0], 2 [dx, dy, −dx, −dy]] (dx = xl − xr, dy = yl − yr)
  //   d = (−(ẋb xl + ẏb yl), 0)
  //   Ċṗ − ḋ = (2 (ẋb ẋl + ẏb ẏl) + ẍb xl + ÿb yl, 2 ((ẋl − ẋr)² + (ẏl − ẏr)²))
  void Evaluate(double t, ConstVectorRef x, ConstVectorRef y,
                const EvaluationOutputs& out) const override;
  // Φ1 = xb(t) xl + yb(t) yl,  Φ2 = (xl−xr)² + (yl−yr)² − L².
  template <typename T>
  void EvalP(const T* p, const T& t, T* P) const {
    using std::sin;
    using std::sqrt;
    const T yb = r_ * sin(omega_ * t);
    const T xb = sqrt(L_ * L_ - yb * yb);
    P[0] = xb * p[0] + yb * p[1];
    const T dx = p[0] - p[2], dy = p[1] - p[3];
    P[1] = dx * dx + dy * dy - L_ * L_;
  }

  // k = Mc ε²/2, the mass of each wheel coordinate.
  double k() const { return k_; }

 private:
  double k_, L_, L0_, r_, omega_, g_;
};

// The registry entry "caraxis".
ProblemSpec CarAxisProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_CARAXIS_H_
