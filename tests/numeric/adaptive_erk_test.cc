// SPDX-License-Identifier: BSD-3-Clause
// Tests of the adaptive ERKStep driver (ErkAdaptiveDriver: step size chosen outside ERKStep, in
// fixed-step mode, issue "Adaptive ERKStep"), on the pendulum of the paper (m = 1, l = 1,
// g = 9.8) and on the inclined line (a linear constraint), with merson, Dormand–Prince 5(4)
// (first-same-as-last) and Bogacki–Shampine 3(2) (first-same-as-last):
//   * (every RHS evaluation sees the step start and the h of the step it serves, also after
//     rejections: stepper_conformance_test.cc, for every stepper;)
//   * no drift: over 100 periods (t = 240) max |P| and |C y| stay bounded and do not grow;
//   * the error against the exact pendulum falls with the tolerance;
//   * inconsistent starts are pulled back onto the manifold within a few steps;
//   * a linear constraint is met to round-off after the first accepted step, also when the
//     first attempt was rejected;
//   * steps end exactly on output times; failures (minimum step, max_steps) are reported.
// Every test prints what it measured; the thresholds are the promises, not recorded results.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "dlm/internal/butcher_tables.h"
#include "dlm/internal/erk_adaptive_driver.h"
#include "dlm/internal/mechanical_rhs.h"
#include "dlm/internal/sundials_compat.h"
#include "problems/inclined_line.h"
#include "problems/pendulum.h"
#include "problems/pendulum_exact.h"
#include "support/violation_peak.h"

