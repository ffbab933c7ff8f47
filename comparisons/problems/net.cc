// SPDX-License-Identifier: BSD-3-Clause
// The net held at one corner: hand-written constraint derivatives and the registry entry.
#include "problems/net.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

Net::Net(int K, double m, double l, double g) : RodNetwork(m, l, g, /*gravity_axis=*/2), K_(K) {
  if (K < 2 || K > 10000 || !(m > 0.0) || !(l > 0.0) || !std::isfinite(m) || !std::isfinite(l) ||
      !std::isfinite(g)) {
    std::ostringstream os;
    os << "net: expected 2 <= K <= 10000, m > 0, l > 0 and a finite g; got K = " << K
       << ", m = " << m << ", l = " << l << ", g = " << g;
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

Vector Net::FlatStart() const {
  Vector x(nq());
  for (int i = 0; i < K_; ++i) {
    for (int j = 0; j < K_; ++j) {
      const int s = i * K_ + j - 1;
      if (s < 0) continue;
      x[3 * s] = j * l();
      x[3 * s + 1] = i * l();
      x[3 * s + 2] = 0.0;
    }
  }
  return x;
}

ProblemSpec NetProblem() {
  ProblemSpec spec;
  spec.name = "net";
  spec.description =
      "Net held at one corner (docs/problems.md section 2, variant): a KxK grid of point masses m "
      "in 3D, spacing l, joined by rods of length l along the grid lines, flat in x3 = 0 at "
      "rest; grid point (0,0) is fixed at the origin and left out of the state; gravity g in "
      "-x3. x: the K^2-1 free points (i,j) row by row (grid index i*K+j, skipping (0,0)), 3 "
      "coordinates each, point (i,j) at rest at (j*l, i*l, 0); y likewise. Constraints "
      "(2K(K-1)): first the rods along rows ((i,j)-(i,j+1)), then those along columns "
      "((i,j)-(i+1,j)), P = |pb - pa|^2 - l^2 with the fixed corner's position 0; hand-written "
      "C and Cdot*y = 2|yb - ya|^2; declares its sparsity (K = 224: 1e5 constraints). Start: "
      "flat, at rest. Reference: energy conservation.";
  spec.parameters = {{"K", 10.0, "grid points per side (a whole number >= 2)"},
                     {"m", 1.0, "mass of each point [kg]"},
                     {"l", 1.0, "grid spacing = rod length [m]"},
                     {"g", 9.81, "gravity [m/s^2], along -x3"}};
  spec.make = [](const ParameterValues& v) {
    const double K = v.at("K");
    if (K != std::floor(K) || K < 2.0 || K > 1000.0) {
      std::ostringstream os;
      os << "net: parameter 'K' must be a whole number between 2 and 1000; got " << K;
      throw Error(ReturnCode::kIllInput, os.str());
    }
    ProblemInstance p;
    auto net = std::make_unique<Net>(static_cast<int>(K), v.at("m"), v.at("l"), v.at("g"));
    p.x0 = net->FlatStart();
    p.y0 = Vector::Zero(p.x0.size());
    p.mechanical = std::move(net);
    return p;
  };
  return spec;
}

}  // namespace dlm
