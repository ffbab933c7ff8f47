// The discrete multiplier inside CVODE's Adams–Moulton method with the fixed-point corrector
// (CvodeAdamsDriver, `--method cvode-adams`), measured on the paper's pendulum (m = 1, l = 1,
// g = 9.8) against the exact libration (PendulumExact):
//   1. no accumulation: over 100 periods (240 s) the constraint violation of the last tenth is
//      not larger than that of the first tenth, and stays at the tolerance level, for rtol
//      1e-6, 1e-8 and 1e-10; the classical formulation on the same driver drifts;
//   2. accuracy: the error of the motion falls when rtol is tightened;
//   3. robust start: the paper's inconsistent starts are pulled onto the manifold within a few
//      start steps and stay there;
//   4. bookkeeping: every RHS call CVODE makes during a step sees the recorded step start, i.e.
//      t − h = t_n with (t_n, y_n) the last accepted step, and outputs are accepted steps that
//      land exactly on the output times.
// Every test prints what it measured; the thresholds are the promises, not recorded results.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <vector>

#include "dlm/cvode_adams_driver.h"
#include "dlm/mechanical_rhs.h"
#include "problems/pendulum.h"
#include "problems/pendulum_exact.h"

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

struct Peak {
  double P = 0.0;
  double V = 0.0;
};

Peak MaxOver(const Trace& trace, double t_from, double t_to) {
  Peak peak;
  for (const Sample& s : trace.samples) {
    if (s.t < t_from || s.t > t_to) continue;
    peak.P = std::max(peak.P, s.P);
    peak.V = std::max(peak.V, s.V);
  }
  return peak;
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

// Records every RHS evaluation with the outputs seen before it.
class CallRecorder : public StageObserver {
 public:
  struct Call {
    double t;
    double h;
    double t_n;
    double P_n;
    double V_n;
    bool compensated;
    size_t outputs_before;
  };

  CallRecorder(const SteppedRhs* rhs, const std::vector<Sample>* samples)
      : rhs_(rhs), samples_(samples) {}
  void OnStage(double t, const double*, const double*, const StepStart& start) override {
    calls.push_back({t, start.h, start.t, start.P[0], start.V[0], rhs_->inverse_step() > 0.0,
                     samples_->size()});
  }
  std::vector<Call> calls;

 private:
  const SteppedRhs* rhs_;
  const std::vector<Sample>* samples_;
};

// Promise 4, from a consistent start (no start phase), outputs after every step, then at stop
// times every 0.25 s.
TEST(CvodeAdamsTest, EveryCallServesTheRecordedStepStart) {
  const double rtol = 1e-8, t_end = 20.0;
  const Vector start = State(1.0, 0.0, 0.0, 0.0);
  Pendulum pendulum(kMass, kLength, kGravity);
  MechanicalRhs rhs(pendulum, MultiplierOptions());
  for (double output_every : {0.0, 0.25}) {
    std::vector<Sample> samples;
    CallRecorder recorder(&rhs, &samples);
    CvodeAdamsDriver driver(&rhs, Tolerances(rtol));
    driver.set_observer(&recorder);
    Vector P(1), V(1);
    const RunSummary summary =
        driver.Run(0.0, start, t_end, output_every, [&](long, double t, const double* state) {
          rhs.Violations(t, state, P, V);
          samples.push_back({t, std::vector<double>(state, state + 4), P[0], V[0]});
        });
    ASSERT_TRUE(summary.ok()) << summary.message;
    const CvodeAdamsStats& stats = driver.stats();
    EXPECT_EQ(stats.start_steps, 0);

    long suspended = 0, corrector = 0, restart = 0, wrong_start = 0, wrong_h = 0;
    for (const CallRecorder::Call& c : recorder.calls) {
      ASSERT_GE(c.outputs_before, 1u);
      if (!c.compensated) {
        ++suspended;
        // Only CVODE's initial derivative and step estimate, before the first step.
        EXPECT_EQ(c.outputs_before, 1u) << "uncompensated call at t = " << c.t;
        continue;
      }
      if (output_every == 0.0) {
        // The recorded start is the last accepted step, bitwise, with its P_n and V_n.
        const Sample& last = samples[c.outputs_before - 1];
        if (c.t_n != last.t || c.P_n != last.P || c.V_n != last.V) ++wrong_start;
      }
      const double tol =
          16.0 * std::numeric_limits<double>::epsilon() * (std::abs(c.t) + std::abs(c.h));
      if (std::abs((c.t - c.h) - c.t_n) <= tol) {
        ++corrector;
      } else if (c.t == c.t_n) {
        ++restart;  // CVODE's order-1 reload of h f(t_n, y_n) after repeated failures
      } else {
        ++wrong_h;
      }
    }
    // Each output is an accepted step: its last RHS call was a corrector iteration at that time
    // (no interpolation), and with outputs every 0.25 s the times are exactly k · 0.25. "At that
    // time" up to round-off: a step clamped to a stop time ends at t_n + (tstop − t_n)(1 − 4u),
    // which CVODE then relabels tstop (cvode.c: "If tstop is set and was reached, reset tn").
    std::vector<double> last_call_t(samples.size() + 1, std::nan(""));
    for (const CallRecorder::Call& c : recorder.calls) last_call_t[c.outputs_before] = c.t;
    long not_stepped = 0, off_grid = 0;
    for (size_t m = 1; m < samples.size(); ++m) {
      const double tol = 16.0 * std::numeric_limits<double>::epsilon() * samples[m].t;
      if (!(std::abs(last_call_t[m] - samples[m].t) <= tol)) ++not_stepped;
      const double expected = std::min(t_end, static_cast<double>(m) * output_every);
      if (output_every > 0.0 && samples[m].t != expected) ++off_grid;
    }
    double max_P = 0.0;
    for (const Sample& s : samples) max_P = std::max(max_P, std::abs(s.P));
    std::cout << "output every " << output_every << ": " << recorder.calls.size() << " RHS calls ("
              << suspended << " uncompensated, " << corrector << " corrector, " << restart
              << " restart), " << summary.steps << " steps, " << summary.rejected_steps
              << " rejected; wrong start " << wrong_start << ", t - h != t_n " << wrong_h << "; "
              << samples.size() - 1 << " outputs, " << not_stepped << " not at a step end, "
              << off_grid << " off the grid; max|P| "
              << "at outputs " << max_P << "; max |t - h - t_n| " << stats.max_time_mismatch
              << "\n";
    EXPECT_GE(suspended, 1);
    EXPECT_LE(suspended, 4);
    EXPECT_EQ(wrong_start, 0);
    EXPECT_EQ(wrong_h, 0);
    EXPECT_EQ(not_stepped, 0);
    EXPECT_EQ(off_grid, 0);
    EXPECT_EQ(corrector, stats.corrector_calls);
    EXPECT_EQ(restart, stats.restart_calls);
    if (output_every > 0.0) {
      EXPECT_EQ(samples.size(), static_cast<size_t>(std::lround(t_end / output_every)) + 1);
    }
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
