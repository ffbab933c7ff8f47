// SPDX-License-Identifier: BSD-3-Clause
// The planar pendulum.
#include "problems/pendulum.h"

#include <cmath>
#include <sstream>
#include <typeinfo>

#include "dlm/error.h"

namespace dlm {

Pendulum::Pendulum(double m, double l, double g)
    : AutoDiffMechanicalSystem(2, 1), m_(m), l_(l), g_(g) {
  if (!(m > 0.0) || !(l > 0.0) || !std::isfinite(g)) {
    std::ostringstream os;
    os << "pendulum: expected m > 0, l > 0 and a finite g; got m = " << m << ", l = " << l
       << ", g = " << g;
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

void Pendulum::Mass(double, ConstVectorRef, MatrixRef M) const {
  M.setIdentity();
  M *= m_;
}

void Pendulum::Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const {
  f << 0.0, -m_ * g_;
}

void Pendulum::Evaluate(double t, ConstVectorRef x, ConstVectorRef y,
                        const EvaluationOutputs& out) const {
  // A class derived from Pendulum may override any member (a test's failing Jacobian, say):
  // it gets MechanicalSystem's per-quantity default, which calls them; this pass is Pendulum's.
  if (typeid(*this) != typeid(Pendulum)) {
    MechanicalSystem::Evaluate(t, x, y, out);
    return;
  }
  // M and B + F through the members: nothing to share with the constraint terms.
  if (out.M) Mass(t, x, Eigen::Map<Eigen::Matrix2d>(out.M));
  if (out.f) Forces(t, x, y, Eigen::Map<Eigen::Vector2d>(out.f));
  if (out.P) out.P[0] = x[0] * x[0] + x[1] * x[1] - l_ * l_;
  if (out.C) {
    const int ld = out.ld_C > 0 ? out.ld_C : 1;
    out.C[0] = 2.0 * x[0];
    out.C[ld] = 2.0 * x[1];
  }
  if (out.d) out.d[0] = 0.0;
  if (out.acc) out.acc[0] = 2.0 * (y[0] * y[0] + y[1] * y[1]);
}

bool Pendulum::IsRheonomic() const { return typeid(*this) != typeid(Pendulum); }

bool Pendulum::HasTangents() const { return typeid(*this) == typeid(Pendulum); }

void Pendulum::EvaluateTangents(double t, ConstVectorRef x, ConstVectorRef y,
                                const TangentOutputs& out) const {
  if (!HasTangents()) {
    MechanicalSystem::EvaluateTangents(t, x, y, out);
    return;
  }
  using Map2 = Eigen::Map<Eigen::Matrix2d>;
  if (out.K) Map2(out.K).setZero();  // M = m I and f = (0, −m g) are constant
  if (out.f_y) Map2(out.f_y).setZero();
  if (out.H) Map2(out.H) = 2.0 * out.w[0] * Eigen::Matrix2d::Identity();
  if (out.G) out.G[0] = 2.0 * y[0], out.G[1] = 2.0 * y[1];
}

ProblemSpec PendulumProblem() {
  ProblemSpec spec;
  spec.name = "pendulum";
  spec.description =
      "Planar pendulum (ten Dam 1991, docs/problems.md §1): mass m on a massless rod of length "
      "l pinned at the origin, gravity g in -x2. x = (x1, x2), y = (y1, y2), one constraint "
      "P = x1^2 + x2^2 - l^2. Start x = (l, 0), y = (0, 0) unless --x0/--y0 say otherwise. "
      "Reference: the exact libration theta(t) = 2 asin(k sn(w0 t + u0 | k^2)) (Boost.Math).";
  spec.parameters = {{"m", 1.0, "mass [kg]"},
                     {"l", 1.0, "rod length [m]"},
                     {"g", 9.8, "gravity [m/s^2], acting along -x2"}};
  spec.make = [](const ParameterValues& v) {
    ProblemInstance p;
    const double l = v.at("l");
    p.mechanical = std::make_unique<Pendulum>(v.at("m"), l, v.at("g"));
    p.x0 = Vector::Zero(2);
    p.x0[0] = l;
    p.y0 = Vector::Zero(2);
    return p;
  };
  return spec;
}

}  // namespace dlm
