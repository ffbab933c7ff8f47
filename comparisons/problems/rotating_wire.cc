// SPDX-License-Identifier: BSD-3-Clause
// The bead on a rotating wire.
#include "problems/rotating_wire.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

RotatingWire::RotatingWire(double m, double omega)
    : AutoDiffMechanicalSystem(2, 1), m_(m), omega_(omega) {
  if (!(m > 0.0) || !(omega > 0.0) || !std::isfinite(omega)) {
    std::ostringstream os;
    os << "rotating-wire: expected m > 0 and a finite omega > 0; got m = " << m
       << ", omega = " << omega;
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

void RotatingWire::Mass(double, ConstVectorRef, MatrixRef M) const {
  M.setIdentity();
  M *= m_;
}

void RotatingWire::Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const {
  f.setZero();
}

void RotatingWire::Exact(double r0, double v0, double t, VectorRef x, VectorRef y) const {
  const double w = omega_;
  const double r = r0 * std::cosh(w * t) + v0 / w * std::sinh(w * t);
  const double r_dot = r0 * w * std::sinh(w * t) + v0 * std::cosh(w * t);
  const double c = std::cos(w * t), s = std::sin(w * t);
  x << r * c, r * s;
  y << r_dot * c - r * w * s, r_dot * s + r * w * c;
}

ProblemSpec RotatingWireProblem() {
  ProblemSpec spec;
  spec.name = "rotating-wire";
  spec.description =
      "Bead of mass m on a straight wire through the origin rotating at rate omega in the "
      "horizontal plane, no gravity: a rheonomic constraint P = -sin(omega t) x1 + "
      "cos(omega t) x2. x = (x1, x2), y = (y1, y2). Start x = (r0, 0), y = (v0, omega r0). "
      "Reference: exact, r(t) = r0 cosh(omega t) + (v0/omega) sinh(omega t) along the wire.";
  spec.parameters = {{"m", 1.0, "bead mass [kg]"},
                     {"omega", 1.0, "rotation rate of the wire [rad/s]"},
                     {"r0", 1.0, "start distance along the wire [m]"},
                     {"v0", 0.0, "start speed along the wire [m/s]"}};
  spec.make = [](const ParameterValues& v) {
    ProblemInstance p;
    const double w = v.at("omega"), r0 = v.at("r0"), v0 = v.at("v0");
    p.mechanical = std::make_unique<RotatingWire>(v.at("m"), w);
    p.x0 = Vector(2);
    p.x0 << r0, 0.0;
    p.y0 = Vector(2);
    p.y0 << v0, w * r0;
    return p;
  };
  return spec;
}

}  // namespace dlm
