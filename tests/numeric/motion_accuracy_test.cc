// SPDX-License-Identifier: BSD-3-Clause
// The global error of the motion itself (not of the constraint) under the discrete Lagrange
// multiplier (docs/method.md §3): the planar pendulum (m = 1, l = 1, g = 9.8; docs/problems.md §1)
// against its closed-form libration PendulumExact, from two consistent starts, for euler (order
// k = 1), heun (2), rk4 (4) and merson (4): halving h must divide max over t in [0, 2] of
// ‖x − x_exact‖∞ and of ‖y − y_exact‖∞ by 2^k, within the band [0.7·2^k, 1.4·2^k]. And the
// inclined line (constant acceleration along a linear constraint) against its exact quadratic
// solution: every explicit method of order >= 2 reproduces it to round-off, and forward Euler
// shows exactly its known first-order defect. Every test prints what it measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "dlm/internal/butcher_tables.h"
#include "drivers/simulation.h"
#include "problems/inclined_line.h"
#include "problems/pendulum_exact.h"

namespace dlm {
namespace {

constexpr double kMass = 1.0;
constexpr double kLength = 1.0;
constexpr double kGravity = 9.8;
constexpr double kAlpha = 0.5;  // angle of the inclined line

Vector Vec2(double a, double b) {
  Vector v(2);
  v << a, b;
  return v;
}

// Largest ‖x − x_ref(t)‖∞ and ‖y − y_ref(t)‖∞ over the step ends of a run.
struct MotionError {
  double x = 0.0;
  double y = 0.0;
};

// The reference motion: fills x and y at time t.
using Reference = std::function<void(double t, Vector* x, Vector* y)>;

// Runs `problem` with the discrete multiplier and `method` at step h on [0, t_end] from
// (x0, y0), output at every step, and measures the error against `reference`.
MotionError MaxMotionError(const std::string& problem, const ParameterValues& parameters,
                           const std::string& method, double h, double t_end, const Vector& x0,
                           const Vector& y0, const Reference& reference) {
  SimulationRequest request;
  request.problem = problem;
  request.parameters = parameters;
  request.x0 = x0;
  request.y0 = y0;
  request.multipliers.formulation = Formulation::kDiscrete;
  request.stepping.method = method;
  request.stepping.h = h;
  request.t_end = t_end;
  MotionError error;
  Vector x_ref(2), y_ref(2);
  const RunSummary summary = Simulate(request, [&](const OutputRecord& r) {
    reference(r.t, &x_ref, &y_ref);
    error.x = std::max(error.x, (r.x - x_ref).cwiseAbs().maxCoeff());
    error.y = std::max(error.y, (r.y - y_ref).cwiseAbs().maxCoeff());
  });
  EXPECT_TRUE(summary.ok()) << method << ": " << summary.message;
  return error;
}

// A fixed-step method, its order k and the steps h = 2^-coarse, …, 2^-fine at which the
// quotients lie in the band (found by experiment: coarser steps are pre-asymptotic — euler's
// quotient is 3.2 at 2^-6, heun's 5.9 at 2^-5, rk4's 22.7 at 2^-5 from the moving start —
// and finer ones reach round-off, rk4's error being 1e-14 at 2^-12).
struct MethodCase {
  const char* method;
  int order;
  int coarse;
  int fine;
};

// Names the case in test listings (instead of a byte dump).
void PrintTo(const MethodCase& c, std::ostream* os) { *os << c.method; }

std::string CaseName(const testing::TestParamInfo<MethodCase>& info) { return info.param.method; }

class PendulumMotionTest : public testing::TestWithParam<MethodCase> {};

TEST_P(PendulumMotionTest, GlobalErrorHasOrderK) {
  const MethodCase& c = GetParam();
  const double expected = std::ldexp(1.0, c.order);
  const double lo = 0.7 * expected, hi = 1.4 * expected;
  const ParameterValues parameters = {{"m", kMass}, {"l", kLength}, {"g", kGravity}};
  struct Start {
    const char* name;
    Vector x0, y0;
  };
  // Released at rest from the horizontal (amplitude 90°), and through the bottom at speed 4
  // (amplitude 2 asin(4 / (2 √(g l))) ≈ 80°).
  for (const Start& start : {Start{"x=(1,0) y=(0,0)", Vec2(1.0, 0.0), Vec2(0.0, 0.0)},
                             Start{"x=(0,-1) y=(4,0)", Vec2(0.0, -1.0), Vec2(4.0, 0.0)}}) {
    SCOPED_TRACE(start.name);
    const PendulumExact exact(kGravity, kLength, start.x0, start.y0);
    const Reference reference = [&exact](double t, Vector* x, Vector* y) {
      const PendulumExactState s = exact.At(t);
      *x = s.x;
      *y = s.y;
    };
    std::cout << c.method << " from " << start.name << ": expected order k = " << c.order
              << ", quotient in [" << lo << ", " << hi << "]; max over t in [0, 2]\n";
    MotionError previous;
    for (int e = c.coarse; e <= c.fine; ++e) {
      const MotionError error =
          MaxMotionError("pendulum", parameters, c.method, std::ldexp(1.0, -e), 2.0, start.x0,
                         start.y0, reference);
      std::cout << "  h=2^-" << e << "  |x-x_exact|=" << error.x << "  |y-y_exact|=" << error.y;
      if (e > c.coarse) {
        const double qx = previous.x / error.x, qy = previous.y / error.y;
        std::cout << "  quotient x " << qx << "  y " << qy;
        EXPECT_GE(qx, lo) << "x at h = 2^-" << e;
        EXPECT_LE(qx, hi) << "x at h = 2^-" << e;
        EXPECT_GE(qy, lo) << "y at h = 2^-" << e;
        EXPECT_LE(qy, hi) << "y at h = 2^-" << e;
      }
      std::cout << "\n";
      previous = error;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(FixedStepMethods, PendulumMotionTest,
                         testing::Values(MethodCase{"euler", 1, 7, 12},
                                         MethodCase{"heun", 2, 6, 11}, MethodCase{"rk4", 4, 5, 10},
                                         MethodCase{"merson", 4, 5, 10}),
                         CaseName);

// The inclined line from arc length s0 = 1.5 with speed v0 = 0.7 along u = (cos α, sin α),
// h = 1/100 on [0, 2]. On the line the discrete multiplier leaves ẍ = a u with the constant
// a = −g sin α, whose solution is quadratic in t. A method with Σ bᵢ = 1 and Σ bᵢ cᵢ = ½
// (order >= 2) reproduces it exactly; forward Euler (Σ bᵢ cᵢ = 0) lags by exactly
// −½ a h tₙ along u at tₙ, with an exact velocity.
class InclinedLineMotionTest : public testing::TestWithParam<std::string> {};

MotionError LineError(const std::string& method, double h, bool subtract_euler_defect) {
  const double s0 = 1.5, v0 = 0.7;
  const InclinedLine line(kMass, kGravity, kAlpha);
  const Vector u = Vec2(std::cos(kAlpha), std::sin(kAlpha));
  const double a = -kGravity * std::sin(kAlpha);
  const Reference reference = [&](double t, Vector* x, Vector* y) {
    line.Exact(s0, v0, t, *x, *y);
    if (subtract_euler_defect) *x -= 0.5 * a * h * t * u;
  };
  return MaxMotionError("inclined-line", {{"m", kMass}, {"g", kGravity}, {"alpha", kAlpha}}, method,
                        h, 2.0, s0 * u, v0 * u, reference);
}

TEST_P(InclinedLineMotionTest, QuadraticMotionIsExact) {
  const MotionError error = LineError(GetParam(), 0.01, false);
  std::cout << GetParam() << " on the inclined line, h=0.01, [0, 2]: |x-x_exact|=" << error.x
            << "  |y-y_exact|=" << error.y << "\n";
  EXPECT_LE(error.x, 1e-12);
  EXPECT_LE(error.y, 1e-12);
}

std::vector<std::string> MethodsOfOrderTwoOrMore() {
  std::vector<std::string> names = MethodNames();
  names.erase(std::remove(names.begin(), names.end(), "euler"), names.end());
  return names;
}

std::string MethodName(const testing::TestParamInfo<std::string>& info) { return info.param; }

INSTANTIATE_TEST_SUITE_P(ExplicitMethodsOfOrderTwoOrMore, InclinedLineMotionTest,
                         testing::ValuesIn(MethodsOfOrderTwoOrMore()), MethodName);

TEST(InclinedLineEulerTest, ErrorIsItsKnownFirstOrderDefect) {
  const double h = 0.01;
  const MotionError raw = LineError("euler", h, false);
  const MotionError rest = LineError("euler", h, true);
  std::cout << "euler on the inclined line, h=" << h << ": |x-x_exact|=" << raw.x
            << "  |y-y_exact|=" << raw.y << "; after removing -a h t u / 2: |x|=" << rest.x << "\n";
  EXPECT_GT(raw.x, 0.01);  // the defect is there, 0.5 g sin(alpha) h t cos(alpha) at t = 2
  EXPECT_LE(rest.x, 1e-12);
  EXPECT_LE(raw.y, 1e-12);
}

}  // namespace
}  // namespace dlm
