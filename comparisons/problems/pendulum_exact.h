// SPDX-License-Identifier: BSD-3-Clause
// This file defines PendulumExact, the independent exact reference solution of
// the planar pendulum used by the comparisons: a point mass on a massless rod of
// length l pinned at the origin, under gravity g acting in the -x2 direction,
// with position x = (x1, x2) and velocity y = (y1, y2). The angle theta from the
// downward vertical obeys theta'' = -(g/l) sin(theta), with x1 = l sin(theta)
// and x2 = -l cos(theta). For a libration (modulus k < 1) the solution is
// written in closed form with Jacobi elliptic functions,
//   theta(t)     = 2 arcsin(k sn(u | k^2)),
//   theta_dot(t) = 2 k omega0 cn(u | k^2),   u = omega0 t + u0,
// where omega0 = sqrt(g/l) and k^2 = sin^2(theta0/2) + theta_dot0^2/(4 omega0^2).
// The elliptic functions are evaluated with Boost.Math, which is independent of
// every integrator in dlm, so this solution can be used to measure their errors.

#ifndef DLM_COMPARISONS_PROBLEMS_PENDULUM_EXACT_H_
#define DLM_COMPARISONS_PROBLEMS_PENDULUM_EXACT_H_

#include <Eigen/Dense>

namespace dlm {

// The state of the pendulum at one time: the angle theta from the downward
// vertical, its rate theta_dot, the Cartesian position x = l (sin(theta),
// -cos(theta)) and the Cartesian velocity y = l theta_dot (cos(theta), sin(theta)).
struct PendulumExactState {
  double theta;
  double theta_dot;
  Eigen::Vector2d x;
  Eigen::Vector2d y;
};

// The exact libration of the planar pendulum started at position x0 with
// velocity y0 at t = 0.
class PendulumExact {
 public:
  // Sets up the exact solution for gravity g, rod length l, start position x0
  // and start velocity y0. The start angle is theta0 = atan2(x0_1, -x0_2) and the
  // start rate is theta_dot0 = y0 . (cos(theta0), sin(theta0)) / l. The phase u0
  // is the one with sn(u0) = sin(theta0/2)/k and cn(u0) = theta_dot0/(2 k omega0),
  // i.e. u0 = F(phi0 | k) with the amplitude phi0 = atan2(sin(theta0/2),
  // theta_dot0/(2 omega0)); so cn(u0) has the sign of theta_dot0 and a start at
  // rest gives u0 = +-K(k). Throws std::invalid_argument, naming the offending
  // input and what was expected, when g <= 0, l <= 0, an input is not finite,
  // the start is not on the circle |x0| = l (relative tolerance 1e-12), the
  // velocity is not tangential (|x0 . y0| > 1e-12 l |y0|), or the motion is not a
  // libration (k >= 1: a rotation or the separatrix, which are not supported).
  PendulumExact(double g, double l, const Eigen::Vector2d& x0,
                const Eigen::Vector2d& y0);

  // Returns the exact state at time t: with u = omega0 t + u0 (reduced modulo
  // 4 K(k)), theta = 2 arcsin(k sn(u)), theta_dot = 2 k omega0 cn(u),
  // x = l (2 k sn(u) dn(u), -(1 - 2 k^2 sn(u)^2)) and
  // y = l theta_dot (1 - 2 k^2 sn(u)^2, 2 k sn(u) dn(u)), where sn and cn come
  // from Boost and dn = sqrt(1 - k^2 sn(u)^2) (Boost's own dn is inaccurate near
  // u = +-K).
  PendulumExactState At(double t) const;

  // Returns the period of the libration, 4 K(k) / omega0, where K is the
  // complete elliptic integral of the first kind in terms of the modulus k.
  double Period() const;

  // Returns the elliptic modulus k = sqrt(sin^2(theta0/2) +
  // theta_dot0^2/(4 omega0^2)), which lies in [0, 1) and equals sin of half the
  // amplitude of the swing.
  double Modulus() const;

 private:
  // The rod length l.
  double l_;
  // The small-amplitude angular frequency omega0 = sqrt(g/l).
  double omega0_;
  // The elliptic modulus k.
  double k_;
  // The quarter period in the phase variable, K(k).
  double quarter_period_phase_;
  // The phase at t = 0, u0, in (-2 K(k), 2 K(k)].
  double u0_;
};

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_PENDULUM_EXACT_H_