namespace dlm {
namespace {

constexpr double kMass = 1.0;
constexpr double kLength = 1.0;
constexpr double kGravity = 9.8;

const char* const kMethods[] = {"merson", "ARKODE_DORMAND_PRINCE_7_4_5",
                                "ARKODE_BOGACKI_SHAMPINE_4_2_3"};

Vector State(double x1, double x2, double y1, double y2) {
  Vector s(4);
  s << x1, x2, y1, y2;
  return s;
}

// What a run produced at its outputs: times, states and ‖P‖∞, ‖V‖∞ there.
struct Trajectory {
  std::vector<long> step;
  std::vector<double> t, P, V;
  std::vector<std::vector<double>> state;
  RunSummary summary;
  long restorations = 0;
};

struct RunSpec {
  std::string method = "merson";
  double rtol = 1e-8;
  double atol = 1e-10;
  double initial_step = 0.0;
  double t_end = 1.0;
  double output_every = 0.0;
  Vector start = State(1.0, 0.0, 0.0, 0.0);
};

Trajectory Integrate(const MechanicalSystem& system, const RunSpec& spec,
                     StageObserver* observer = nullptr, MechanicalRhs** rhs_out = nullptr) {
  MechanicalRhs rhs(system, MultiplierOptions());
  AdaptiveStepOptions options;
  options.method = spec.method;
  options.rtol = spec.rtol;
  options.atol = spec.atol;
  options.initial_step = spec.initial_step;
  ErkAdaptiveDriver driver(&rhs, options);
  if (observer != nullptr) driver.set_observer(observer);
  if (rhs_out != nullptr) *rhs_out = &rhs;
  Trajectory tr;
  Vector P(rhs.num_position_residuals());
  Vector V(rhs.num_velocity_residuals());
  tr.summary = driver.Run(0.0, spec.start, spec.t_end, spec.output_every,
                          [&](long step, double t, const double* s) {
                            rhs.Violations(t, s, P, V);
                            tr.step.push_back(step);
                            tr.t.push_back(t);
                            tr.P.push_back(P.cwiseAbs().maxCoeff());
                            tr.V.push_back(V.cwiseAbs().maxCoeff());
                            tr.state.emplace_back(s, s + rhs.state_size());
                          });
  tr.restorations = driver.restoration_steps();
  if (rhs_out != nullptr) *rhs_out = nullptr;
  return tr;
}

Trajectory IntegratePendulum(const RunSpec& spec, StageObserver* observer = nullptr) {
  Pendulum pendulum(kMass, kLength, kGravity);
  return Integrate(pendulum, spec, observer);
}

using testing::Peak;

// Largest ‖P‖∞ and ‖V‖∞ at outputs with t in [t_from, t_to].
Peak MaxOver(const Trajectory& tr, double t_from, double t_to) {
  return testing::MaxOver(
      tr.t.size(), [&](size_t i) { return tr.t[i]; }, [&](size_t i) { return tr.P[i]; },
      [&](size_t i) { return tr.V[i]; }, t_from, t_to);
}

void PrintSummary(const std::string& what, const Trajectory& tr) {
  std::cout << what << ": " << tr.summary.steps << " steps, " << tr.summary.rejected_steps
            << " rejected, " << tr.summary.rhs_evals << " RHS evaluations, " << tr.restorations
            << " restoration steps" << (tr.summary.ok() ? "" : "; FAILED: " + tr.summary.message)
            << "\n";
}

TEST(AdaptiveStepOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(AdaptiveStepOptions().IsValid(&why)) << why;
}

TEST(AdaptiveStepOptions, RefusesTablesWithoutEmbeddingNamingThoseWithOne) {
  AdaptiveStepOptions options;
  options.method = "rk4";
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  std::cout << why << "\n";
  EXPECT_NE(why.find("rk4"), std::string::npos);
  EXPECT_NE(why.find("merson"), std::string::npos);
  EXPECT_NE(why.find("ARKODE_DORMAND_PRINCE_7_4_5"), std::string::npos);
  EXPECT_EQ(why.find(" euler"), std::string::npos);
  Pendulum pendulum(kMass, kLength, kGravity);
  MechanicalRhs rhs(pendulum, MultiplierOptions());
  EXPECT_THROW(ErkAdaptiveDriver(&rhs, options), Error);
  for (const std::string& name : EmbeddedMethodNames()) {
    internal::ButcherTableHandle table = MakeButcherTable(name);
    EXPECT_TRUE(table->d != nullptr && table->p > 0) << name;
  }
}

class AdaptiveMethodTest : public ::testing::TestWithParam<const char*> {};

// 100 periods of the paper's swing (x = (1, 0) at rest, period ≈ 2.369 s) at rtol 1e-8: the
// violations stay bounded and the last 10 periods show no more than the first (≤ 2×).
TEST_P(AdaptiveMethodTest, NoDriftOverOneHundredPeriods) {
  RunSpec spec;
  spec.method = GetParam();
  spec.rtol = 1e-8;
  spec.atol = 1e-10;
  spec.initial_step = 0.5;  // too large: the first attempt is rejected
  spec.t_end = 240.0;
  const Trajectory tr = IntegratePendulum(spec);
  ASSERT_TRUE(tr.summary.ok()) << tr.summary.message;
  const Peak early = MaxOver(tr, 0.0, 24.0);
  const Peak late = MaxOver(tr, 216.0, 240.0);
  const Peak all = MaxOver(tr, 0.0, 240.0);
  PrintSummary(spec.method + " rtol 1e-8, t = 240", tr);
  std::cout << "  max |P|: " << all.P << " (t <= 24: " << early.P << ", t >= 216: " << late.P
            << "); max |C y|: " << all.V << " (" << early.V << ", " << late.V << ")\n";
  EXPECT_LE(late.P, 2.0 * early.P);
  EXPECT_LE(late.V, 2.0 * early.V);
  EXPECT_LE(all.P, 1e-8);
  EXPECT_LE(all.V, 1e-7);
  EXPECT_GT(tr.summary.rejected_steps, 0);
  const int s = MakeButcherTable(spec.method)->stages;
  EXPECT_EQ(tr.summary.rhs_evals,
            s * (tr.summary.steps + tr.summary.rejected_steps) +
                (sun::kLazyStageZero ? 0 : 1 + tr.summary.rejected_steps));  // 6.4: extra stage 0s
  EXPECT_EQ(tr.summary.max_abs_P, all.P) << "the step starts are the step ends";
}

// The error of the motion against the exact pendulum, max over t = 0.5, 1, …, 10 of |x − x_exact|,
// falls by at least 10 for every 100× tighter rtol (error per step: about 100× for these
// locally extrapolated pairs).
TEST_P(AdaptiveMethodTest, ErrorFallsWithTheTolerance) {
  const PendulumExact exact(kGravity, kLength, Eigen::Vector2d(1.0, 0.0),
                            Eigen::Vector2d(0.0, 0.0));
  std::vector<double> errors;
  const double tolerances[] = {1e-5, 1e-7, 1e-9};
  for (double rtol : tolerances) {
    RunSpec spec;
    spec.method = GetParam();
    spec.rtol = rtol;
    spec.atol = 1e-2 * rtol;
    spec.t_end = 10.0;
    spec.output_every = 0.5;
    const Trajectory tr = IntegratePendulum(spec);
    EXPECT_TRUE(tr.summary.ok()) << tr.summary.message;
    double error = 0.0;
    for (size_t i = 0; i < tr.t.size(); ++i) {
      const PendulumExactState e = exact.At(tr.t[i]);
      error = std::max(error, std::hypot(tr.state[i][0] - e.x[0], tr.state[i][1] - e.x[1]));
    }
    errors.push_back(error);
    std::cout << spec.method << " rtol " << rtol << ": max position error " << error << ", "
              << tr.summary.steps << " steps, " << tr.summary.rejected_steps << " rejected\n";
  }
  for (size_t i = 0; i + 1 < errors.size(); ++i) {
    std::cout << "  quotient " << errors[i] / errors[i + 1] << " per 100x rtol\n";
    EXPECT_GE(errors[i] / errors[i + 1], 10.0);
  }
}

// Promise 3 with adaptive steps: starts off the manifold (radius 2 at rest; and x = (1, 0.01)
// with y = (1, 0.1), far from tangential) are pulled onto it within a few steps, and the run
// goes on without failing (the design that reuses stage 0 ends in ARK_ERR_FAILURE here).
TEST_P(AdaptiveMethodTest, InconsistentStartIsPulledBack) {
  const Vector starts[] = {State(2.0, 0.0, 0.0, 0.0), State(1.0, 0.01, 1.0, 0.1)};
  for (const Vector& start : starts) {
    RunSpec spec;
    spec.method = GetParam();
    spec.rtol = 1e-8;
    spec.atol = 1e-10;
    spec.t_end = 1.0;
    spec.start = start;
    const Trajectory tr = IntegratePendulum(spec);
    PrintSummary(spec.method + " from (" + std::to_string(start[0]) + ", " +
                     std::to_string(start[1]) + ", " + std::to_string(start[2]) + ", " +
                     std::to_string(start[3]) + ")",
                 tr);
    ASSERT_TRUE(tr.summary.ok()) << tr.summary.message;
    size_t first_consistent = tr.t.size();
    for (size_t i = 0; i < tr.t.size(); ++i) {
      if (i < 7) {
        std::cout << "  step " << tr.step[i] << " t = " << tr.t[i] << ": |P| = " << tr.P[i]
                  << ", |C y| = " << tr.V[i] << "\n";
      }
      if (first_consistent == tr.t.size() && std::max(tr.P[i], tr.V[i]) <= 1e-8) {
        first_consistent = i;
      }
    }
    const Peak after = first_consistent < tr.t.size()
                           ? MaxOver(tr, tr.t[first_consistent], spec.t_end)
                           : Peak{1.0, 1.0};
    std::cout << "  consistent (<= 1e-8) from step " << first_consistent << "; max after: |P| "
              << after.P << ", |C y| " << after.V << "\n";
    EXPECT_LE(first_consistent, 5u);
    EXPECT_LE(after.P, 1e-8);
    EXPECT_LE(after.V, 1e-8);
  }
}

// The inclined line (P = −sin α x₁ + cos α x₂, linear) with a nonlinear spring along it, so that
// the error test has something to reject; started 0.3 off the line moving off it at 0.2.
class InclinedLineWithSpring : public InclinedLine {
 public:
  InclinedLineWithSpring() : InclinedLine(kMass, kGravity, kAlpha) {}
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override {
    InclinedLine::Forces(t, x, y, f);
    f -= 20.0 * x.squaredNorm() * x;  // a hardening spring towards the origin
  }
  static constexpr double kAlpha = 0.5;
};

// Promise 4 with adaptive steps: the first ACCEPTED step meets the linear constraint to
// round-off, also when the first attempt (h = 1, far too large) was rejected: the retry's
// stage 0 carries the compensation of its own h.
TEST_P(AdaptiveMethodTest, LinearConstraintMetAfterFirstAcceptedStep) {
  const InclinedLineWithSpring line;
  const double a = InclinedLineWithSpring::kAlpha;
  RunSpec spec;
  spec.method = GetParam();
  spec.rtol = 1e-10;
  spec.atol = 1e-12;
  spec.initial_step = 1.0;
  spec.t_end = 2.0;
  spec.start = State(std::cos(a) - 0.3 * std::sin(a), std::sin(a) + 0.3 * std::cos(a),
                     -0.2 * std::sin(a), 0.2 * std::cos(a));
  MechanicalRhs* rhs = nullptr;
  struct FirstStepAttempts : public StageObserver {
    std::vector<double> h_from_start;
    void OnStage(double, const double*, const double*, const StepStart& start) override {
      if (start.t == 0.0 && (h_from_start.empty() || h_from_start.back() != start.h)) {
        h_from_start.push_back(start.h);
      }
    }
  } attempts;
  const Trajectory tr = Integrate(line, spec, &attempts, &rhs);
  PrintSummary(spec.method + " inclined line", tr);
  ASSERT_TRUE(tr.summary.ok()) << tr.summary.message;
  ASSERT_GE(tr.t.size(), 2u);
  std::cout << "  attempts from t = 0: " << attempts.h_from_start.size() << " (h =";
  for (double h : attempts.h_from_start) std::cout << ' ' << h;
  std::cout << "); after the first accepted step (t = " << tr.t[1] << "): |P| = " << tr.P[1]
            << ", |C y| = " << tr.V[1] << "\n";
  EXPECT_GE(attempts.h_from_start.size(), 2u) << "the first attempt must be rejected";
  EXPECT_EQ(tr.P[0], 0.3 * (std::sin(a) * std::sin(a) + std::cos(a) * std::cos(a)));
  EXPECT_LE(tr.P[1], 1e-14);
  EXPECT_LE(tr.V[1], 1e-14);
  const Peak later = MaxOver(tr, tr.t[1], spec.t_end);
  std::cout << "  max over all later steps: |P| = " << later.P << ", |C y| = " << later.V << "\n";
  EXPECT_LE(later.P, 1e-14);
  EXPECT_LE(later.V, 1e-14);
}

// Steps end exactly on the output times t = k · 0.1 (bit for bit as the product) and on t_end,
// so no output is interpolated and the constraint holds there as at every step end.
TEST_P(AdaptiveMethodTest, StepsLandExactlyOnOutputTimes) {
  RunSpec spec;
  spec.method = GetParam();
  spec.rtol = 1e-8;
  spec.atol = 1e-10;
  spec.t_end = 2.05;
  spec.output_every = 0.1;
  const Trajectory tr = IntegratePendulum(spec);
  ASSERT_TRUE(tr.summary.ok()) << tr.summary.message;
  ASSERT_EQ(tr.t.size(), 22u);
  for (size_t k = 0; k + 1 < tr.t.size(); ++k) {
    EXPECT_EQ(tr.t[k], static_cast<double>(k) * 0.1) << "output " << k;
  }
  EXPECT_EQ(tr.t.back(), spec.t_end);
  RunSpec every = spec;
  every.output_every = 0.0;
  const Trajectory free = IntegratePendulum(every);
  ASSERT_TRUE(free.summary.ok()) << free.summary.message;
  const Peak at_outputs = MaxOver(tr, 0.0, spec.t_end);
  const Peak at_steps = MaxOver(free, 0.0, spec.t_end);
  std::cout << spec.method << ": output every 0.1 → " << tr.summary.steps << " steps, "
            << tr.summary.rhs_evals << " RHS evaluations; output every step → "
            << free.summary.steps << " steps, " << free.summary.rhs_evals << "; max |P| at outputs "
            << at_outputs.P << ", at every step end " << at_steps.P << "\n";
  EXPECT_LE(at_outputs.P, 1e-8);
  EXPECT_LE(at_outputs.V, 1e-7);
}

INSTANTIATE_TEST_SUITE_P(EmbeddedMethods, AdaptiveMethodTest, ::testing::ValuesIn(kMethods));

TEST(ErkAdaptiveDriver, ReportsTheMinimumStepNamingTimeAndStepSize) {
  Pendulum pendulum(kMass, kLength, kGravity);
  MechanicalRhs rhs(pendulum, MultiplierOptions());
  AdaptiveStepOptions options;
  options.rtol = 1e-12;
  options.atol = 1e-14;
  options.min_step = 0.05;
  options.initial_step = 0.1;
  ErkAdaptiveDriver driver(&rhs, options);
  const RunSummary summary = driver.Run(0.0, State(1.0, 0.0, 0.0, 0.0), 1.0, 0.0, nullptr);
  std::cout << summary.message << "\n";
  EXPECT_EQ(summary.status, ReturnCode::kIntegratorFailure);
  EXPECT_NE(summary.message.find("at t = 0"), std::string::npos);
  EXPECT_NE(summary.message.find("h = "), std::string::npos);
  EXPECT_NE(summary.message.find("minimum step"), std::string::npos);
}

TEST(ErkAdaptiveDriver, ReportsMaxSteps) {
  Pendulum pendulum(kMass, kLength, kGravity);
  MechanicalRhs rhs(pendulum, MultiplierOptions());
  AdaptiveStepOptions options;
  options.max_steps = 10;
  ErkAdaptiveDriver driver(&rhs, options);
  const RunSummary summary = driver.Run(0.0, State(1.0, 0.0, 0.0, 0.0), 10.0, 0.0, nullptr);
  std::cout << summary.message << "\n";
  EXPECT_EQ(summary.status, ReturnCode::kIntegratorFailure);
  EXPECT_NE(summary.message.find("max_steps = 10"), std::string::npos);
  EXPECT_EQ(summary.steps + summary.rejected_steps, 10);
}

// The PI controller (pi_beta > 0) rejects fewer steps than the I controller on the pendulum at a
// loose tolerance, and keeps the violations as small.
TEST(ErkAdaptiveDriver, PiControllerRejectsLessThanIController) {
  Pendulum pendulum(kMass, kLength, kGravity);
  RunSummary summaries[2];
  for (int pi = 0; pi < 2; ++pi) {
    MechanicalRhs rhs(pendulum, MultiplierOptions());
    AdaptiveStepOptions options;
    options.method = "ARKODE_DORMAND_PRINCE_7_4_5";
    options.rtol = 1e-6;
    options.atol = 1e-8;
    options.pi_beta = pi == 1 ? 0.08 : 0.0;
    ErkAdaptiveDriver driver(&rhs, options);
    summaries[pi] = driver.Run(0.0, State(1.0, 0.0, 0.0, 0.0), 24.0, 0.0, nullptr);
    ASSERT_TRUE(summaries[pi].ok()) << summaries[pi].message;
    std::cout << (pi == 1 ? "PI (beta 0.08)" : "I")
              << " controller, DP5 rtol 1e-6, t = 24: " << summaries[pi].steps << " steps, "
              << summaries[pi].rejected_steps << " rejected, " << summaries[pi].rhs_evals
              << " RHS evaluations, max |P| " << summaries[pi].max_abs_P << ", max |C y| "
              << summaries[pi].max_abs_V << "\n";
  }
  EXPECT_LT(summaries[1].rejected_steps, summaries[0].rejected_steps);
  EXPECT_LE(summaries[1].max_abs_P, summaries[0].max_abs_P);
}

// For the closing note: drift and cost over 100 periods at three tolerances.
TEST(ErkAdaptiveDriver, DriftAndCostAtThreeTolerances) {
  for (const char* method : kMethods) {
    for (double rtol : {1e-6, 1e-8, 1e-10}) {
      if (std::string(method) == "ARKODE_BOGACKI_SHAMPINE_4_2_3" && rtol < 1e-9) continue;
      RunSpec spec;
      spec.method = method;
      spec.rtol = rtol;
      spec.atol = 1e-2 * rtol;
      spec.t_end = 240.0;
      const Trajectory tr = IntegratePendulum(spec);
      ASSERT_TRUE(tr.summary.ok()) << tr.summary.message;
      const Peak early = MaxOver(tr, 0.0, 24.0);
      const Peak late = MaxOver(tr, 216.0, 240.0);
      std::cout << method << " rtol " << rtol << ": max |P| " << tr.summary.max_abs_P
                << " (first/last 10 periods " << early.P << " / " << late.P << "), max |C y| "
                << tr.summary.max_abs_V << " (" << early.V << " / " << late.V << "); "
                << tr.summary.steps << " steps, " << tr.summary.rejected_steps << " rejected, "
                << tr.summary.rhs_evals << " RHS evaluations\n";
      EXPECT_LE(late.P, 2.0 * early.P) << method << " rtol " << rtol;
      EXPECT_LE(late.V, 2.0 * early.V) << method << " rtol " << rtol;
    }
  }
}

}  // namespace
}  // namespace dlm
