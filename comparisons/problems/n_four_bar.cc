// SPDX-License-Identifier: BSD-3-Clause
// The N four-bar mechanism (IFToMM A02) and its redundant variant: natural coordinates,
// consistent mass, the exact parallelogram motion and the registry entries.
#include "problems/n_four_bar.h"

#include <algorithm>
#include <boost/math/special_functions/ellint_1.hpp>
#include <boost/math/special_functions/jacobi_elliptic.hpp>
#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

ParallelogramMotion::ParallelogramMotion(int links, double g, double theta0, double theta_dot0) {
  const double n = links;
  w2_ = g * ((n + 1.0) / 2.0 + n) / ((n + 1.0) / 3.0 + n);
  w_ = std::sqrt(w2_);
  const double psi0 = theta0 + M_PI / 2.0;
  // The speed at the bottom ψ = 0: ψ̇² = ψ̇₀² + 2ω₀² (cos ψ − cos ψ₀).
  const double bottom2 = theta_dot0 * theta_dot0 + 2.0 * w2_ * (1.0 - std::cos(psi0));
  rotating_ = bottom2 > 4.0 * w2_;
  sign_ = theta_dot0 < 0.0 ? -1.0 : 1.0;
  if (rotating_) {
    // ψ = 2 am(s Ω t/2 + u₀, k), k = 2ω₀/Ω, am(u₀) = ψ₀/2 (ψ₀ reduced to [−π, π]).
    speed_ = std::sqrt(bottom2);
    k_ = 2.0 * w_ / speed_;
    const double half = std::remainder(psi0, 2.0 * M_PI) / 2.0;
    u0_ = boost::math::ellint_1(k_, half);
  } else {
    // sin(ψ/2) = k sn(ω₀ t + u₀, k), k = sin(ψ_max/2); sn decreasing at u₀ when ψ̇₀ < 0.
    speed_ = w_;
    k_ = std::sqrt(bottom2) / (2.0 * w_);
    const double phi = std::asin(std::sin(psi0 / 2.0) / k_);
    u0_ = boost::math::ellint_1(k_, phi);
    if (sign_ < 0.0) u0_ = 2.0 * boost::math::ellint_1(k_) - u0_;
  }
  K_ = boost::math::ellint_1(k_);
}

void ParallelogramMotion::Angle(double t, double* theta, double* theta_dot) const {
  double cn = 0.0, dn = 0.0;
  if (rotating_) {
    const double u = sign_ * speed_ * t / 2.0 + u0_;
    // am(u) = am(r) + jπ with u = r + 2K j, r ∈ [−K, K) where cn ≥ 0.
    const double j = std::floor((u + K_) / (2.0 * K_));
    const double r = u - 2.0 * K_ * j;
    const double sn = boost::math::jacobi_elliptic(k_, r, &cn, &dn);
    const double psi = 2.0 * (std::atan2(sn, cn) + j * M_PI);
    *theta = psi - M_PI / 2.0;
    // ψ̇ = s Ω dn with dn = √(1 − k² sn²) ≥ √(1 − k²): Boost's dn is off by 1e-4 relative where
    // cn = 0 (u = ±K, the top of a turn; Boost 1.74, k = 0.99), the square root is exact there.
    *theta_dot = sign_ * speed_ * std::sqrt(std::max(0.0, 1.0 - k_ * k_ * sn * sn));
  } else {
    const double sn = boost::math::jacobi_elliptic(k_, w_ * t + u0_, &cn, &dn);
    *theta = 2.0 * std::asin(k_ * sn) - M_PI / 2.0;
    *theta_dot = 2.0 * k_ * w_ * cn;  // ψ̇ = 2 k ω₀ cn (cos(ψ/2) = dn)
  }
}

NFourBar::NFourBar(int links, double g, bool extra, double extra_length)
    : links_(links), g_(g), extra_(extra), extra_length_(extra_length) {
  if (links < 1 || !std::isfinite(g) || !(extra_length > 0.0) || !std::isfinite(extra_length)) {
    std::ostringstream os;
    os << "n-four-bar: expected N >= 1, a finite g and an extra crank length > 0; got N = " << links
       << ", g = " << g << ", length = " << extra_length;
    throw Error(ReturnCode::kIllInput, os.str());
  }
  f_ = Vector::Zero(nq());
  for (int i = 0; i <= links_; ++i) {
    // −m g/2 from the crank and from each coupler at B_i.
    f_[2 * i + 1] = -0.5 * g_ * (1.0 + (i > 0 ? 1.0 : 0.0) + (i < links_ ? 1.0 : 0.0));
  }
}

template <typename Sink>
void NFourBar::ForEachMassEntry(Sink&& sink) const {
  for (int i = 0; i <= links_; ++i) {
    const double diagonal = 1.0 / 3.0 + (i > 0 ? 1.0 / 3.0 : 0.0) + (i < links_ ? 1.0 / 3.0 : 0.0);
    for (int a = 0; a < 2; ++a) {
      if (i > 0) sink(2 * i + a, 2 * i - 2 + a, 1.0 / 6.0);
      sink(2 * i + a, 2 * i + a, diagonal);
      if (i < links_) sink(2 * i + a, 2 * i + 2 + a, 1.0 / 6.0);
    }
  }
}

