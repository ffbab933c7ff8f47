// SPDX-License-Identifier: BSD-3-Clause
// The promises of docs/method.md §4 on the other problem classes, each against its closed-form
// solution: a first-order system (circle-flow), a rheonomic constraint (rotating-wire), a
// nonholonomic one (knife-edge), and a two-constraint system (double-pendulum, energy).
// Expected orders are stated per test; every test prints what it measured.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "drivers/simulation.h"
#include "problems/circle_flow.h"
#include "problems/double_pendulum.h"
#include "problems/knife_edge.h"
#include "problems/rotating_wire.h"

namespace dlm {
namespace {

struct Measured {
  double max_P = 0.0;      // max |P| over the outputs
  double max_V = 0.0;      // max |V| over the outputs
  double max_error = 0.0;  // max |state − exact| over the outputs
  double last_P = 0.0, last_V = 0.0;
  bool ok = false;
};

using ExactFn = std::function<Vector(double t)>;

Measured Measure(const std::string& problem, const std::string& method, double h, double t_end,
             const ExactFn& exact, Formulation f = Formulation::kDiscrete,
             std::optional<Vector> x0 = std::nullopt, std::optional<Vector> y0 = std::nullopt) {
  SimulationRequest r;
  r.problem = problem;
  r.stepping.method = method;
  r.stepping.h = h;
  r.t_end = t_end;
  r.multipliers.formulation = f;
  r.x0 = x0;
  r.y0 = y0;
  Measured m;
  const RunSummary s = Simulate(r, [&](const OutputRecord& rec) {
    const double P = rec.P.size() ? rec.P.cwiseAbs().maxCoeff() : 0.0;
    const double V = rec.V.size() ? rec.V.cwiseAbs().maxCoeff() : 0.0;
    m.max_P = std::max(m.max_P, P);
    m.max_V = std::max(m.max_V, V);
    m.last_P = P;
    m.last_V = V;
    if (exact) {
      Vector state(rec.x.size() + rec.y.size());
      state << rec.x, rec.y;
      m.max_error = std::max(m.max_error, (state - exact(rec.t)).cwiseAbs().maxCoeff());
    }
  });
  m.ok = s.ok();
  EXPECT_TRUE(s.ok()) << s.message;
  return m;
}

Vector CircleExact(double t) {
  const double w = CircleFlow(2.0, 0.7, 0.4).RotationRate(true);
  return (Vector(2) << std::cos(w * t), std::sin(w * t)).finished();
}

Vector WireExact(double t) {
  Vector x(2), y(2), s(4);
  RotatingWire(1.0, 1.0).Exact(1.0, 0.0, t, x, y);
  s << x, y;
  return s;
}

Vector KnifeExact(double t) {
  Vector x(3), y(3), s(6);
  KnifeEdge(1.0, 1.0, 9.81, 0.3).Exact(1.0, t, x, y);
  s << x, y;
  return s;
}

struct ClassCase {
  const char* problem;
  ExactFn exact;
  double t_end;
  const char* residual;  // "P" or "V": the residual the problem has
};

void PrintTo(const ClassCase& c, std::ostream* os) { *os << c.problem; }

class ProblemClasses : public ::testing::TestWithParam<ClassCase> {};

// Global error of rk4 and merson (order 4): halving h divides the error by about 16.
TEST_P(ProblemClasses, MotionConvergesAtOrderFourToTheClosedForm) {
  const ClassCase& c = GetParam();
  for (const char* method : {"rk4", "merson"}) {
    const double e1 = Measure(c.problem, method, 1.0 / 32, c.t_end, c.exact).max_error;
    const double e2 = Measure(c.problem, method, 1.0 / 64, c.t_end, c.exact).max_error;
    std::cout << c.problem << ", " << method << ": error " << e1 << " -> " << e2
              << ", quotient " << e1 / e2 << " (order 4: 16)\n";
    EXPECT_GT(e1 / e2, 0.7 * 16) << method;
    EXPECT_LT(e1 / e2, 1.4 * 16) << method;
  }
}

// Constraint residual of merson (order 4): max over the run falls by at least ≈ 2^5 per halving.
TEST_P(ProblemClasses, ResidualConvergesAtOrderFivePerStep) {
  const ClassCase& c = GetParam();
  auto residual = [&](double h) {
    const Measured m = Measure(c.problem, "merson", h, c.t_end, nullptr);
    return std::string(c.residual) == "P" ? m.max_P : m.max_V;
  };
  const double r1 = residual(1.0 / 16), r2 = residual(1.0 / 32);
  std::cout << c.problem << ": max |" << c.residual << "| " << r1 << " -> " << r2
            << ", quotient " << r1 / r2 << " (order 4 predicts >= 32)\n";
  EXPECT_GT(r1 / r2, 0.8 * 32);
}

INSTANTIATE_TEST_SUITE_P(
    Classes, ProblemClasses,
    ::testing::Values(ClassCase{"circle-flow", CircleExact, 3.0, "P"},
                      ClassCase{"rotating-wire", WireExact, 2.0, "P"},
                      ClassCase{"knife-edge", KnifeExact, 3.0, "V"}),
    [](const ::testing::TestParamInfo<ClassCase>& param_info) {
      std::string name = param_info.param.problem;
      for (char& ch : name) ch = ch == '-' ? '_' : ch;
      return name;
    });

// First-order class: no accumulation over 60 periods; the classical multiplier (Ṗ = 0) drifts.
TEST(FirstOrderClass, NoAccumulationWhileTheClassicalMultiplierDrifts) {
  const Measured early = Measure("circle-flow", "rk4", 0.01, 10.0, nullptr);
  const Measured whole = Measure("circle-flow", "rk4", 0.01, 160.0, nullptr);
  const Measured classical =
      Measure("circle-flow", "rk4", 0.01, 160.0, nullptr, Formulation::kClassical);
  std::cout << "circle-flow rk4 h=0.01: max |P| to t=10 " << early.max_P << ", to t=160 "
            << whole.max_P << "; classical to t=160 " << classical.max_P << "\n";
  EXPECT_LE(whole.max_P, 1.5 * early.max_P);
  EXPECT_GT(classical.max_P, 10.0 * whole.max_P);
}

// Robust start: off the manifold, pulled back within a few steps (to the consistent level).
TEST(ProblemClassesRobustStart, InconsistentStartsArePulledBack) {
  const struct {
    const char* problem;
    Vector x0, y0;
    const char* residual;
  } cases[] = {
      {"circle-flow", (Vector(2) << 1.5, 0.3).finished(), Vector(0), "P"},
      {"rotating-wire", (Vector(2) << 1.0, 0.3).finished(), (Vector(2) << 0.2, 0.4).finished(),
       "P"},
      {"knife-edge", Vector::Zero(3), (Vector(3) << 0.0, 0.5, 1.0).finished(), "V"},
  };
  for (const auto& c : cases) {
    const Measured consistent = Measure(c.problem, "merson", 0.01, 0.5, nullptr);
    const Measured after3 = Measure(c.problem, "merson", 0.01, 0.03, nullptr, Formulation::kDiscrete,
                                c.x0, c.y0.size() ? std::optional<Vector>(c.y0) : std::nullopt);
    const bool is_P = std::string(c.residual) == "P";
    const double level = is_P ? consistent.max_P : consistent.max_V;
    const double got = is_P ? after3.last_P : after3.last_V;
    std::cout << c.problem << ": start residual " << (is_P ? after3.max_P : after3.max_V)
              << ", after 3 steps " << got << ", consistent level " << level << "\n";
    EXPECT_LT(got, 10.0 * level + 1e-13) << c.problem;
  }
}

// Double pendulum: the exact motion conserves energy; the energy error falls at order 4.
TEST(DoublePendulumEnergy, EnergyErrorConvergesAtOrderFourAndConstraintsStayBounded) {
  const DoublePendulum dp(1.0, 1.0, 1.0, 1.0, 9.81);
  auto energy_error = [&](double h, double* max_P) {
    SimulationRequest r;
    r.problem = "double-pendulum";
    r.stepping.method = "rk4";
    r.stepping.h = h;
    r.t_end = 2.0;
    double e0 = 0.0, worst = 0.0;
    bool first = true;
    *max_P = 0.0;
    const RunSummary s = Simulate(r, [&](const OutputRecord& rec) {
      const double e = dp.Energy(rec.x, rec.y);
      if (first) e0 = e, first = false;
      worst = std::max(worst, std::abs(e - e0));
      *max_P = std::max(*max_P, rec.P.cwiseAbs().maxCoeff());
    });
    EXPECT_TRUE(s.ok()) << s.message;
    return worst;
  };
  double P1 = 0, P2 = 0;
  const double e1 = energy_error(1.0 / 256, &P1), e2 = energy_error(1.0 / 512, &P2);
  std::cout << "double pendulum rk4: energy error " << e1 << " -> " << e2 << ", quotient "
            << e1 / e2 << " (order 4: 16); max |P| " << P1 << " -> " << P2 << "\n";
  EXPECT_GT(e1 / e2, 0.6 * 16);
  EXPECT_LT(P2, P1);
  EXPECT_LT(P1, 1e-8);
}

}  // namespace
}  // namespace dlm
