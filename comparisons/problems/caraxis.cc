// SPDX-License-Identifier: BSD-3-Clause
// The car axis: mass, forces and the registry entry.
#include "problems/caraxis.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

CarAxis::CarAxis(double eps, double Mc, double L, double L0, double r, double omega, double g)
    : AutoDiffMechanicalSystem(4, 2),
      k_(Mc * eps * eps / 2.0),
      L_(L),
      L0_(L0),
      r_(r),
      omega_(omega),
      g_(g) {
  if (!(eps > 0.0) || !(Mc > 0.0) || !(L > 0.0) || !(L0 > 0.0) || !(r >= 0.0) || !(r < L) ||
      !std::isfinite(eps) || !std::isfinite(Mc) || !std::isfinite(L) || !std::isfinite(L0) ||
      !std::isfinite(omega) || !std::isfinite(g)) {
    std::ostringstream os;
    os << "caraxis: expected eps, Mc, L, L0 > 0, 0 <= r < L and finite omega, g; got eps = " << eps
       << ", Mc = " << Mc << ", L = " << L << ", L0 = " << L0 << ", r = " << r
       << ", omega = " << omega << ", g = " << g;
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

void CarAxis::Mass(double, ConstVectorRef, MatrixRef M) const {
  M.setIdentity();
  M *= k_;
}

void CarAxis::Forces(double t, ConstVectorRef p, ConstVectorRef, VectorRef f) const {
  const double yb = r_ * std::sin(omega_ * t);
  const double xb = std::sqrt(L_ * L_ - yb * yb);
  const double xl = p[0], yl = p[1], xr = p[2], yr = p[3];
  const double Ll = std::hypot(xl, yl), Lr = std::hypot(xr - xb, yr - yb);
  f[0] = (L0_ - Ll) * xl / Ll;
  f[1] = (L0_ - Ll) * yl / Ll - k_ * g_;
  f[2] = (L0_ - Lr) * (xr - xb) / Lr;
  f[3] = (L0_ - Lr) * (yr - yb) / Lr - k_ * g_;
}

void CarAxis::Evaluate(double t, ConstVectorRef p, ConstVectorRef v,
                       const EvaluationOutputs& out) const {
  const double s = std::sin(omega_ * t), c = std::cos(omega_ * t);
  const double yb = r_ * s;
  const double xb = std::sqrt(L_ * L_ - yb * yb);
  const double xl = p[0], yl = p[1], xr = p[2], yr = p[3];
  if (out.M) {
    Eigen::Map<Eigen::Matrix4d> M(out.M);
    M.setIdentity();
    M *= k_;
  }
  if (out.f) {
    const double Ll = std::hypot(xl, yl), Lr = std::hypot(xr - xb, yr - yb);
    out.f[0] = (L0_ - Ll) * xl / Ll;
    out.f[1] = (L0_ - Ll) * yl / Ll - k_ * g_;
    out.f[2] = (L0_ - Lr) * (xr - xb) / Lr;
    out.f[3] = (L0_ - Lr) * (yr - yb) / Lr - k_ * g_;
  }
  const double dx = xl - xr, dy = yl - yr;
  if (out.P) {
    out.P[0] = xb * xl + yb * yl;
    out.P[1] = dx * dx + dy * dy - L_ * L_;
  }
  if (out.C) {
    Eigen::Map<Matrix, 0, Eigen::OuterStride<>> C(out.C, 2, 4,
                                                  Eigen::OuterStride<>(out.ld_C > 0 ? out.ld_C : 2));
    C << xb, yb, 0.0, 0.0, 2.0 * dx, 2.0 * dy, -2.0 * dx, -2.0 * dy;
  }
  const double yb_t = r_ * omega_ * c, xb_t = -yb * yb_t / xb;
  if (out.d) {
    out.d[0] = -(xb_t * xl + yb_t * yl);
    out.d[1] = 0.0;
  }
  if (out.acc) {
    const double yb_tt = -omega_ * omega_ * yb;
    const double xb_tt = -(yb_t * yb_t + yb * yb_tt) / xb - (yb * yb_t) * (yb * yb_t) / (xb * xb * xb);
    const double ux = v[0] - v[2], uy = v[1] - v[3];
    out.acc[0] = 2.0 * (xb_t * v[0] + yb_t * v[1]) + xb_tt * xl + yb_tt * yl;
    out.acc[1] = 2.0 * (ux * ux + uy * uy);
  }
}

ProblemSpec CarAxisProblem() {
  ProblemSpec spec;
  spec.name = "caraxis";
  spec.description =
      "Car axis (IVP Test Set 'caraxis'; docs/problems.md section 4): two wheels of mass "
      "k = Mc eps^2/2 on springs, joined by an axis of length L, the right spring anchored on a "
      "moving road point yb(t) = r sin(omega t), xb = sqrt(L^2 - yb^2). x = (xl, yl, xr, yr), y "
      "likewise; M = k I; rheonomic Phi1 = xb xl + yb yl and Phi2 = (xl-xr)^2 + (yl-yr)^2 - L^2 "
      "(C, d and Cdot*y - ddot by automatic differentiation); the collection's lambda has dlm's "
      "sign. Consistent start p = (0, 1/2, 1, 1/2), pdot = (-1/2, 0, -1/2, 0) (in general xdot = "
      "-r omega/(2L)); interval [0, 3]. Step (measured, rk4): stable up to h = 0.06 (RK4's "
      "limit for the 45 rad/s springs; 0.075 fails); h = 1e-3 gives positions to about 1e-7 and "
      "|P| about 3e-12. References: consistency, self-convergence and bounded constraints.";
  spec.parameters = {{"eps", 1e-2, "mass scale epsilon (k = Mc eps^2/2)"},
                     {"Mc", 10.0, "mass parameter Mc"},
                     {"L", 1.0, "axis length [m]"},
                     {"L0", 0.5, "spring rest length [m]"},
                     {"r", 0.1, "road amplitude [m]"},
                     {"omega", 10.0, "road frequency [rad/s]"},
                     {"g", 1.0, "gravity, along -x2"}};
  spec.make = [](const ParameterValues& v) {
    ProblemInstance p;
    const double L = v.at("L");
    p.mechanical = std::make_unique<CarAxis>(v.at("eps"), v.at("Mc"), L, v.at("L0"), v.at("r"),
                                             v.at("omega"), v.at("g"));
    p.x0 = Vector(4);
    p.x0 << 0.0, 0.5, L, 0.5;
    p.y0 = Vector(4);
    // ẋl = ẋr = −r ω yl / xb(0) makes Φ̇1 = xb ẋl + ẏb yl vanish (−1/2 for the defaults).
    const double vx = -v.at("r") * v.at("omega") * 0.5 / L;
    p.y0 << vx, 0.0, vx, 0.0;
    return p;
  };
  return spec;
}

}  // namespace dlm
