// SPDX-License-Identifier: BSD-3-Clause
// The N-link chain in 3D: hand-written constraint derivatives and the registry entry.
#include "problems/chain3d.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

Chain3d::Chain3d(int links, double m, double l, double g)
    : RodNetwork(m, l, g, /*gravity_axis=*/1), links_(links) {
  if (links < 1 || links > 100000000 || !(m > 0.0) || !(l > 0.0) || !std::isfinite(m) ||
      !std::isfinite(l) || !std::isfinite(g)) {
    std::ostringstream os;
    os << "chain3d: expected 1 <= links <= 1e8, m > 0, l > 0 and a finite g; got links = "
       << links << ", m = " << m << ", l = " << l << ", g = " << g;
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

Vector Chain3d::StraightStart(double theta0) const {
  Vector x(3 * links_);
  for (int i = 0; i < links_; ++i) {
    x[3 * i] = (i + 1) * l() * std::sin(theta0);
    x[3 * i + 1] = -(i + 1) * l() * std::cos(theta0);
    x[3 * i + 2] = 0.0;
  }
  return x;
}

Vector Chain3d::OutOfPlaneVelocity(double vz0) const {
  Vector y = Vector::Zero(3 * links_);
  for (int i = 0; i < links_; ++i) y[3 * i + 2] = vz0 * (i + 1) / links_;
  return y;
}

ProblemSpec Chain3dProblem() {
  ProblemSpec spec;
  spec.name = "chain3d";
  spec.description =
      "N-link chain in 3D (docs/problems.md section 2, variant): N point masses m on massless rods "
      "of length l, the first pinned at the origin, gravity g in -x2, the masses free to leave "
      "the x1-x2 plane. x = (p1x, p1y, p1z, ..., pNx, pNy, pNz), y likewise; constraint i is "
      "the rod into mass i, Pi = |pi - p(i-1)|^2 - l^2 with p0 = 0, hand-written "
      "block-bidiagonal C and Cdot*y = 2|yi - y(i-1)|^2; declares its sparsity (up to 1e6 "
      "links). Start: straight in the x1-x2 plane at angle theta0 from the downward vertical, "
      "with out-of-plane velocities yi = (0, 0, vz0*i/N) (a rigid rotation about the pivot, tip "
      "speed vz0; vz0 = 0: the planar chain's motion, x3 = 0 throughout). Reference: energy "
      "conservation.";
  spec.parameters = {{"links", 10.0, "number of links N (a whole number >= 1)"},
                     {"m", 1.0, "mass of each point [kg]"},
                     {"l", 1.0, "rod length [m]"},
                     {"g", 9.81, "gravity [m/s^2], along -x2"},
                     {"theta0", M_PI / 4,
                      "start angle of the straight chain from the downward vertical [rad]"},
                     {"vz0", 0.0,
                      "out-of-plane start speed of the tip [m/s] (mass i: vz0*i/N along x3)"}};
  spec.make = [](const ParameterValues& v) {
    const double links = v.at("links");
    if (links != std::floor(links) || links < 1.0 || links > 1e6) {
      std::ostringstream os;
      os << "chain3d: parameter 'links' must be a whole number between 1 and 1e6; got "
         << links;
      throw Error(ReturnCode::kIllInput, os.str());
    }
    ProblemInstance p;
    auto chain =
        std::make_unique<Chain3d>(static_cast<int>(links), v.at("m"), v.at("l"), v.at("g"));
    p.x0 = chain->StraightStart(v.at("theta0"));
    p.y0 = chain->OutOfPlaneVelocity(v.at("vz0"));
    p.mechanical = std::move(chain);
    return p;
  };
  return spec;
}

}  // namespace dlm
