// SPDX-License-Identifier: BSD-3-Clause
// The driven slider-crank: mass, forces, exact kinematics and the registry entry.
#include "problems/slider_crank.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

SliderCrank::SliderCrank(double r, double L, double omega, double m1, double m2, double m3,
                         double g)
    : AutoDiffMechanicalSystem(5, 5),
      r_(r),
      L_(L),
      omega_(omega),
      m1_(m1),
      m2_(m2),
      m3_(m3),
      g_(g) {
  if (!(r > 0.0) || !(L > r) || !std::isfinite(L) || !std::isfinite(omega) || !(m1 > 0.0) ||
      !(m2 > 0.0) || !(m3 > 0.0) || !std::isfinite(m1 + m2 + m3) || !std::isfinite(g)) {
    std::ostringstream os;
    os << "slider-crank: expected 0 < r < L, positive masses and finite omega, g; got r = " << r
       << ", L = " << L << ", omega = " << omega << ", m1 = " << m1 << ", m2 = " << m2
       << ", m3 = " << m3 << ", g = " << g;
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

void SliderCrank::Mass(double, ConstVectorRef, MatrixRef M) const {
  M.setZero();
  M.diagonal() << m1_ * r_ * r_ / 3.0, m2_, m2_, m2_ * L_ * L_ / 12.0, m3_;
}

void SliderCrank::Forces(double, ConstVectorRef x, ConstVectorRef, VectorRef f) const {
  f << -m1_ * g_ * 0.5 * r_ * std::cos(x[0]), 0.0, -m2_ * g_, 0.0, 0.0;
}

double SliderCrank::SliderPosition(double t) const {
  const double sn = std::sin(omega_ * t);
  return r_ * std::cos(omega_ * t) + std::sqrt(L_ * L_ - r_ * r_ * sn * sn);
}

void SliderCrank::ExactState(double t, VectorRef x, VectorRef y) const {
  const double phi = omega_ * t, sp = std::sin(phi), cp = std::cos(phi);
  const double st = -r_ / L_ * sp, ct = std::sqrt(1.0 - st * st);
  const double theta = std::atan2(st, ct);
  // L cos θ θ̇ = −r ω cos φ from L sin θ = −r sin φ.
  const double theta_dot = -r_ * omega_ * cp / (L_ * ct);
  const double half = 0.5 * L_;
  x << phi, r_ * cp + half * ct, r_ * sp + half * st, theta, r_ * cp + L_ * ct;
  const double ax = -r_ * omega_ * sp, ay = r_ * omega_ * cp;  // velocity of the crank pin
  y << omega_, ax - half * st * theta_dot, ay + half * ct * theta_dot, theta_dot,
      ax - L_ * st * theta_dot;
}

double SliderCrank::Energy(ConstVectorRef x, ConstVectorRef y) const {
  const double kinetic =
      0.5 * (m1_ * r_ * r_ / 3.0 * y[0] * y[0] + m2_ * (y[1] * y[1] + y[2] * y[2]) +
             m2_ * L_ * L_ / 12.0 * y[3] * y[3] + m3_ * y[4] * y[4]);
  return kinetic + m1_ * g_ * 0.5 * r_ * std::sin(x[0]) + m2_ * g_ * x[2];
}

ProblemSpec SliderCrankProblem() {
  ProblemSpec spec;
  spec.name = "slider-crank";
  spec.description =
      "Driven slider-crank (closed loop, rheonomic driving constraint): crank (uniform rod, "
      "mass m1, length r, angle phi about the origin), connecting rod (uniform, mass m2, length "
      "L, centre (x2c, y2c), angle theta), slider (mass m3 at (s, 0)), gravity g in -x2. "
      "x = (phi, x2c, y2c, theta, s), y likewise; M = diag(m1 r^2/3, m2, m2, m2 L^2/12, m3); "
      "four pin constraints and the drive phi - omega t = 0 (zero degrees of freedom; C, d, "
      "Cdot*y - ddot by automatic differentiation). Start on the exact motion at t = 0 "
      "(phi = theta = 0, s = r + L, phidot = omega). Step: rk4 with h = 1e-3 (errors at "
      "round-off; the error is per step, order 5, not accumulated: 2e-7 at h = 0.05). Reference: "
      "exact kinematics s(t) = r cos(omega t) + sqrt(L^2 - r^2 sin^2(omega t)); the driving "
      "torque is lambda4 and dE/dt = lambda4 omega.";
  spec.parameters = {{"r", 0.1, "crank length [m]"},
                     {"L", 0.3, "connecting rod length [m], > r"},
                     {"omega", 2 * M_PI, "crank rate [rad/s]"},
                     {"m1", 1.0, "crank mass [kg]"},
                     {"m2", 1.0, "connecting rod mass [kg]"},
                     {"m3", 0.5, "slider mass [kg]"},
                     {"g", 9.81, "gravity [m/s^2], along -x2"}};
  spec.make = [](const ParameterValues& v) {
    ProblemInstance p;
    auto model = std::make_unique<SliderCrank>(v.at("r"), v.at("L"), v.at("omega"), v.at("m1"),
                                               v.at("m2"), v.at("m3"), v.at("g"));
    p.x0 = Vector(5);
    p.y0 = Vector(5);
    model->ExactState(0.0, p.x0, p.y0);
    p.mechanical = std::move(model);
    return p;
  };
  return spec;
}

}  // namespace dlm
