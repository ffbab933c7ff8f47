// SPDX-License-Identifier: BSD-3-Clause
// The promises of the discrete Lagrange multiplier (docs/method.md §4), measured on the planar
// pendulum of the paper (m = 1, l = 1, g = 9.8; docs/problems.md §1) with each of dlm's fixed-step
// methods euler (order k = 1), heun (2), rk4 (4) and merson (4), and on the inclined line (a
// linear constraint) with every explicit method dlm offers:
//   1. no accumulation: the constraint violation of a long run does not grow, while the classical
//      formulation's does on the same run;
//   2. order: from a consistent start, max |P| and max |C y − d| over [0, 2] fall by at least
//      about 2^(k+1) when h is halved;
//   3. robust start: inconsistent start values are pulled onto the manifold within a few steps,
//      each step shrinking the violation by a fixed factor; the classical formulation keeps them;
//   4. a linear constraint is met to round-off after one step, FSAL tables included.
// Every test prints what it measured; the thresholds are the promises, not recorded results.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "dlm/internal/butcher_tables.h"
#include "dlm/formulation.h"
#include "drivers/simulation.h"
#include "support/violation_peak.h"

namespace dlm {
namespace {

constexpr double kMass = 1.0;
constexpr double kLength = 1.0;
constexpr double kGravity = 9.8;

Vector Vec2(double a, double b) {
  Vector v(2);
  v << a, b;
  return v;
}

// One simulation: the problem, its start, the formulation and the fixed-step method.
struct RunSpec {
  std::string problem = "pendulum";
  ParameterValues parameters = {{"m", kMass}, {"l", kLength}, {"g", kGravity}};
  std::string method;
  double h = 0.01;
  double t_end = 1.0;
  Vector x0 = Vec2(1.0, 0.0);
  Vector y0 = Vec2(0.0, 0.0);
  Formulation formulation = Formulation::kDiscrete;
};

// What a run did at each step end (index n = step number, 0 = the start): ‖P‖∞, ‖C y − d‖∞ and
// the mechanical energy ½ m |y|² + m g x₂ (both problems here have M = m I and gravity in −x₂).
struct History {
  std::vector<double> t, P, V, energy;
};

History Simulated(const RunSpec& spec) {
  SimulationRequest request;
  request.problem = spec.problem;
  request.parameters = spec.parameters;
  request.x0 = spec.x0;
  request.y0 = spec.y0;
  request.multipliers.formulation = spec.formulation;
  request.stepping.method = spec.method;
  request.stepping.h = spec.h;
  request.t_end = spec.t_end;
  request.output_every = 0.0;  // every step
  History history;
  const RunSummary summary = Simulate(request, [&](const OutputRecord& r) {
    history.t.push_back(r.t);
    history.P.push_back(r.P.cwiseAbs().maxCoeff());
    history.V.push_back(r.V.cwiseAbs().maxCoeff());
    history.energy.push_back(0.5 * kMass * r.y.squaredNorm() + kMass * kGravity * r.x[1]);
  });
  EXPECT_TRUE(summary.ok()) << spec.method << ": " << summary.message;
  return history;
}

using testing::Peak;

// Largest ‖P‖∞ and ‖C y − d‖∞ at step ends with t in [t_from, t_to].
Peak MaxOver(const History& h, double t_from, double t_to) {
  return testing::MaxOver(
      h.t.size(), [&](size_t n) { return h.t[n]; }, [&](size_t n) { return h.P[n]; },
      [&](size_t n) { return h.V[n]; }, t_from, t_to, 1e-9 * std::max(1.0, std::abs(t_to)));
}

Peak MaxViolation(const std::string& method, double h, double t_end, const Vector& x0,
                  const Vector& y0, Formulation formulation) {
  RunSpec spec;
  spec.method = method;
  spec.h = h;
  spec.t_end = t_end;
  spec.x0 = x0;
  spec.y0 = y0;
  spec.formulation = formulation;
  return MaxOver(Simulated(spec), 0.0, t_end);
}

// A fixed-step method with its order and the step sizes at which its promises are tested, each
// found by experiment to lie in the method's asymptotic regime.
struct MethodCase {
  const char* method;
  int order;  // k
  // Order test: h = 2^-coarse, …, 2^-fine. Coarser steps are pre-asymptotic (euler: at
  // h = 1/8 the swing is not resolved at all); finer ones reach round-off (rk4/merson: |P| is
  // 1e-14 at h = 2^-10).
  int coarse;
  int fine;
  // Long run. rk4, merson and heun: 100 periods (period 2.369 s) at h = 1/100. Forward Euler's
  // energy grows by a factor ~(1 + h² ω²) per step, so at h = 1/100 it swings over the top and
  // blows up after ~12 s, at h = 1/1000 after ~100 s; at h = 1e-4 and ~10 periods its energy
  // error stays near 3 % of m g l. heun's is ~2 % over its 100 periods, rk4's and merson's
  // ~1e-6. The test asserts 5 % as the condition for the run to be meaningful.
  double long_h;
  double long_t_end;
};

// Names the case in test listings (instead of a byte dump).
void PrintTo(const MethodCase& c, std::ostream* os) { *os << c.method; }

std::string CaseName(const ::testing::TestParamInfo<MethodCase>& info) { return info.param.method; }

std::string MethodName(const ::testing::TestParamInfo<std::string>& info) { return info.param; }

class ConstraintPromisesTest : public ::testing::TestWithParam<MethodCase> {};

// Promise 1: bounded, no accumulation. Early = first tenth of the run, late = last tenth.
TEST_P(ConstraintPromisesTest, ViolationDoesNotAccumulateOverLongRun) {
  const MethodCase& c = GetParam();
  RunSpec spec;
  spec.method = c.method;
  spec.h = c.long_h;
  spec.t_end = c.long_t_end;
  const History discrete = Simulated(spec);
  spec.formulation = Formulation::kClassical;
  const History classical = Simulated(spec);

  const double t_early = 0.1 * c.long_t_end, t_late = 0.9 * c.long_t_end;
  const Peak d_early = MaxOver(discrete, 0.0, t_early);
  const Peak d_late = MaxOver(discrete, t_late, c.long_t_end);
  const Peak a_early = MaxOver(classical, 0.0, t_early);
  const Peak a_late = MaxOver(classical, t_late, c.long_t_end);
  double energy_error = 0.0;
  for (double e : discrete.energy) {
    energy_error = std::max(energy_error, std::abs(e - discrete.energy.front()));
  }
  std::cout << c.method << " h=" << c.long_h << " t_end=" << c.long_t_end
            << "  discrete: early max|P|=" << d_early.P << " |V|=" << d_early.V
            << ", late max|P|=" << d_late.P << " |V|=" << d_late.V << ", growth P "
            << d_late.P / d_early.P << " V " << d_late.V / d_early.V
            << ", max|E-E0|/(mgl)=" << energy_error / (kMass * kGravity * kLength)
            << "\n  classical: early max|P|=" << a_early.P << ", late max|P|=" << a_late.P
            << ", growth " << a_late.P / a_early.P << ", late/discrete late " << a_late.P / d_late.P
            << "\n";

  ASSERT_EQ(discrete.t.size(), classical.t.size());
  EXPECT_LE(energy_error, 0.05 * kMass * kGravity * kLength) << "run not meaningful";
  EXPECT_LE(d_late.P, 2.0 * d_early.P);
  EXPECT_LE(d_late.V, 2.0 * d_early.V);
  // The baseline really drifts (in P; its V need not grow much: merson's rises by 1.4x).
  EXPECT_GE(a_late.P, 5.0 * a_early.P);
  EXPECT_GE(a_late.P, 100.0 * d_late.P);
}

// Promise 2: order k+1 of the violation per step, from the consistent start (1, 0) at rest.
TEST_P(ConstraintPromisesTest, ViolationHasOrderKPlusOne) {
  const MethodCase& c = GetParam();
  const double expected = std::ldexp(1.0, c.order + 1);
  const double threshold = 0.8 * expected;
  std::cout << c.method << ": expected order k+1 = " << c.order + 1 << ", quotient >= " << threshold
            << " (0.8 * 2^(k+1)); max over t in [0, 2]\n";
  Peak previous;
  for (int e = c.coarse; e <= c.fine; ++e) {
    const double h = std::ldexp(1.0, -e);
    const Peak peak =
        MaxViolation(c.method, h, 2.0, Vec2(1.0, 0.0), Vec2(0.0, 0.0), Formulation::kDiscrete);
    std::cout << "  h=2^-" << e << "  max|P|=" << peak.P << "  max|V|=" << peak.V;
    if (e > c.coarse) {
      const double qP = previous.P / peak.P, qV = previous.V / peak.V;
      std::cout << "  quotient P " << qP << "  V " << qV;
      EXPECT_GE(qP, threshold) << "P at h = 2^-" << e;
      EXPECT_GE(qV, threshold) << "V at h = 2^-" << e;
    }
    std::cout << "\n";
    previous = peak;
  }
}

// Promise 3: the paper's inconsistent starts (b) x = (2, 0), y = 0 and (c) x = (1, 0.01),
// y = (1, 0.1), at h = 1/100 on [0, 1]. The "consistent level" is max |P| (|V|) of the run from
// the consistent start (1, 0) at rest with the same method and h.
TEST_P(ConstraintPromisesTest, InconsistentStartIsPulledBack) {
  const MethodCase& c = GetParam();
  const double h = 0.01, t_end = 1.0;
  const int kSettleSteps = 3;
  const double kMaxRatio = 0.5;  // per-step shrink factor while far off the manifold
  const Peak level =
      MaxViolation(c.method, h, t_end, Vec2(1.0, 0.0), Vec2(0.0, 0.0), Formulation::kDiscrete);
  std::cout << c.method << " h=" << h << ": consistent level max|P|=" << level.P
            << " max|V|=" << level.V << "\n";

  struct Start {
    const char* name;
    Vector x0, y0;
  };
  for (const Start& start : {Start{"(b)", Vec2(2.0, 0.0), Vec2(0.0, 0.0)},
                             Start{"(c)", Vec2(1.0, 0.01), Vec2(1.0, 0.1)}}) {
    SCOPED_TRACE(start.name);
    RunSpec spec;
    spec.method = c.method;
    spec.h = h;
    spec.t_end = t_end;
    spec.x0 = start.x0;
    spec.y0 = start.y0;
    const History discrete = Simulated(spec);
    spec.formulation = Formulation::kClassical;
    const History classical = Simulated(spec);
    ASSERT_GT(discrete.t.size(), static_cast<size_t>(kSettleSteps));

    // Per-step decay while the violation is more than ten times the consistent level.
    auto check_decay = [&](const std::vector<double>& v, double lvl, const char* what) {
      int checked = 0;
      std::cout << "  " << start.name << " " << what << " per-step ratios:";
      for (size_t n = 0; n + 1 < v.size() && v[n] > 10.0 * lvl; ++n, ++checked) {
        const double ratio = v[n + 1] / v[n];
        std::cout << " " << ratio;
        EXPECT_LE(ratio, kMaxRatio) << what << " step " << n + 1;
      }
      std::cout << (checked == 0 ? " (start within 10x level)" : "") << "\n";
      return checked;
    };
    const int checked =
        check_decay(discrete.P, level.P, "|P|") + check_decay(discrete.V, level.V, "|V|");
    EXPECT_GT(checked, 0) << "the start is not inconsistent beyond 10x the consistent level";

    // After three steps on the manifold (within 10x the consistent level), and staying there.
    const Peak settled = MaxOver(discrete, discrete.t[kSettleSteps], t_end);
    std::cout << "  " << start.name << " discrete: |P| " << discrete.P[0] << " -> "
              << discrete.P[kSettleSteps] << " after " << kSettleSteps << " steps, |V| "
              << discrete.V[0] << " -> " << discrete.V[kSettleSteps]
              << "; max after that |P|=" << settled.P << " |V|=" << settled.V << "\n";
    EXPECT_LE(settled.P, 10.0 * level.P);
    EXPECT_LE(settled.V, 10.0 * level.V);

    // The classical formulation keeps a start violation (radius 2 stays 2: |P| ≈ 3).
    auto check_kept = [&](const std::vector<double>& v, double lvl, const char* what) {
      if (v[0] <= 100.0 * lvl) return;
      const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      std::cout << "  " << start.name << " classical " << what << ": start " << v[0] << ", min "
                << *lo << ", max " << *hi << "\n";
      EXPECT_GE(*lo, 0.9 * v[0]) << "classical " << what << " was pulled back";
    };
    check_kept(classical.P, level.P, "|P|");
    check_kept(classical.V, level.V, "|V|");
  }
}

INSTANTIATE_TEST_SUITE_P(FixedStepMethods, ConstraintPromisesTest,
                         ::testing::Values(MethodCase{"euler", 1, 7, 11, 1e-4, 24.0},
                                           MethodCase{"heun", 2, 5, 10, 1e-2, 240.0},
                                           MethodCase{"rk4", 4, 4, 8, 1e-2, 240.0},
                                           MethodCase{"merson", 4, 4, 8, 1e-2, 240.0}),
                         CaseName);

// Promise 4: on the inclined line (α = 0.5, P = −sin α x₁ + cos α x₂), a start 0.3 off the line
// with a velocity component −0.4 across it is on the line, to round-off, after one step and at
// every later step, for every explicit method (FSAL tables such as Dormand–Prince and
// Bogacki–Shampine included: a reused last stage would carry the previous step's P_n/h).
class LinearConstraintTest : public ::testing::TestWithParam<std::string> {};

TEST_P(LinearConstraintTest, MetToRoundOffAfterOneStep) {
  const double alpha = 0.5;
  const Vector u = Vec2(std::cos(alpha), std::sin(alpha));
  const Vector n = Vec2(-std::sin(alpha), std::cos(alpha));
  RunSpec spec;
  spec.problem = "inclined-line";
  spec.parameters = {{"m", kMass}, {"g", kGravity}, {"alpha", alpha}};
  spec.method = GetParam();
  spec.h = 0.01;
  spec.t_end = 0.05;
  spec.x0 = u + 0.3 * n;
  spec.y0 = 0.7 * u - 0.4 * n;
  const History history = Simulated(spec);
  ASSERT_EQ(history.P.size(), 6u);
  EXPECT_GT(history.P[0], 0.29);
  EXPECT_GT(history.V[0], 0.39);
  const Peak after = MaxOver(history, history.t[1], spec.t_end);
  std::cout << GetParam() << ": |P| " << history.P[0] << " -> " << history.P[1] << ", |V| "
            << history.V[0] << " -> " << history.V[1] << "; max over steps 1-5 |P|=" << after.P
            << " |V|=" << after.V << "\n";
  EXPECT_LE(after.P, 1e-14);
  EXPECT_LE(after.V, 1e-14);
}

INSTANTIATE_TEST_SUITE_P(AllExplicitMethods, LinearConstraintTest,
                         ::testing::ValuesIn(MethodNames()), MethodName);

}  // namespace
}  // namespace dlm
