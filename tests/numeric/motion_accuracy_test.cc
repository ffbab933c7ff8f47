#include <cmath>
#include <iostream>
#include <vector>
#include <gtest/gtest.h>
#include "drivers/simulation.h"
#include "problems/pendulum_exact.h"
#include "problems/inclined_line.h"
namespace dlm {
namespace {
Vector V2(double a, double b) { Vector v(2); v << a, b; return v; }
TEST(Explore, Motion) {
  for (int c = 0; c < 2; ++c) {
    Vector x0 = c == 0 ? V2(1, 0) : V2(0, -1), y0 = c == 0 ? V2(0, 0) : V2(4, 0);
    PendulumExact ex(9.8, 1.0, x0, y0);
    for (std::string m : {"euler", "heun", "rk4", "merson"}) {
      double pe = 0, pe2 = 0, pey = 0;
      for (int k = 3; k <= 14; ++k) {
        double h = std::ldexp(1.0, -k);
        SimulationRequest r; r.x0 = x0; r.y0 = y0; r.stepping.method = m; r.stepping.h = h; r.t_end = 2.0;
        double e = 0, ey = 0, eend = 0;
        Simulate(r, [&](const OutputRecord& o) {
          auto s = ex.At(o.t);
          e = std::max(e, (o.x - s.x).cwiseAbs().maxCoeff());
          ey = std::max(ey, (o.y - s.y).cwiseAbs().maxCoeff());
          if (o.t == 2.0) eend = (o.x - s.x).cwiseAbs().maxCoeff();
        });
        std::cout << "case " << c << " " << m << " h=2^-" << k << " ex=" << e << " ey=" << ey << " q=" << pe / e << " qy=" << pey / ey << " qend=" << pe2 / eend << "\n";
        pe = e; pey = ey; pe2 = eend;
      }
    }
  }
}
TEST(Explore, Linear) {
  const double a = 0.5;
  Vector u = V2(std::cos(a), std::sin(a)), n = V2(-std::sin(a), std::cos(a));
  for (std::string m : {"euler", "heun", "rk4", "merson", "ARKODE_DORMAND_PRINCE_7_4_5", "ARKODE_BOGACKI_SHAMPINE_4_2_3", "ARKODE_VERNER_8_5_6"}) {
    SimulationRequest r; r.problem = "inclined-line"; r.x0 = Vector(u + 0.3 * n); r.y0 = Vector(0.7 * u - 0.4 * n);
    r.stepping.method = m; r.stepping.h = 0.01; r.t_end = 0.05;
    std::cout << m << ":";
    Simulate(r, [&](const OutputRecord& o) { std::cout << " (" << o.P[0] << "," << o.V[0] << ")"; });
    std::cout << "\n";
    // consistent, exact
    InclinedLine il(1.0, 9.8, a);
    r.x0 = Vector(1.5 * u); r.y0 = Vector(0.7 * u); r.t_end = 2.0;
    double e = 0;
    Simulate(r, [&](const OutputRecord& o) { Vector x(2), y(2); il.Exact(1.5, 0.7, o.t, x, y);
      e = std::max({e, (o.x - x).cwiseAbs().maxCoeff(), (o.y - y).cwiseAbs().maxCoeff()}); });
    std::cout << "  exact err " << e << "\n";
  }
}
}  // namespace
}  // namespace dlm
