// SPDX-License-Identifier: BSD-3-Clause
// The knife edge on an inclined plane.
#include "problems/knife_edge.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

KnifeEdge::KnifeEdge(double m, double J, double g, double alpha)
    : AutoDiffMechanicalSystem(3, 0, 1), m_(m), J_(J), g_(g), alpha_(alpha) {
  if (!(m > 0.0) || !(J > 0.0) || !std::isfinite(g) || !std::isfinite(alpha)) {
    std::ostringstream os;
    os << "knife-edge: expected m > 0, J > 0 and finite g, alpha; got m = " << m << ", J = " << J
       << ", g = " << g << ", alpha = " << alpha;
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

void KnifeEdge::Mass(double, ConstVectorRef, MatrixRef M) const {
  M.setZero();
  M.diagonal() << m_, m_, J_;
}

void KnifeEdge::Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const {
  f << m_ * g_ * std::sin(alpha_), 0.0, 0.0;
}

void KnifeEdge::Exact(double omega, double t, VectorRef x, VectorRef y) const {
  const double a = g_ * std::sin(alpha_), w = omega;
  x << a / (4 * w * w) * (1 - std::cos(2 * w * t)), a / (2 * w) * (t - std::sin(2 * w * t) / (2 * w)),
      w * t;
  y << a / (2 * w) * std::sin(2 * w * t), a / (2 * w) * (1 - std::cos(2 * w * t)), w;
}

ProblemSpec KnifeEdgeProblem() {
  ProblemSpec spec;
  spec.name = "knife-edge";
  spec.description =
      "Knife edge on an inclined plane (nonholonomic): x = (X, Y, theta) with X downhill, "
      "M = diag(m, m, J), force m g sin(alpha) along X, velocity constraint "
      "sin(theta) X' - cos(theta) Y' = 0 (reported as V0; no P column). Start at rest at the "
      "origin turning at rate omega. Reference: exact, theta = omega t, "
      "X = g sin(alpha)/(4 omega^2) (1 - cos 2 omega t), Y = g sin(alpha)/(2 omega) "
      "(t - sin(2 omega t)/(2 omega)).";
  spec.parameters = {{"m", 1.0, "mass [kg]"},
                     {"J", 1.0, "moment of inertia about the vertical [kg m^2]"},
                     {"g", 9.81, "gravity [m/s^2]"},
                     {"alpha", 0.3, "slope of the plane [rad]"},
                     {"omega", 1.0, "start heading rate [rad/s]"}};
  spec.make = [](const ParameterValues& v) {
    ProblemInstance p;
    p.mechanical = std::make_unique<KnifeEdge>(v.at("m"), v.at("J"), v.at("g"), v.at("alpha"));
    p.x0 = Vector::Zero(3);
    p.y0 = Vector(3);
    p.y0 << 0.0, 0.0, v.at("omega");
    return p;
  };
  return spec;
}

}  // namespace dlm
