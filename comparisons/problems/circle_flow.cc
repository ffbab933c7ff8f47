// SPDX-License-Identifier: BSD-3-Clause
// The first-order circle flow.
#include "problems/circle_flow.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

CircleFlow::CircleFlow(double omega, double a, double kappa)
    : AutoDiffFirstOrderSystem(2, 1), omega_(omega), a_(a), kappa_(kappa) {
  if (!std::isfinite(omega) || !std::isfinite(a) || !std::isfinite(kappa)) {
    std::ostringstream os;
    os << "circle-flow: expected finite omega, a, kappa; got " << omega << ", " << a << ", "
       << kappa;
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

void CircleFlow::LeadingMatrix(double, ConstVectorRef x, MatrixRef G) const {
  const double s = 1.0 + x.squaredNorm();
  G << s, -kappa_, kappa_, s;
}

void CircleFlow::Forces(double t, ConstVectorRef x, VectorRef f) const {
  Eigen::Matrix2d G;
  LeadingMatrix(t, x, G);
  const Eigen::Vector2d field(-omega_ * x[1] + a_ * x[0], omega_ * x[0] + a_ * x[1]);
  f.noalias() = G * field;
}

double CircleFlow::RotationRate(bool z_is_inverse_g) const {
  // On the circle s = 2: λ = −a (s² + κ²)/(2 s) and its tangential share adds a κ / s.
  return z_is_inverse_g ? omega_ + a_ * kappa_ / 2.0 : omega_;
}

ProblemSpec CircleFlowProblem() {
  ProblemSpec spec;
  spec.name = "circle-flow";
  spec.description =
      "First-order system G(x) x' = B(x) held on the unit circle P = |x|^2 - 1: "
      "G = (1 + |x|^2) I + kappa J (not symmetric), B = G (omega J x + a x). x = (x1, x2); CSV "
      "columns t, x, P (no y, no V). Start x = (1, 0). Reference: exact, uniform rotation at "
      "rate omega + a kappa / 2 for Z = G^-1 (the default --z-weight), omega for Z = I.";
  spec.parameters = {{"omega", 2.0, "rotation rate of the free flow [rad/s]"},
                     {"a", 0.7, "outward spiral rate of the free flow [1/s]"},
                     {"kappa", 0.4, "skew part of G"}};
  spec.make = [](const ParameterValues& v) {
    ProblemInstance p;
    p.first_order = std::make_unique<CircleFlow>(v.at("omega"), v.at("a"), v.at("kappa"));
    p.x0 = Vector(2);
    p.x0 << 1.0, 0.0;
    p.y0 = Vector(0);
    return p;
  };
  return spec;
}

}  // namespace dlm