template <typename Sink>
void NFourBar::ForEachJacobianEntry(ConstVectorRef x, Sink&& sink) const {
  const int n = links_;
  for (int i = 0; i <= n; ++i) {  // cranks: 2 (B_i − A_i)
    sink(i, 2 * i, 2.0 * (x[2 * i] - i));
    sink(i, 2 * i + 1, 2.0 * x[2 * i + 1]);
  }
  for (int i = 0; i < n; ++i) {  // couplers: ±2 (B_{i+1} − B_i)
    const double ex = x[2 * i + 2] - x[2 * i], ey = x[2 * i + 3] - x[2 * i + 1];
    sink(n + 1 + i, 2 * i, -2.0 * ex);
    sink(n + 1 + i, 2 * i + 1, -2.0 * ey);
    sink(n + 1 + i, 2 * i + 2, 2.0 * ex);
    sink(n + 1 + i, 2 * i + 3, 2.0 * ey);
  }
  if (!extra_) return;
  for (int i = 0; i < n; ++i) {  // extra cranks: 2 (m_i − G_i) · ½ at both ends
    const double ex = 0.5 * (x[2 * i] + x[2 * i + 2]) - (i + 0.5);
    const double ey = 0.5 * (x[2 * i + 1] + x[2 * i + 3]);
    for (int end = 0; end < 2; ++end) {
      sink(2 * n + 1 + i, 2 * (i + end), ex);
      sink(2 * n + 1 + i, 2 * (i + end) + 1, ey);
    }
  }
}

void NFourBar::Mass(double, ConstVectorRef, MatrixRef M) const {
  M.setZero();
  ForEachMassEntry([&M](int r, int c, double v) { M(r, c) = v; });
}

void NFourBar::MassPattern(std::vector<std::pair<std::int64_t, std::int64_t>>* entries) const {
  entries->clear();
  ForEachMassEntry([entries](int r, int c, double) { entries->emplace_back(r, c); });
}

void NFourBar::MassValues(double, ConstVectorRef, double* values) const {
  ForEachMassEntry([&values](int, int, double v) { *values++ = v; });
}

void NFourBar::Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const { f = f_; }

void NFourBar::Constraint(double, ConstVectorRef x, VectorRef P) const {
  const int n = links_;
  for (int i = 0; i <= n; ++i) {
    P[i] = (x[2 * i] - i) * (x[2 * i] - i) + x[2 * i + 1] * x[2 * i + 1] - 1.0;
  }
  for (int i = 0; i < n; ++i) {
    const double ex = x[2 * i + 2] - x[2 * i], ey = x[2 * i + 3] - x[2 * i + 1];
    P[n + 1 + i] = ex * ex + ey * ey - 1.0;
  }
  if (!extra_) return;
  for (int i = 0; i < n; ++i) {
    const double ex = 0.5 * (x[2 * i] + x[2 * i + 2]) - (i + 0.5);
    const double ey = 0.5 * (x[2 * i + 1] + x[2 * i + 3]);
    P[2 * n + 1 + i] = ex * ex + ey * ey - extra_length_ * extra_length_;
  }
}

void NFourBar::ConstraintJacobian(double, ConstVectorRef x, MatrixRef C) const {
  C.setZero();
  ForEachJacobianEntry(x, [&C](int r, int c, double v) { C(r, c) = v; });
}

void NFourBar::JacobianPattern(std::vector<std::pair<std::int64_t, std::int64_t>>* entries) const {
  entries->clear();
  ForEachJacobianEntry(Vector::Zero(nq()),
                       [entries](int r, int c, double) { entries->emplace_back(r, c); });
}

void NFourBar::JacobianValues(double, ConstVectorRef x, double* values) const {
  ForEachJacobianEntry(x, [&values](int, int, double v) { *values++ = v; });
}

void NFourBar::AccelerationTerm(double, ConstVectorRef, ConstVectorRef y, VectorRef a) const {
  const int n = links_;
  for (int i = 0; i <= n; ++i) a[i] = 2.0 * (y[2 * i] * y[2 * i] + y[2 * i + 1] * y[2 * i + 1]);
  for (int i = 0; i < n; ++i) {
    const double vx = y[2 * i + 2] - y[2 * i], vy = y[2 * i + 3] - y[2 * i + 1];
    a[n + 1 + i] = 2.0 * (vx * vx + vy * vy);
  }
  if (!extra_) return;
  for (int i = 0; i < n; ++i) {
    const double vx = 0.5 * (y[2 * i] + y[2 * i + 2]), vy = 0.5 * (y[2 * i + 1] + y[2 * i + 3]);
    a[2 * n + 1 + i] = 2.0 * (vx * vx + vy * vy);
  }
}

