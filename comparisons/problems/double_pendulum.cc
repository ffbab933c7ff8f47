// SPDX-License-Identifier: BSD-3-Clause
// The planar double pendulum.
#include "problems/double_pendulum.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

DoublePendulum::DoublePendulum(double m1, double m2, double l1, double l2, double g)
    : AutoDiffMechanicalSystem(4, 2), m1_(m1), m2_(m2), l1_(l1), l2_(l2), g_(g) {
  if (!(m1 > 0.0) || !(m2 > 0.0) || !(l1 > 0.0) || !(l2 > 0.0) || !std::isfinite(g)) {
    std::ostringstream os;
    os << "double-pendulum: expected m1, m2, l1, l2 > 0 and a finite g; got m1 = " << m1
       << ", m2 = " << m2 << ", l1 = " << l1 << ", l2 = " << l2 << ", g = " << g;
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

void DoublePendulum::Mass(double, ConstVectorRef, MatrixRef M) const {
  M.setZero();
  M.diagonal() << m1_, m1_, m2_, m2_;
}

void DoublePendulum::Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const {
  f << 0.0, -m1_ * g_, 0.0, -m2_ * g_;
}

double DoublePendulum::Energy(ConstVectorRef x, ConstVectorRef y) const {
  return 0.5 * m1_ * y.head(2).squaredNorm() + 0.5 * m2_ * y.tail(2).squaredNorm() +
         g_ * (m1_ * x[1] + m2_ * x[3]);
}

ProblemSpec DoublePendulumProblem() {
  ProblemSpec spec;
  spec.name = "double-pendulum";
  spec.description =
      "Planar double pendulum: point masses m1, m2 on massless rods l1 (pinned at the origin) "
      "and l2, gravity g in -x2. x = (p1x, p1y, p2x, p2y), y likewise; P1 = |p1|^2 - l1^2, "
      "P2 = |p2 - p1|^2 - l2^2. Start: both rods at angle theta0 from the downward vertical, at "
      "rest. Reference: the angle formulation (minimal coordinates); energy is conserved.";
  spec.parameters = {{"m1", 1.0, "first mass [kg]"},
                     {"m2", 1.0, "second mass [kg]"},
                     {"l1", 1.0, "first rod [m]"},
                     {"l2", 1.0, "second rod [m]"},
                     {"g", 9.81, "gravity [m/s^2], along -x2"},
                     {"theta0", M_PI / 2, "start angle of both rods from the downward vertical"}};
  spec.make = [](const ParameterValues& v) {
    ProblemInstance p;
    const double l1 = v.at("l1"), l2 = v.at("l2"), th = v.at("theta0");
    p.mechanical = std::make_unique<DoublePendulum>(v.at("m1"), v.at("m2"), l1, l2, v.at("g"));
    p.x0 = Vector(4);
    p.x0 << l1 * std::sin(th), -l1 * std::cos(th), (l1 + l2) * std::sin(th),
        -(l1 + l2) * std::cos(th);
    p.y0 = Vector::Zero(4);
    return p;
  };
  return spec;
}

}  // namespace dlm
