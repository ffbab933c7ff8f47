// SPDX-License-Identifier: BSD-3-Clause
// A point mass sliding without friction on a straight line through the origin at angle α to the
// horizontal, gravity g in −x₂: the simplest problem with a LINEAR constraint (docs/method.md §4,
// promise 4: met to round-off after one step, for any explicit method).
//
//   x = (x₁, x₂), y = (y₁, y₂);  M = m I;  B = (0, −m g)
//   P = −sin α x₁ + cos α x₂,  C = (−sin α, cos α),  d = 0,  Ċ y = 0
//
// Exact solution from a start s₀, ṡ₀ along the line's direction u = (cos α, sin α):
// s(t) = s₀ + ṡ₀ t − ½ g sin α t², x = s u, y = ṡ u. Default α = 0.5, start x = u, y = 0.
#ifndef DLM_COMPARISONS_PROBLEMS_INCLINED_LINE_H_
#define DLM_COMPARISONS_PROBLEMS_INCLINED_LINE_H_

#include "dlm/mechanical_system.h"
#include "problems/problem.h"

namespace dlm {

class InclinedLine : public MechanicalSystem {
 public:
  // m > 0 (mass), g (gravity), alpha (angle of the line to the horizontal, radians).
  InclinedLine(double m, double g, double alpha);

  int nq() const override { return 2; }
  int nc() const override { return 1; }
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override;
  bool HasConstantMass() const override { return true; }
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override;
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override;
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override;
  bool IsRheonomic() const override { return false; }  // d = 0
  void AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                        VectorRef a) const override;

  // The exact position and velocity at time t for a start on the line at arc length s0 with
  // speed v0 along u = (cos α, sin α).
  void Exact(double s0, double v0, double t, VectorRef x, VectorRef y) const;

 private:
  double m_, g_, alpha_;
};

// The registry entry "inclined-line".
ProblemSpec InclinedLineProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_INCLINED_LINE_H_
