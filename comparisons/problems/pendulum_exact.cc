// SPDX-License-Identifier: BSD-3-Clause
// This file implements PendulumExact, the exact libration of the planar
// pendulum in terms of the Jacobi elliptic functions sn, cn and dn and the
// elliptic integral of the first kind F, all taken from Boost.Math. Boost takes
// the modulus k (not the parameter m = k^2) as its first argument.

#include "problems/pendulum_exact.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

#include <boost/math/special_functions/ellint_1.hpp>
#include <boost/math/special_functions/jacobi_elliptic.hpp>

namespace dlm {
namespace {

// Relative tolerance for the start being on the circle and the start velocity
// being tangential.
constexpr double kStartTolerance = 1e-12;

// Throws std::invalid_argument with the message "PendulumExact: " + message.
[[noreturn]] void Fail(const std::string& message) {
  throw std::invalid_argument("PendulumExact: " + message);
}

// Formats a double with all significant digits, for error messages.
std::string Show(double value) {
  std::ostringstream out;
  out << std::setprecision(17) << value;
  return out.str();
}

// Formats a 2-vector as "(a, b)", for error messages.
std::string Show(const Eigen::Vector2d& v) {
  return "(" + Show(v(0)) + ", " + Show(v(1)) + ")";
}

}  // namespace

PendulumExact::PendulumExact(double g, double l, const Eigen::Vector2d& x0,
                             const Eigen::Vector2d& y0) {
  if (!std::isfinite(g) || g <= 0.0) {
    Fail("gravity g must be finite and > 0, got g = " + Show(g) + ".");
  }
  if (!std::isfinite(l) || l <= 0.0) {
    Fail("rod length l must be finite and > 0, got l = " + Show(l) + ".");
  }
  if (!x0.allFinite()) {
    Fail("start position x0 must be finite, got x0 = " + Show(x0) + ".");
  }
  if (!y0.allFinite()) {
    Fail("start velocity y0 must be finite, got y0 = " + Show(y0) + ".");
  }
  const double radius = x0.norm();
  if (std::abs(radius - l) > kStartTolerance * l) {
    Fail("start position x0 = " + Show(x0) + " must lie on the circle |x0| = l = " +
         Show(l) + " (relative tolerance 1e-12), but |x0| = " + Show(radius) +
         ".");
  }
  const double radial = x0.dot(y0);
  if (std::abs(radial) > kStartTolerance * l * y0.norm()) {
    Fail("start velocity y0 = " + Show(y0) +
         " must be tangential to the circle at x0 = " + Show(x0) +
         " (|x0 . y0| <= 1e-12 l |y0|), but x0 . y0 = " + Show(radial) + ".");
  }

  l_ = l;
  omega0_ = std::sqrt(g / l);

  // The start angle from the downward vertical and its rate.
  const double theta0 = std::atan2(x0(0), -x0(1));
  const double theta_dot0 =
      (y0(0) * std::cos(theta0) + y0(1) * std::sin(theta0)) / l;

  // sin(theta0/2) = k sn(u0) and theta_dot0 / (2 omega0) = k cn(u0).
  const double k_sn0 = std::sin(0.5 * theta0);
  const double k_cn0 = theta_dot0 / (2.0 * omega0_);
  const double k_squared = k_sn0 * k_sn0 + k_cn0 * k_cn0;
  if (!(k_squared < 1.0)) {
    Fail("the start (x0 = " + Show(x0) + ", y0 = " + Show(y0) +
         ") has k^2 = sin^2(theta0/2) + theta_dot0^2/(4 g/l) = " +
         Show(k_squared) +
         " >= 1, so the motion is a rotation (k > 1) or on the separatrix "
         "(k = 1); only librations (k < 1) are supported.");
  }
  k_ = std::sqrt(k_squared);
  quarter_period_phase_ = boost::math::ellint_1(k_);

  // The amplitude phi0 has sin(phi0) = sn(u0) and cos(phi0) = cn(u0); atan2
  // picks the branch with cn(u0) of the sign of theta_dot0, and F(phi0 | k)
  // handles |phi0| > pi/2 by the periodicity F(phi + pi) = F(phi) + 2 K.
  const double phi0 = std::atan2(k_sn0, k_cn0);
  u0_ = boost::math::ellint_1(k_, phi0);
}

PendulumExactState PendulumExact::At(double t) const {
  const double u =
      std::remainder(omega0_ * t + u0_, 4.0 * quarter_period_phase_);
  double cn = 0.0;
  double boost_dn = 0.0;
  const double sn = boost::math::jacobi_elliptic(k_, u, &cn, &boost_dn);
  // Boost's dn (from the descending Landen / AGM recurrence) loses accuracy near
  // the quarter periods u = +-K: for k = 1/sqrt(2) it is off by 1.7e-3 at u = K
  // in Boost 1.74, while sn and cn stay accurate. So dn is taken from the
  // identity dn = sqrt(1 - k^2 sn^2), which is well conditioned for k < 1
  // because then 1 - k^2 sn^2 >= 1 - k^2 > 0.
  const double dn = std::sqrt(1.0 - k_ * k_ * sn * sn);

  // sin(theta/2) = k sn and cos(theta/2) = dn >= 0, hence
  // sin(theta) = 2 k sn dn and cos(theta) = 1 - 2 k^2 sn^2.
  const double half_sin = k_ * sn;
  const double sin_theta = 2.0 * half_sin * dn;
  const double cos_theta = 1.0 - 2.0 * half_sin * half_sin;

  PendulumExactState state;
  state.theta = 2.0 * std::asin(half_sin);
  state.theta_dot = 2.0 * k_ * omega0_ * cn;
  state.x = Eigen::Vector2d(l_ * sin_theta, -l_ * cos_theta);
  state.y = l_ * state.theta_dot * Eigen::Vector2d(cos_theta, sin_theta);
  return state;
}

double PendulumExact::Period() const {
  return 4.0 * quarter_period_phase_ / omega0_;
}

double PendulumExact::Modulus() const { return k_; }

}  // namespace dlm
