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
TEST(Explore, Order) {
  for (std::string m : {"euler", "heun", "rk4", "merson"}) {
    double pp = 0, pv = 0;
    for (int k = 3; k <= 14; ++k) {
      double h = std::ldexp(1.0, -k);
      auto s = RunSim(m, h, 2.0, V2(1, 0), V2(0, 0), Formulation::kDiscrete);
      double P, V; MaxIn(s, 0, 2, &P, &V);
      std::cout << m << " h=2^-" << k << " P=" << P << " V=" << V << " qP=" << pp / P << " qV=" << pv / V << "\n";
      pp = P; pv = V;
    }
  }
}
TEST(Explore, Long) {
  for (std::string m : {"euler", "heun", "rk4", "merson"}) {
    for (double h : {1e-2, 1e-3, 1e-4}) {
      for (double T : {24.0, 240.0}) {
        if (h < 1e-3 && T > 24) continue;
        for (auto f : {Formulation::kDiscrete, Formulation::kClassical}) {
          auto s = RunSim(m, h, T, V2(1, 0), V2(0, 0), f);
          double P0, V0, P1, V1; MaxIn(s, 0, T / 10, &P0, &V0); MaxIn(s, 0.9 * T, T, &P1, &V1);
          std::cout << m << " h=" << h << " T=" << T << " " << ToString(f) << " early P " << P0 << " V " << V0 << " late P " << P1 << " V " << V1 << " lastx " << "\n";
        }
      }
    }
  }
}
TEST(Explore, Incons) {
  for (std::string m : {"euler", "heun", "rk4", "merson"}) {
    for (int c = 0; c < 2; ++c) {
      Vector x0 = c == 0 ? V2(2, 0) : V2(1, 0.01), y0 = c == 0 ? V2(0, 0) : V2(1, 0.1);
      for (auto f : {Formulation::kDiscrete, Formulation::kClassical}) {
        auto s = RunSim(m, 0.01, 1.0, x0, y0, f);
        std::cout << m << " case " << c << " " << ToString(f) << ":";
        for (int i = 0; i < 8; ++i) std::cout << " (" << s[i].P << "," << s[i].V << ")";
        double P, V; MaxIn(s, 0.5, 1, &P, &V);
        std::cout << " late " << P << " " << V << "\n";
      }
    }
  }
}
}  // namespace
}  // namespace dlm
