// SPDX-License-Identifier: BSD-3-Clause
// A bead of mass m sliding without friction on a straight wire through the origin that rotates
// uniformly at rate Ω in the horizontal plane (no gravity): a RHEONOMIC holonomic constraint.
//
//   x = (x₁, x₂), y = (y₁, y₂);  M = m I;  B = 0
//   P = −sin(Ωt) x₁ + cos(Ωt) x₂            (d = −P_t and Ċy − ḋ by automatic differentiation)
//
// Exact: the distance along the wire obeys r̈ = Ω² r, so r(t) = r₀ cosh Ωt + (v₀/Ω) sinh Ωt and
// x = r (cos Ωt, sin Ωt). Start x = (r₀, 0), y = (v₀, Ω r₀); defaults m = 1, Ω = 1, r₀ = 1,
// v₀ = 0.
#ifndef DLM_COMPARISONS_PROBLEMS_ROTATING_WIRE_H_
#define DLM_COMPARISONS_PROBLEMS_ROTATING_WIRE_H_

#include "dlm/autodiff_system.h"
#include "problems/problem.h"

namespace dlm {

class RotatingWire : public AutoDiffMechanicalSystem<RotatingWire> {
 public:
  RotatingWire(double m, double omega);

  void Mass(double t, ConstVectorRef x, MatrixRef M) const override;
  bool HasConstantMass() const override { return true; }
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override;
  // P = −sin(Ωt) x₁ + cos(Ωt) x₂.
  template <typename T>
  void EvalP(const T* x, const T& t, T* P) const {
    using std::cos;
    using std::sin;
    P[0] = -sin(omega_ * t) * x[0] + cos(omega_ * t) * x[1];
  }
  // The exact position and velocity at t for the start r₀, v₀ at t = 0.
  void Exact(double r0, double v0, double t, VectorRef x, VectorRef y) const;

 private:
  double m_, omega_;
};

// The registry entry "rotating-wire".
ProblemSpec RotatingWireProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_ROTATING_WIRE_H_
