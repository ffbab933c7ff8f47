// SPDX-License-Identifier: BSD-3-Clause
// A point mass on an inclined line.
#include "problems/inclined_line.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

InclinedLine::InclinedLine(double m, double g, double alpha) : m_(m), g_(g), alpha_(alpha) {
  if (!(m > 0.0) || !std::isfinite(g) || !std::isfinite(alpha)) {
    std::ostringstream os;
    os << "inclined-line: expected m > 0 and finite g, alpha; got m = " << m << ", g = " << g
       << ", alpha = " << alpha;
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

void InclinedLine::Mass(double, ConstVectorRef, MatrixRef M) const {
  M.setIdentity();
  M *= m_;
}

void InclinedLine::Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const {
  f << 0.0, -m_ * g_;
}

void InclinedLine::Constraint(double, ConstVectorRef x, VectorRef P) const {
  P[0] = -std::sin(alpha_) * x[0] + std::cos(alpha_) * x[1];
}

void InclinedLine::ConstraintJacobian(double, ConstVectorRef, MatrixRef C) const {
  C(0, 0) = -std::sin(alpha_);
  C(0, 1) = std::cos(alpha_);
}

void InclinedLine::AccelerationTerm(double, ConstVectorRef, ConstVectorRef, VectorRef a) const {
  a[0] = 0.0;
}

void InclinedLine::Exact(double s0, double v0, double t, VectorRef x, VectorRef y) const {
  const double accel = -g_ * std::sin(alpha_);
  const double s = s0 + v0 * t + 0.5 * accel * t * t;
  const double v = v0 + accel * t;
  x << s * std::cos(alpha_), s * std::sin(alpha_);
  y << v * std::cos(alpha_), v * std::sin(alpha_);
}

ProblemSpec InclinedLineProblem() {
  ProblemSpec spec;
  spec.name = "inclined-line";
  spec.description =
      "Point mass m sliding without friction on the line through the origin at angle alpha to "
      "the horizontal, gravity g in -x2. x = (x1, x2), y = (y1, y2), one LINEAR constraint "
      "P = -sin(alpha) x1 + cos(alpha) x2. Start x = (cos alpha, sin alpha), y = 0. Reference: "
      "exact, s(t) = s0 + v0 t - g sin(alpha) t^2 / 2 along the line.";
  spec.parameters = {{"m", 1.0, "mass [kg]"},
                     {"g", 9.8, "gravity [m/s^2], acting along -x2"},
                     {"alpha", 0.5, "angle of the line to the horizontal [rad]"}};
  spec.make = [](const ParameterValues& v) {
    ProblemInstance p;
    const double alpha = v.at("alpha");
    p.mechanical = std::make_unique<InclinedLine>(v.at("m"), v.at("g"), alpha);
    p.x0 = Vector(2);
    p.x0 << std::cos(alpha), std::sin(alpha);
    p.y0 = Vector::Zero(2);
    return p;
  };
  return spec;
}

}  // namespace dlm
