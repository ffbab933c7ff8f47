// SPDX-License-Identifier: BSD-3-Clause
// A knife edge (a skate) on an inclined plane: a NONHOLONOMIC constraint — the blade cannot move
// sideways. Plane coordinates X (downhill), Y, heading θ; gravity's component g sin α pulls
// along +X.
//
//   x = (X, Y, θ), y = (Ẋ, Ẏ, θ̇);  M = diag(m, m, J);  B = (m g sin α, 0, 0)
//   velocity-level constraint  r = sin θ Ẋ − cos θ Ẏ = 0    (A, Ȧy − ḃ by automatic
//   differentiation of r)
//
// Exact (Neimark–Fufaev): θ = θ̇₀ t (no torque; the constraint force has no θ component), and
// from rest at the origin X = g sin α/(4ω²) (1 − cos 2ωt), Y = g sin α/(2ω) (t − sin 2ωt/(2ω)),
// ω = θ̇₀. Defaults m = 1, J = 1, g = 9.81, α = 0.3, ω = 1; start x = 0, y = (0, 0, ω).
#ifndef DLM_COMPARISONS_PROBLEMS_KNIFE_EDGE_H_
#define DLM_COMPARISONS_PROBLEMS_KNIFE_EDGE_H_

#include "dlm/autodiff_system.h"
#include "problems/problem.h"

namespace dlm {

class KnifeEdge : public AutoDiffMechanicalSystem<KnifeEdge> {
 public:
  // m > 0, J > 0 (moment of inertia), g, alpha (slope angle).
  KnifeEdge(double m, double J, double g, double alpha);

  void Mass(double t, ConstVectorRef x, MatrixRef M) const override;
  bool HasConstantMass() const override { return true; }
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override;
  // r = A y − b = sin θ Ẋ − cos θ Ẏ.
  template <typename T>
  void EvalVelocityResidual(const T* x, const T* y, const T&, T* r) const {
    using std::cos;
    using std::sin;
    r[0] = sin(x[2]) * y[0] - cos(x[2]) * y[1];
  }
  // The exact state at t for a start at rest at the origin with heading rate omega ≠ 0.
  void Exact(double omega, double t, VectorRef x, VectorRef y) const;

 private:
  double m_, J_, g_, alpha_;
};

// The registry entry "knife-edge".
ProblemSpec KnifeEdgeProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_KNIFE_EDGE_H_
