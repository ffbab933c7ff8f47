// SPDX-License-Identifier: BSD-3-Clause
// The N-link planar chain: hand-written constraint derivatives and the registry entry.
#include "problems/chain.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

Chain::Chain(int links, double m, double l, double g)
    : RodNetwork(m, l, g, /*gravity_axis=*/1), links_(links) {
  if (links < 1 || !(m > 0.0) || !(l > 0.0) || !std::isfinite(m) || !std::isfinite(l) ||
      !std::isfinite(g)) {
    std::ostringstream os;
    os << "chain: expected links >= 1, m > 0, l > 0 and a finite g; got links = " << links
       << ", m = " << m << ", l = " << l << ", g = " << g;
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

Vector Chain::StraightStart(double theta0) const {
  Vector x(2 * links_);
  for (int i = 0; i < links_; ++i) {
    x[2 * i] = (i + 1) * l() * std::sin(theta0);
    x[2 * i + 1] = -(i + 1) * l() * std::cos(theta0);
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
