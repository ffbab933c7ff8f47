// SPDX-License-Identifier: BSD-3-Clause
// The discrete multiplier inside CVODE's Adams–Moulton method with the fixed-point corrector
// (CvodeAdamsDriver, `--method cvode-adams`), measured on the paper's pendulum (m = 1, l = 1,
// g = 9.8) against the exact libration (PendulumExact):
//   1. no accumulation: over 100 periods (240 s) the constraint violation of the last tenth is
//      not larger than that of the first tenth, and stays at the tolerance level, for rtol
//      1e-6, 1e-8 and 1e-10; the classical formulation on the same driver drifts;
//   2. accuracy: the error of the motion falls when rtol is tightened;
//   3. robust start: the paper's inconsistent starts are pulled onto the manifold within a few
//      start steps and stay there;
//   4. (bookkeeping — every RHS call CVODE makes during a step sees the recorded step start,
//      outputs are accepted steps on the output times — is in stepper_conformance_test.cc.)
// Every test prints what it measured; the thresholds are the promises, not recorded results.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <vector>

#include "dlm/internal/cvode_adams_driver.h"
#include "dlm/internal/mechanical_rhs.h"
#include "problems/pendulum.h"
#include "problems/pendulum_exact.h"
#include "support/violation_peak.h"

namespace dlm {
namespace {

constexpr double kMass = 1.0;
constexpr double kLength = 1.0;
constexpr double kGravity = 9.8;

// One output: time, state (x1, x2, y1, y2) and |P|, |C y − d| there.
struct Sample {
  double t;
  std::vector<double> state;
  double P;
  double V;
};

struct Trace {
  RunSummary summary;
  CvodeAdamsStats stats;
  std::vector<Sample> samples;
};

Vector State(double x1, double x2, double y1, double y2) {
  Vector s(4);
  s << x1, x2, y1, y2;
  return s;
}

CvodeAdamsOptions Tolerances(double rtol) {
  CvodeAdamsOptions options;
  options.rtol = rtol;
  options.atol = 1e-2 * rtol;
  return options;
}

// Runs the pendulum from `start` on [0, t_end] and records every output.
Trace Simulated(const CvodeAdamsOptions& options, const Vector& start, double t_end,
                double output_every = 0.0, Formulation formulation = Formulation::kDiscrete,
                StageObserver* observer = nullptr) {
  Pendulum pendulum(kMass, kLength, kGravity);
  MultiplierOptions multipliers;
  multipliers.formulation = formulation;
  MechanicalRhs rhs(pendulum, multipliers);
  CvodeAdamsDriver driver(&rhs, options);
  driver.set_observer(observer);
  Trace trace;
  Vector P(1), V(1);
  trace.summary =
      driver.Run(0.0, start, t_end, output_every, [&](long, double t, const double* state) {
        rhs.Violations(t, state, P, V);
        trace.samples.push_back(
            {t, std::vector<double>(state, state + 4), std::abs(P[0]), std::abs(V[0])});
      });
  trace.stats = driver.stats();
  return trace;
}

using testing::Peak;

// Largest |P| and |C y| at the samples with t in [t_from, t_to].
Peak MaxOver(const Trace& trace, double t_from, double t_to) {
  const std::vector<Sample>& s = trace.samples;
  return testing::MaxOver(
      s.size(), [&](size_t i) { return s[i].t; }, [&](size_t i) { return s[i].P; },
      [&](size_t i) { return s[i].V; }, t_from, t_to);
}

// Promise 1. Early window: (2.4 s, 24 s] (the first tenth, without CVODE's start-up ramp);
// late window: the last tenth [216 s, 240 s].
TEST(CvodeAdamsTest, ViolationDoesNotAccumulateOverAHundredPeriods) {
  const double t_end = 240.0;
  const Vector start = State(1.0, 0.0, 0.0, 0.0);
  for (double rtol : {1e-6, 1e-8, 1e-10}) {
    const Trace trace = Simulated(Tolerances(rtol), start, t_end);
    ASSERT_TRUE(trace.summary.ok()) << trace.summary.message;
    const Peak early = MaxOver(trace, 0.01 * t_end, 0.1 * t_end);
    const Peak late = MaxOver(trace, 0.9 * t_end, t_end);
    const Peak all = MaxOver(trace, 0.0, t_end);
    std::cout << "rtol " << rtol << ": " << trace.summary.steps << " steps, "
              << trace.summary.rejected_steps << " rejected, " << trace.summary.rhs_evals
              << " RHS calls, orders up to " << trace.stats.max_order_used << "; max|P| early "
              << early.P << " late " << late.P << " (growth " << late.P / early.P
              << "), max|V| early " << early.V << " late " << late.V << " (growth "
              << late.V / early.V << "); whole run max|P|/rtol " << all.P / rtol << ", max|V|/rtol "
              << all.V / rtol << "\n";
    EXPECT_LE(late.P, 3.0 * early.P) << "rtol " << rtol;
    EXPECT_LE(late.V, 3.0 * early.V) << "rtol " << rtol;
    // At the tolerance level (measured: max|P| about 0.3 rtol, max|V| about 3 rtol).
    EXPECT_LE(all.P, 10.0 * rtol) << "rtol " << rtol;
    EXPECT_LE(all.V, 30.0 * rtol) << "rtol " << rtol;
  }

  // The baseline on the same driver: the classical multiplier keeps no memory of P and drifts.
  const Trace classical = Simulated(Tolerances(1e-8), start, t_end, 0.0, Formulation::kClassical);
  ASSERT_TRUE(classical.summary.ok()) << classical.summary.message;
  const Peak early = MaxOver(classical, 0.01 * t_end, 0.1 * t_end);
  const Peak late = MaxOver(classical, 0.9 * t_end, t_end);
  std::cout << "classical, rtol 1e-8: max|P| early " << early.P << " late " << late.P << " (growth "
            << late.P / early.P << ")\n";
  EXPECT_GE(late.P, 10.0 * early.P);

  // For the record (not a promise): above order 8 the compensation terms carried in the Adams
  // history amplify P (see cvode_adams_driver.h); CVODE's own default order limit is 12.
  CvodeAdamsOptions high_order = Tolerances(1e-8);
  high_order.max_order = 12;
  const Trace unlimited = Simulated(high_order, start, t_end);
  std::cout << "max_order 12, rtol 1e-8: " << (unlimited.summary.ok() ? "ok" : "failed")
            << ", orders up to " << unlimited.stats.max_order_used << ", t reached "
            << unlimited.summary.t_final << ", max|P| " << MaxOver(unlimited, 0.0, t_end).P
            << (unlimited.summary.ok() ? "" : "; " + unlimited.summary.message) << "\n";
}

// Promise 2: the error of the motion against the exact libration, max over every step of
// [0, 10 s] (about 4 periods), falls by at least 10 when rtol falls by 100.
TEST(CvodeAdamsTest, ErrorFallsWithTolerance) {
  const double t_end = 10.0;
  const Vector start = State(1.0, 0.0, 0.0, 0.0);
  const PendulumExact exact(kGravity, kLength, Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0, 0));
  double previous = 0.0;
  for (double rtol : {1e-6, 1e-8, 1e-10}) {
    const Trace trace = Simulated(Tolerances(rtol), start, t_end);
    ASSERT_TRUE(trace.summary.ok()) << trace.summary.message;
    double error = 0.0;
    for (const Sample& s : trace.samples) {
      const PendulumExactState e = exact.At(s.t);
      error = std::max({error, std::abs(e.x[0] - s.state[0]), std::abs(e.x[1] - s.state[1]),
                        std::abs(e.y[0] - s.state[2]), std::abs(e.y[1] - s.state[3])});
    }
    std::cout << "rtol " << rtol << ": " << trace.summary.steps << " steps, max error " << error;
    if (previous > 0.0) {
      std::cout << ", quotient " << previous / error;
      EXPECT_LE(error, 0.1 * previous) << "rtol " << rtol;
    }
    std::cout << "\n";
    previous = error;
  }
}

// Promise 3: the paper's inconsistent starts (b) x = (2, 0), y = 0 (P = 3) and
// (c) x = (1, 0.01), y = (1, 0.1) (C y − d = 2.002). The start phase must bring |P| and |V| to
// below rtol within 4 steps; from there on they must stay at the level of a consistent run.
TEST(CvodeAdamsTest, InconsistentStartsArePulledBack) {
  const double rtol = 1e-8, t_end = 2.0;
  for (const Vector& start : {State(2.0, 0.0, 0.0, 0.0), State(1.0, 0.01, 1.0, 0.1)}) {
    const Trace trace = Simulated(Tolerances(rtol), start, t_end);
    ASSERT_TRUE(trace.summary.ok()) << trace.summary.message;
    std::cout << "start (" << start.transpose() << "): " << trace.stats.start_steps
              << " start steps, CVODE from t = " << trace.stats.cvode_t0 << " (pull-back norm "
              << trace.stats.start_pull_back << " -> " << trace.stats.cvode_pull_back
              << "); |P|, |V| per start step:";
    for (long n = 0; n <= trace.stats.start_steps; ++n) {
      std::cout << " (" << trace.samples[n].P << ", " << trace.samples[n].V << ")";
    }
    const Peak after = MaxOver(trace, trace.stats.cvode_t0, t_end);
    std::cout << "; afterwards max|P| " << after.P << ", max|V| " << after.V << ", "
              << trace.summary.steps << " steps\n";
    EXPECT_GE(trace.stats.start_steps, 1);
    EXPECT_LE(trace.stats.start_steps, 4);
    const Sample& handover = trace.samples[trace.stats.start_steps];
    EXPECT_EQ(handover.t, trace.stats.cvode_t0);
    EXPECT_LE(handover.P, rtol);
    EXPECT_LE(handover.V, rtol);
    EXPECT_LE(after.P, 10.0 * rtol);
    EXPECT_LE(after.V, 30.0 * rtol);

    // For the record (not a promise): CVODE alone fails on these starts.
    CvodeAdamsOptions plain = Tolerances(rtol);
    plain.pull_back_start = false;
    const Trace alone = Simulated(plain, start, t_end);
    std::cout << "  without the start phase: "
              << (alone.summary.ok() ? "ok" : alone.summary.message) << "\n";
  }
}

TEST(CvodeAdamsOptionsTest, RejectsInvalidValues) {
  std::string why;
  EXPECT_TRUE(CvodeAdamsOptions().IsValid(&why)) << why;
  CvodeAdamsOptions options;
  options.max_order = 13;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("max_order"), std::string::npos) << why;
  options = CvodeAdamsOptions();
  options.rtol = 0.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("rtol"), std::string::npos) << why;
  Pendulum pendulum(kMass, kLength, kGravity);
  MechanicalRhs rhs(pendulum, MultiplierOptions());
  EXPECT_THROW(CvodeAdamsDriver(&rhs, options), Error);
}

}  // namespace
}  // namespace dlm