double NFourBar::Energy(ConstVectorRef x, ConstVectorRef y) const {
  double kinetic = 0.0;
  ForEachMassEntry([&](int r, int c, double v) { kinetic += 0.5 * y[r] * v * y[c]; });
  return kinetic - f_.dot(x);
}

void NFourBar::ParallelogramState(double theta, double theta_dot, VectorRef x, VectorRef y) const {
  for (int i = 0; i <= links_; ++i) {
    x[2 * i] = i + std::cos(theta);
    x[2 * i + 1] = std::sin(theta);
    y[2 * i] = -theta_dot * std::sin(theta);
    y[2 * i + 1] = theta_dot * std::cos(theta);
  }
}

namespace {

// The start of both entries: cranks vertical moving right (θ = π/2, θ̇ = −1), or with flat = 1
// on the ground line moving down (θ = 0, θ̇ = −1).
ProblemInstance MakeFourBar(const ParameterValues& v, bool extra, double length) {
  const double n = v.at("N");
  if (!(n >= 1.0) || n != std::floor(n) || n > 1e7) {
    std::ostringstream os;
    os << "n-four-bar: --param N=" << n << ": expected a whole number of links >= 1";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  const double flat = v.at("flat");
  if (flat != 0.0 && flat != 1.0) {
    throw Error(ReturnCode::kIllInput, "n-four-bar: --param flat must be 0 or 1");
  }
  ProblemInstance p;
  auto model = std::make_unique<NFourBar>(static_cast<int>(n), v.at("g"), extra, length);
  p.x0 = Vector(model->nq());
  p.y0 = Vector(model->nq());
  model->ParallelogramState(flat == 1.0 ? 0.0 : M_PI / 2.0, -1.0, p.x0, p.y0);
  p.mechanical = std::move(model);
  return p;
}

}  // namespace

ProblemSpec NFourBarProblem() {
  ProblemSpec spec;
  spec.name = "n-four-bar";
  spec.description =
      "IFToMM A02, the N four-bar mechanism: ground pivots A_i = (i, 0), i = 0..N, cranks "
      "A_i B_i and couplers B_i B_i+1, uniform rods of 1 kg and 1 m, gravity g in -y. Natural "
      "coordinates x = (B0x, B0y, ..., BNx, BNy), 2N + 1 distance constraints |.|^2 - 1 "
      "(cranks, then couplers), consistent banded mass (m/3 per crank end, (m/6)[2 1; 1 2] per "
      "coupler and axis), gravity as generalised forces; declared sparsity of C and M. Start: "
      "cranks vertical, B_i = (i, 1), velocities (1, 0); flat=1: B_i = (i + 1, 0), velocities "
      "(0, -1), a singular configuration (C has rank N + 1 of 2N + 1): run it with "
      "--rank-deficient least-squares. The configuration is singular whenever the mechanism is "
      "flat. Reference: the exact parallelogram motion theta(t) (I theta'' = -g K cos theta, "
      "I = (N+1)/3 + N, K = (N+1)/2 + N, in Jacobi elliptic functions); the energy "
      "1/2 y'My - f'x is conserved. Accuracy requirement: B0 within 1e-3 at each of 400 outputs "
      "over t in [0, 20] (--t-end 20 --output-every 0.05). Steps (measured, "
      "docs/notes/rank_deficient.md): rk4 --step 0.01 meets it from both starts (2.9e-4 and "
      "1.5e-6; 0.005: 9.1e-6 and 3.3e-8; largest 0.0125 and 0.025); adaptive "
      "ARKODE_DORMAND_PRINCE_7_4_5 with --rtol 1e-7 --atol 1e-7.";
  spec.parameters = {{"N", 40.0, "number of couplers (N + 1 cranks)"},
                     {"flat", 0.0, "1: start at the singular flat configuration"},
                     {"g", 9.81, "gravity [m/s^2], along -y"}};
  spec.make = [](const ParameterValues& v) { return MakeFourBar(v, false, 1.0); };
  return spec;
}

ProblemSpec RedundantFourBarProblem() {
  ProblemSpec spec;
  spec.name = "redundant-four-bar";
  spec.description =
      "The N four-bar (n-four-bar) with a massless extra crank on every coupler, from "
      "G_i = (i + 1/2, 0) to the coupler's midpoint, |(B_i + B_i+1)/2 - G_i|^2 - length^2 = 0: "
      "3N + 1 constraints on 2N + 2 coordinates. For length = 1 the set is redundant and "
      "consistent (C Z C' is singular at every position; run with --rank-deficient "
      "least-squares): the motion and reference are those of n-four-bar. For length != 1 the "
      "extra cranks contradict the parallelogram: the set is inconsistent and the run stops "
      "at t = 0 stating the least-squares residual.";
  spec.parameters = {{"N", 4.0, "number of couplers"},
                     {"flat", 0.0, "1: start at the flat configuration"},
                     {"g", 9.81, "gravity [m/s^2], along -y"},
                     {"length", 1.0, "length of the extra cranks [m]; 1 is consistent"}};
  spec.make = [](const ParameterValues& v) { return MakeFourBar(v, true, v.at("length")); };
  return spec;
}

}  // namespace dlm
