#include <cmath>
#include <iostream>
#include <vector>
#include <gtest/gtest.h>
#include "drivers/simulation.h"
#include "problems/pendulum_exact.h"
namespace dlm {
namespace {
struct Sample { double t, P, V; };
std::vector<Sample> RunSim(const std::string& method, double h, double t_end, Vector x0, Vector y0,
                        Formulation f, const std::string& problem = "pendulum") {
  SimulationRequest r;
  r.problem = problem;
  r.x0 = x0; r.y0 = y0;
  r.rhs.formulation = f;
  r.stepping.method = method;
  r.stepping.h = h;
  r.t_end = t_end;
  std::vector<Sample> s;
  RunSummary sum = Simulate(r, [&](const OutputRecord& o) {
    s.push_back({o.t, o.P.cwiseAbs().maxCoeff(), o.V.cwiseAbs().maxCoeff()});
  });
  EXPECT_TRUE(sum.ok()) << sum.message;
  return s;
}
Vector V2(double a, double b) { Vector v(2); v << a, b; return v; }
void MaxIn(const std::vector<Sample>& s, double t0, double t1, double* P, double* V) {
  *P = 0; *V = 0;
  for (auto& x : s) if (x.t >= t0 - 1e-12 && x.t <= t1 + 1e-12) { *P = std::max(*P, x.P); *V = std::max(*V, x.V); }
}

TEST(Explore, Energy) {
  struct C { const char* m; double h, T; };
  for (C c : {C{"euler", 1e-3, 24}, C{"euler", 2.5e-4, 24}, C{"euler", 2.5e-4, 48}, C{"euler", 1e-4, 24}, C{"heun", 1e-2, 240}, C{"heun", 2e-2, 240}, C{"rk4", 1e-2, 240}, C{"merson", 1e-2, 240}}) {
    SimulationRequest r; r.stepping.method = c.m; r.stepping.h = c.h; r.t_end = c.T;
    double emax = 0, P0 = 0, P1 = 0, V0 = 0, V1 = 0;
    Simulate(r, [&](const OutputRecord& o) {
      emax = std::max(emax, std::abs(0.5 * o.y.squaredNorm() + 9.8 * o.x[1]));
      if (o.t <= c.T / 10) { P0 = std::max(P0, std::abs(o.P[0])); V0 = std::max(V0, std::abs(o.V[0])); }
      if (o.t >= 0.9 * c.T) { P1 = std::max(P1, std::abs(o.P[0])); V1 = std::max(V1, std::abs(o.V[0])); }
    });
    std::cout << c.m << " h=" << c.h << " T=" << c.T << " max|dE|=" << emax << " rP=" << P1 / P0 << " rV=" << V1 / V0 << "\n";
  }
}
}  // namespace
}  // namespace dlm
