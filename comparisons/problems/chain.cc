// The N-link planar chain: hand-written constraint derivatives and the registry entry.
#include "problems/chain.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

Chain::Chain(int links, double m, double l, double g) : links_(links), m_(m), l_(l), g_(g) {
  if (links < 1 || !(m > 0.0) || !(l > 0.0) || !std::isfinite(m) || !std::isfinite(l) ||
      !std::isfinite(g)) {
    std::ostringstream os;
    os << "chain: expected links >= 1, m > 0, l > 0 and a finite g; got links = " << links
       << ", m = " << m << ", l = " << l << ", g = " << g;
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

void Chain::Mass(double, ConstVectorRef, MatrixRef M) const {
  M.setIdentity();
  M *= m_;
}

void Chain::JacobianPattern(std::vector<std::pair<std::int64_t, std::int64_t>>* entries) const {
  entries->clear();
  entries->reserve(4 * links_);
  ForEachJacobianEntry(Vector::Zero(2 * links_),
                       [&](int row, int col, double) { entries->emplace_back(row, col); });
}

void Chain::JacobianValues(double, ConstVectorRef x, double* values) const {
  ForEachJacobianEntry(x, [&](int, int, double value) { *values++ = value; });
}

void Chain::MassBlocks(double, ConstVectorRef, double* blocks) const {
  std::fill(blocks, blocks + 2 * links_, m_);
}

void Chain::Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const {
  for (int i = 0; i < links_; ++i) {
    f[2 * i] = 0.0;
    f[2 * i + 1] = -m_ * g_;
  }
}

void Chain::Constraint(double, ConstVectorRef x, VectorRef P) const {
  for (int i = 0; i < links_; ++i) {
    const double ex = x[2 * i] - (i > 0 ? x[2 * i - 2] : 0.0);
    const double ey = x[2 * i + 1] - (i > 0 ? x[2 * i - 1] : 0.0);
    P[i] = ex * ex + ey * ey - l_ * l_;
  }
}

void Chain::ConstraintJacobian(double, ConstVectorRef x, MatrixRef C) const {
  C.setZero();
  ForEachJacobianEntry(x, [&C](int row, int col, double value) { C(row, col) = value; });
}

void Chain::AccelerationTerm(double, ConstVectorRef, ConstVectorRef y, VectorRef a) const {
  for (int i = 0; i < links_; ++i) {
    const double wx = y[2 * i] - (i > 0 ? y[2 * i - 2] : 0.0);
    const double wy = y[2 * i + 1] - (i > 0 ? y[2 * i - 1] : 0.0);
    a[i] = 2.0 * (wx * wx + wy * wy);
  }
}

double Chain::Energy(ConstVectorRef x, ConstVectorRef y) const {
  double height = 0.0;
  for (int i = 0; i < links_; ++i) height += x[2 * i + 1];
  return 0.5 * m_ * y.squaredNorm() + m_ * g_ * height;
}

Vector Chain::StraightStart(double theta0) const {
  Vector x(2 * links_);
  for (int i = 0; i < links_; ++i) {
    x[2 * i] = (i + 1) * l_ * std::sin(theta0);
    x[2 * i + 1] = -(i + 1) * l_ * std::cos(theta0);
  }
  return x;
}

ProblemSpec ChainProblem() {
  ProblemSpec spec;
  spec.name = "chain";
  spec.description =
      "N-link planar chain (docs/problems.md §2): N point masses m on massless rods of length "
      "l, the first pinned at the origin, gravity g in -x2. x = (p1x, p1y, ..., pNx, pNy), y "
      "likewise; constraint i is the rod into mass i, Pi = |pi - p(i-1)|^2 - l^2 with p0 = 0, "
      "hand-written block-bidiagonal C and Cdot*y = 2|yi - y(i-1)|^2. Start: straight at angle "
      "theta0 from the downward vertical, at rest. Step: rk4 with h = 1e-3 for N = 10 (energy "
      "error 6e-10 on [0, 2]; h = 2e-2 still runs, with errors near 1e-5). "
      "References: energy conservation; for small N the absolute-angle (minimal coordinate) "
      "formulation.";
  spec.parameters = {{"links", 10.0, "number of links N (a whole number >= 1)"},
                     {"m", 1.0, "mass of each point [kg]"},
                     {"l", 1.0, "rod length [m]"},
                     {"g", 9.81, "gravity [m/s^2], along -x2"},
                     {"theta0", M_PI / 4,
                      "start angle of the straight chain from the downward "
                      "vertical [rad]"}};
  spec.make = [](const ParameterValues& v) {
    const double links = v.at("links");
    if (links != std::floor(links) || links < 1.0 || links > 1e6) {
      std::ostringstream os;
      os << "chain: parameter 'links' must be a whole number between 1 and 1e6; got " << links;
      throw Error(ReturnCode::kIllInput, os.str());
    }
    ProblemInstance p;
    auto chain = std::make_unique<Chain>(static_cast<int>(links), v.at("m"), v.at("l"), v.at("g"));
    p.x0 = chain->StraightStart(v.at("theta0"));
    p.y0 = Vector::Zero(p.x0.size());
    p.mechanical = std::move(chain);
    return p;
  };
  return spec;
}

}  // namespace dlm
