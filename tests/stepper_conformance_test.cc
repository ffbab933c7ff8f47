// SPDX-License-Identifier: BSD-3-Clause
// The conformance suite of dlm's stepper seam (adapters/dlm/stepper.h): EVERY registered stepper
// (tests/support/stepper_registry.cc — ERKStep fixed with several tables, ERKStep adaptive,
// CVODE Adams, the ErkPlugin in a small user program, the IDA and CVODE-projection baselines)
// runs through the same tests, and each test checks the promise the stepper declares
// (StepperPromises); a stepper that does not declare a promise skips that test, saying so.
//   * every stage sees the start of its own step (t_n, state_n, h);
//   * a linear constraint (the inclined line) met to round-off after one step from an
//     inconsistent start;
//   * the violation order of the method (stated, measured and printed);
//   * an inconsistent start (the pendulum at radius 2) pulled back;
//   * no allocation per step (not under sanitizers);
//   * a failing model callback stops the run with its message.
// At the end, the drivers' own detail of the stage promise (exact stage times and counts,
// rejected attempts, CVODE's call classes), through the seam as well.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "dlm/internal/butcher_tables.h"
#include "dlm/internal/cvode_adams_driver.h"
#include "dlm/internal/erk_adaptive_driver.h"
#include "dlm/error.h"
#include "dlm/internal/mechanical_rhs.h"
#include "dlm/internal/step_hook.h"
#include "problems/inclined_line.h"
#include "problems/pendulum.h"
#include "support/stepper_registry.h"
#ifndef DLM_NO_ALLOCATION_COUNTER
#include "support/allocation_counter.h"
#endif

namespace dlm {
namespace {

using testing::RegisteredSteppers;
using testing::StepperEntry;
using testing::StepperSetup;

Vector State(double x1, double x2, double y1, double y2) {
  Vector s(4);
  s << x1, x2, y1, y2;
  return s;
}

// Every output of a run: step index, time, state, ‖P‖∞ and ‖V‖∞ (from the model).
struct Outputs {
  std::vector<long> step;
  std::vector<double> t, P, V;
  std::vector<std::vector<double>> state;
  RunSummary summary;
};

// Runs `entry` on `model` from `start` with the model's violations recorded at each output.
Outputs RunOn(const StepperEntry& entry, const MechanicalSystem& model, const Vector& start,
              double h, double t_end, double output_every, StageObserver* observer = nullptr) {
  StepperSetup setup = entry.make(model, MultiplierOptions(), h);
  if (observer) setup.stepper->set_observer(observer);
  Vector P(model.nc()), V(model.nc() + model.nv());
  Matrix C(model.nc(), model.nq());
  Vector d(model.nc());
  Outputs out;
  out.summary = setup.stepper->Run(0.0, start, t_end, output_every,
                                   [&](long step, double t, const double* s) {
                                     const int n = model.nq();
                                     Eigen::Map<const Vector> x(s, n), y(s + n, n);
                                     model.Constraint(t, x, P);
                                     model.ConstraintJacobian(t, x, C);
                                     model.ConstraintTimeTerm(t, x, d);
                                     V.head(model.nc()) = C * y - d;
                                     out.step.push_back(step);
                                     out.t.push_back(t);
                                     out.P.push_back(P.cwiseAbs().maxCoeff());
                                     out.V.push_back(V.head(model.nc()).cwiseAbs().maxCoeff());
                                     out.state.emplace_back(s, s + 2 * n);
                                   });
  return out;
}

StepperPromises PromisesOf(const StepperEntry& entry) {
  Pendulum pendulum(1.0, 1.0, 9.8);
  return entry.make(pendulum, MultiplierOptions(), 0.01).stepper->promises();
}

class StepperConformance : public ::testing::TestWithParam<size_t> {
 protected:
  const StepperEntry& entry() const { return RegisteredSteppers()[GetParam()]; }
  StepperPromises promises() const { return PromisesOf(entry()); }
};

// One RHS evaluation as the observer saw it.
struct StageCall {
  double t;
  std::vector<double> state;
  StepStart start;
};

class RecordingObserver : public StageObserver {
 public:
  void OnStage(double t, const double* state, const double*, const StepStart& start) override {
    calls.push_back({t, std::vector<double>(state, state + 4), start});
  }
  std::vector<StageCall> calls;
};

// Every evaluation that serves a step (h > 0 in its step start) belongs to a step that starts
// at an output (every step is output): t_n is an output time, t lies in [t_n, t_n + h], and an
// evaluation at t_n is made at exactly the state output there, bit for bit.
TEST_P(StepperConformance, EveryStageSeesTheStartOfItsOwnStep) {
  if (!promises().stages_see_their_step_start) {
    GTEST_SKIP() << entry().name << " does not declare it (stepper.h, its header)";
  }
  Pendulum pendulum(1.0, 1.0, 9.8);
  RecordingObserver observer;
  const Outputs out =
      RunOn(entry(), pendulum, State(0.6, -0.8, 1.2, 0.9), 0.01, 0.4, 0.0, &observer);
  ASSERT_TRUE(out.summary.ok()) << out.summary.message;
  std::map<double, size_t> output_at;
  for (size_t i = 0; i < out.t.size(); ++i) output_at[out.t[i]] = i;
  long serving = 0, bad_start = 0, bad_time = 0, bad_state = 0;
  for (const StageCall& call : observer.calls) {
    if (!(call.start.h > 0.0)) continue;  // an auxiliary call that serves no step
    ++serving;
    const auto it = output_at.find(call.start.t);
    if (it == output_at.end()) {
      ++bad_start;
      continue;
    }
    if (call.t < call.start.t - 1e-15 || call.t > call.start.t + call.start.h * (1 + 1e-12)) {
      ++bad_time;
    }
    if (call.t == call.start.t && call.state != out.state[it->second]) ++bad_state;
  }
  std::cout << entry().name << ": " << observer.calls.size() << " evaluations, " << serving
            << " serving a step; step start not an output " << bad_start
            << ", outside [t_n, t_n + h] " << bad_time << ", at t_n but not at y_n " << bad_state
            << "\n";
  EXPECT_GT(serving, 0);
  EXPECT_EQ(bad_start, 0);
  EXPECT_EQ(bad_time, 0);
  EXPECT_EQ(bad_state, 0);
}

// The inclined line (α = 0.5): a start 0.3 off the line with a velocity −0.4 across it is on
// the line, to round-off, after the first step and at every later one (docs/method.md §4.4).
TEST_P(StepperConformance, LinearConstraintMetToRoundOffAfterOneStep) {
  if (!promises().one_step_exact_for_linear_constraints) {
    GTEST_SKIP() << entry().name << " is documented not to be one-step exact";
  }
  const double alpha = 0.5;
  InclinedLine line(1.0, 9.8, alpha);
  const Eigen::Vector2d u(std::cos(alpha), std::sin(alpha)), n(-std::sin(alpha), std::cos(alpha));
  Vector start(4);
  start << u + 0.3 * n, 0.7 * u - 0.4 * n;
  const Outputs out = RunOn(entry(), line, start, 0.01, 0.05, 0.0);
  ASSERT_TRUE(out.summary.ok()) << out.summary.message;
  ASSERT_GE(out.t.size(), 2u);
  EXPECT_GT(out.P[0], 0.29);
  EXPECT_GT(out.V[0], 0.39);
  double P = 0.0, V = 0.0;
  for (size_t i = 1; i < out.t.size(); ++i) P = std::max(P, out.P[i]), V = std::max(V, out.V[i]);
  std::cout << entry().name << ": |P| " << out.P[0] << " -> " << out.P[1] << ", |V| " << out.V[0]
            << " -> " << out.V[1] << "; max over " << out.t.size() - 1 << " steps |P| " << P
            << " |V| " << V << " (expected <= 1e-14)\n";
  EXPECT_LE(P, 1e-14);
  EXPECT_LE(V, 1e-14);
}

// Halving h divides max |P| and max |V| over [0, 2] (the paper's swing from (1, 0) at rest) by
// at least 0.8 · 2^order, order = the declared violation order (docs/method.md §4.2).
TEST_P(StepperConformance, ViolationHasTheOrderOfTheMethod) {
  const int order = promises().violation_order;
  if (order == 0) GTEST_SKIP() << entry().name << " declares no violation order (error control)";
  const double threshold = 0.8 * std::ldexp(1.0, order);
  Pendulum pendulum(1.0, 1.0, 9.8);
  // The coarsest h from which the quotient is in its asymptotic range (order 2: 2^-7).
  const int coarse = order <= 2 ? 7 : order == 3 ? 5 : 4;
  std::cout << entry().name << ": expected violation order " << order
            << ", quotient >= " << threshold << "\n";
  double previous_P = 0.0, previous_V = 0.0;
  const int finest = coarse + (order >= 6 ? 2 : 3);  // above round-off
  for (int e = coarse; e <= finest; ++e) {
    const double h = std::ldexp(1.0, -e);
    const Outputs out = RunOn(entry(), pendulum, State(1.0, 0.0, 0.0, 0.0), h, 2.0, 0.0);
    ASSERT_TRUE(out.summary.ok()) << out.summary.message;
    const double P = *std::max_element(out.P.begin(), out.P.end());
    const double V = *std::max_element(out.V.begin(), out.V.end());
    std::cout << "  h = 2^-" << e << ": max |P| " << P << ", max |V| " << V;
    if (e > coarse) {
      std::cout << ", quotients " << previous_P / P << ", " << previous_V / V;
      EXPECT_GE(previous_P / P, threshold) << "P at h = 2^-" << e;
      EXPECT_GE(previous_V / V, threshold) << "V at h = 2^-" << e;
    }
    std::cout << "\n";
    previous_P = P;
    previous_V = V;
  }
}

// The pendulum started at radius 2 (|P| = 3) and the paper's start (c) x = (1, 0.01),
// y = (1, 0.1): over [0.1, 1] the violations stay within 10× the stepper's consistent level
// (its max from (1, 0) at rest) and below 1 % of the start's (docs/method.md §4.3).
TEST_P(StepperConformance, InconsistentStartIsPulledBack) {
  if (!promises().pulls_back_inconsistent_start) {
    GTEST_SKIP() << entry().name
                 << " does not declare it (the IDA baselines need consistent "
                    "start values)";
  }
  Pendulum pendulum(1.0, 1.0, 9.8);
  const Outputs consistent = RunOn(entry(), pendulum, State(1.0, 0.0, 0.0, 0.0), 0.01, 1.0, 0.01);
  ASSERT_TRUE(consistent.summary.ok()) << consistent.summary.message;
  const double level_P = *std::max_element(consistent.P.begin(), consistent.P.end());
  const double level_V = *std::max_element(consistent.V.begin(), consistent.V.end());
  for (const Vector& start : {State(2.0, 0.0, 0.0, 0.0), State(1.0, 0.01, 1.0, 0.1)}) {
    const Outputs out = RunOn(entry(), pendulum, start, 0.01, 1.0, 0.01);
    ASSERT_TRUE(out.summary.ok()) << out.summary.message;
    double P = 0.0, V = 0.0;
    for (size_t i = 0; i < out.t.size(); ++i) {
      if (out.t[i] >= 0.1) P = std::max(P, out.P[i]), V = std::max(V, out.V[i]);
    }
    std::cout << entry().name << " from (" << start.transpose() << "): |P| " << out.P[0] << ", |V| "
              << out.V[0] << " at t = 0; max over [0.1, 1] |P| " << P << ", |V| " << V
              << "; consistent level |P| " << level_P << ", |V| " << level_V << "\n";
    EXPECT_LE(P, 10.0 * level_P + 1e-13);
    EXPECT_LE(V, 10.0 * level_V + 1e-13);
    EXPECT_LE(P, 0.01 * std::max(out.P[0], out.V[0]));
  }
}

// An implicit method with the constraints at its corrector: every step ends on them (the pendulum
// and the paper's start (c), an output after every step).
TEST_P(StepperConformance, EveryStepEndsOnTheConstraints) {
  const double bound = promises().step_end_violation;
  if (bound == 0.0) GTEST_SKIP() << entry().name << " does not declare it";
  Pendulum pendulum(1.0, 1.0, 9.8);
  for (const Vector& start : {State(1.0, 0.0, 0.0, 0.0), State(0.6, -0.8, 2.0, 1.5)}) {
    const Outputs out = RunOn(entry(), pendulum, start, 0.01, 2.0, 0.0);
    ASSERT_TRUE(out.summary.ok()) << out.summary.message;
    const double P = *std::max_element(out.P.begin() + 1, out.P.end());
    const double V = *std::max_element(out.V.begin() + 1, out.V.end());
    std::cout << entry().name << ": " << out.summary.steps << " steps, max |P| " << P
              << ", max |V| " << V << " after a step (declared bound " << bound << ")\n";
    EXPECT_LE(P, bound);
    EXPECT_LE(V, bound);
  }
}

#ifndef DLM_NO_ALLOCATION_COUNTER
// The heap is not touched between the outputs after steps 2 and 12 (the output callback itself
// allocates nothing).
TEST_P(StepperConformance, StepsAllocateNothing) {
  if (!promises().allocation_free_steps) GTEST_SKIP() << entry().name << " does not declare it";
  Pendulum pendulum(1.0, 1.0, 9.8);
  StepperSetup setup = entry().make(pendulum, MultiplierOptions(), 0.01);
  long allocations = -1;
  const RunSummary summary = setup.stepper->Run(
      0.0, State(1.0, 0.0, 0.0, 0.0), 0.2, 0.0, [&](long step, double, const double*) {
        if (step == 2) testing::StartCountingAllocations();
        if (step == 12) allocations = testing::StopCountingAllocations();
      });
  ASSERT_TRUE(summary.ok()) << summary.message;
  std::cout << entry().name << ": " << allocations << " allocations in 10 steps\n";
  EXPECT_EQ(allocations, 0);
}
#endif

// A pendulum whose forces fail from t = 0.05 on: the run stops there and the summary carries
// the failure's message.
class FailingPendulum : public Pendulum {
 public:
  FailingPendulum() : Pendulum(1.0, 1.0, 9.8) {}
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override {
    if (t > 0.05) throw Error(ReturnCode::kCallbackFailed, "the test's forces fail after 0.05");
    Pendulum::Forces(t, x, y, f);
  }
};

TEST_P(StepperConformance, FailingCallbackStopsTheRunWithItsMessage) {
  if (!promises().reports_callback_failures) GTEST_SKIP() << entry().name << " does not";
  FailingPendulum model;
  const Outputs out = RunOn(entry(), model, State(1.0, 0.0, 0.0, 0.0), 0.01, 1.0, 0.01);
  std::cout << entry().name << ": " << ToString(out.summary.status) << ": " << out.summary.message
            << "\n";
  EXPECT_FALSE(out.summary.ok());
  EXPECT_NE(out.summary.message.find("the test's forces fail after 0.05"), std::string::npos)
      << out.summary.message;
  EXPECT_LT(out.summary.t_final, 0.2);
  EXPECT_LE(out.t.back(), 0.2);
}

// wall_seconds (run_clock.h) counts the integration and leaves the output callbacks out, for
// every stepper: it is positive and at most the time around Run minus the time spent inside
// the callbacks (each sleeps 2 ms), both measured here on the same clock.
TEST_P(StepperConformance, WallSecondsLeaveTheOutputCallbacksOut) {
  using Clock = std::chrono::steady_clock;
  Pendulum pendulum(1.0, 1.0, 9.8);
  StepperSetup setup = entry().make(pendulum, MultiplierOptions(), 0.01);
  double inside = 0.0;
  long outputs = 0;
  const Clock::time_point before = Clock::now();
  const RunSummary summary = setup.stepper->Run(
      0.0, State(1.0, 0.0, 0.0, 0.0), 0.2, 0.05, [&](long, double, const double*) {
        const Clock::time_point in = Clock::now();
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        inside += std::chrono::duration<double>(Clock::now() - in).count();
        ++outputs;
      });
  const double around = std::chrono::duration<double>(Clock::now() - before).count();
  ASSERT_TRUE(summary.ok()) << summary.message;
  std::cout << entry().name << ": wall_seconds " << summary.wall_seconds << ", around Run "
            << around << ", inside " << outputs << " outputs " << inside << "\n";
  EXPECT_GT(summary.wall_seconds, 0.0);
  EXPECT_LE(summary.wall_seconds, around - inside);
  EXPECT_GE(outputs, 5);
}

// Every stepper keeps at least the promise every stepper makes, and its name says what it is.
TEST_P(StepperConformance, DeclaresItsPromises) {
  const StepperPromises p = promises();
  std::cout << entry().name << ": stages see their step start " << p.stages_see_their_step_start
            << ", one-step exact " << p.one_step_exact_for_linear_constraints
            << ", violation order " << p.violation_order << ", pulls back "
            << p.pulls_back_inconsistent_start << ", allocation-free " << p.allocation_free_steps
            << ", reports failures " << p.reports_callback_failures << ", step-end violation "
            << p.step_end_violation << "\n";
  EXPECT_TRUE(p.reports_callback_failures);
  EXPECT_GE(p.violation_order, 0);
}

// The seam's own contract: names round-trip, options are checked naming the field, fixed steps
// refuse a t_end or output interval that is not a whole multiple of h.
TEST(StepperSeam, KindsOptionsAndWholeMultiples) {
  for (const std::string& name : StepperKindNames()) {
    StepperKind kind;
    ASSERT_TRUE(FromString(name, &kind)) << name;
    EXPECT_EQ(name, ToString(kind));
  }
  StepperKind kind = StepperKind::kCvodeAdams;
  EXPECT_FALSE(FromString("rk4", &kind));
  EXPECT_EQ(kind, StepperKind::kCvodeAdams);

  StepperOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.h = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("step size"), std::string::npos) << why;
  o.kind = StepperKind::kErkAdaptive;  // h is not used by the adaptive kind
  o.method = "rk4";                    // … but it needs an embedded table
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("embedded"), std::string::npos) << why;

  Pendulum pendulum(1.0, 1.0, 9.8);
  MechanicalRhs rhs(pendulum, MultiplierOptions());
  StepperOptions fixed;
  fixed.h = 0.01;
  std::unique_ptr<Stepper> stepper = MakeStepper(&rhs, fixed);
  for (const auto& [t_end, every] : {std::pair<double, double>{1.005, 0.01}, {1.0, 0.015}}) {
    try {
      stepper->Run(0.0, State(1.0, 0.0, 0.0, 0.0), t_end, every, nullptr);
      ADD_FAILURE() << "t_end " << t_end << ", output_every " << every << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ReturnCode::kIllInput);
      EXPECT_NE(std::string(e.what()).find("whole multiple"), std::string::npos) << e.what();
    }
  }
  StepperOptions bad;
  bad.method = "no-such-table";
  EXPECT_THROW(MakeStepper(&rhs, bad), Error);
}

INSTANTIATE_TEST_SUITE_P(Registered, StepperConformance,
                         ::testing::Range<size_t>(0, RegisteredSteppers().size()),
                         [](const ::testing::TestParamInfo<size_t>& param_info) {
                           return RegisteredSteppers()[param_info.param].name;
                         });

// ---------------------------------------------------------------------------------------------
// The drivers' own detail of the stage promise, beyond what the registry-wide test above checks
// (moved here from step_hook_test, adaptive_erk_test and cvode_adams_test): the exact stage
// times and counts of fixed ERK steps, the attempts and rejections of the adaptive driver, the
// classification of every CVODE call.

struct FixedStageCall {
  double t;
  std::vector<double> state;
  double start_t;
  double start_h;
};

class FixedStageRecorder : public StageObserver {
 public:
  void OnStage(double t, const double* state, const double*, const StepStart& start) override {
    calls.push_back({t, std::vector<double>(state, state + 4), start.t, start.h});
  }
  std::vector<FixedStageCall> calls;
};

class FixedStepStages : public ::testing::TestWithParam<const char*> {};

TEST_P(FixedStepStages, StageZeroOncePerStepAtStepStartAndStagesSeeStartAndH) {
  const std::string method = GetParam();
  internal::ButcherTableHandle table = MakeButcherTable(method);
  const int stages = table->stages;
  const double h = 0.01;
  const long steps = 40;

  Pendulum pendulum(1.0, 1.0, 9.8);
  MechanicalRhs rhs(pendulum, MultiplierOptions());
  StepperOptions options;  // through the seam
  options.kind = StepperKind::kErkFixed;
  options.method = method;
  options.h = h;
  std::unique_ptr<Stepper> driver = MakeStepper(&rhs, options);
  FixedStageRecorder observer;
  driver->set_observer(&observer);
  std::vector<std::vector<double>> step_states;  // y_n after each step n (and y_0)
  std::vector<double> step_times;
  Vector start(4);
  start << 0.6, -0.8, 1.2, 0.9;
  const RunSummary summary =
      driver->Run(0.0, start, steps * h, h, [&](long, double t, const double* s) {
        step_states.emplace_back(s, s + 4);
        step_times.push_back(t);
      });
  ASSERT_TRUE(summary.ok()) << summary.message;
  ASSERT_EQ(static_cast<long>(step_states.size()), steps + 1);

  // Every call belongs to the step whose start it sees: start.h == h, t = t_n + c_i h.
  std::vector<int> stage_zero_calls(steps + 1, 0);
  for (const FixedStageCall& call : observer.calls) {
    EXPECT_EQ(call.start_h, h) << method << " at t = " << call.t;
    const long n = std::lround(call.start_t / h);
    ASSERT_GE(n, 0);
    ASSERT_LE(n, steps);
    EXPECT_EQ(call.start_t, step_times[n]) << "the step start is ERKStep's t_n";
    bool on_node = false;
    for (int i = 0; i < stages; ++i) {
      on_node |= std::abs(call.t - (call.start_t + table->c[i] * h)) <= 1e-12;
    }
    EXPECT_TRUE(on_node) << method << ": t = " << call.t << " is no stage time of the step "
                         << "starting at " << call.start_t;
    if (call.t == call.start_t) {
      ++stage_zero_calls[n];
      // Stage 0 is evaluated at exactly (t_n, y_n), bit for bit.
      EXPECT_EQ(call.state, step_states[n])
          << method << ": stage 0 of step " << n << " is not at y_n";
    }
  }
  int wrong = 0;
  for (long n = 0; n <= steps; ++n) wrong += stage_zero_calls[n] != 1;
  std::cout << method << ": " << observer.calls.size() << " RHS calls for " << steps << " steps of "
            << stages << " stages; steps whose stage 0 was not evaluated "
            << "exactly once: " << wrong << "\n";
  EXPECT_EQ(wrong, 0);
  // s stages per step, plus stage 0 of the step after the last (evaluated at its end).
  EXPECT_EQ(static_cast<long>(observer.calls.size()), steps * stages + 1);
  EXPECT_EQ(summary.rhs_evals, steps * stages + 1);
}

INSTANTIATE_TEST_SUITE_P(Methods, FixedStepStages,
                         ::testing::Values("euler", "heun", "rk4", "merson",
                                           "ARKODE_HEUN_EULER_2_1_2",
                                           "ARKODE_BOGACKI_SHAMPINE_4_2_3",
                                           "ARKODE_DORMAND_PRINCE_7_4_5", "ARKODE_VERNER_8_5_6"));

// One RHS evaluation as the adaptive driver's observer saw it.
struct AdaptiveStageCall {
  double t;
  std::vector<double> state;
  double start_t;
  double start_h;
  double inverse_step;  // 0: compensation suspended (an evaluation that serves no step)
};

class AdaptiveStageRecorder : public StageObserver {
 public:
  explicit AdaptiveStageRecorder(const SteppedRhs* rhs) : rhs_(rhs) {}
  void OnStage(double t, const double* state, const double*, const StepStart& start) override {
    calls.push_back({t, std::vector<double>(state, state + rhs_->state_size()), start.t, start.h,
                     rhs_->inverse_step()});
  }
  std::vector<AdaptiveStageCall> calls;

 private:
  const SteppedRhs* rhs_;
};

class AdaptiveStepStages : public ::testing::TestWithParam<const char*> {};

// Every evaluation is either a stage of a step attempt — at t_n + c_i h with the step start
// (t_n, h) of that attempt, stage 0 at exactly y_n — or serves no step (compensation suspended:
// one at the end of each rejected attempt). The attempts from each t_n are the rejected ones,
// then the accepted one, whose h is the step ERKStep took (t_{n+1} = t_n + h).
// Longer than ~80 lines: it reconstructs every attempt (rejected and accepted) from the recorded
// samples and checks each stage against it; the reconstruction and the checks read together.
TEST_P(AdaptiveStepStages, EveryStageSeesTheStepItServesAlsoAfterRejections) {
  const std::string method = GetParam();
  internal::ButcherTableHandle table = MakeButcherTable(method);
  const int s = table->stages;
  Pendulum pendulum(1.0, 1.0, 9.8);
  MechanicalRhs rhs(pendulum, MultiplierOptions());
  AdaptiveStageRecorder run_observer(&rhs);
  AdaptiveStepOptions options;
  options.method = method;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  options.initial_step = 0.3;  // far too large: the first attempts are rejected
  const double t_end = 1.0;
  ErkAdaptiveDriver adaptive(&rhs, options);  // initial_step is not a StepperOptions field
  Stepper& driver = adaptive;                 // the rest through the seam
  driver.set_observer(&run_observer);
  std::vector<double> step_t;
  std::vector<std::vector<double>> step_y;
  const RunSummary summary =
      driver.Run(0.0, State(0.6, -0.8, 1.2, 0.9), t_end, 0.0, [&](long, double t, const double* y) {
        step_t.push_back(t);
        step_y.emplace_back(y, y + 4);
      });
  ASSERT_TRUE(summary.ok()) << summary.message;
  ASSERT_EQ(static_cast<long>(step_t.size()), summary.steps + 1);

  struct Attempt {
    double t_n, h;
    int calls;
  };
  std::vector<Attempt> attempts;
  long no_step_calls = 0;
  int bad_time = 0, bad_stage0 = 0;
  for (const AdaptiveStageCall& call : run_observer.calls) {
    if (call.inverse_step == 0.0) {
      ++no_step_calls;
      continue;
    }
    EXPECT_EQ(call.inverse_step, 1.0 / call.start_h);
    if (attempts.empty() || attempts.back().calls == s || attempts.back().t_n != call.start_t ||
        attempts.back().h != call.start_h) {
      attempts.push_back({call.start_t, call.start_h, 0});
    }
    Attempt& a = attempts.back();
    // ERKStep's stage time is t_n + c_i h, with its own h: equal bit for bit iff h is the same.
    if (call.t != a.t_n + table->c[a.calls] * a.h) ++bad_time;
    if (a.calls == 0) {
      const auto it = std::find(step_t.begin(), step_t.end(), a.t_n);
      if (it == step_t.end() || call.state != step_y[it - step_t.begin()]) ++bad_stage0;
    }
    ++a.calls;
  }
  // The last attempt is stage 0 of the step after t_end, evaluated at the end of the last step.
  ASSERT_FALSE(attempts.empty());
  EXPECT_EQ(attempts.back().calls, 1);
  EXPECT_EQ(attempts.back().t_n, t_end);
  attempts.pop_back();

  int incomplete = 0, wrong_step = 0;
  long rejected = 0;
  size_t a = 0;
  for (size_t n = 0; n + 1 < step_t.size(); ++n) {
    // The attempts from t_n: all but the last rejected, the last one the step taken.
    size_t first = a;
    while (a < attempts.size() && attempts[a].t_n == step_t[n]) ++a;
    ASSERT_GT(a, first) << "no attempt from t = " << step_t[n];
    for (size_t k = first; k < a; ++k) incomplete += attempts[k].calls != s;
    rejected += static_cast<long>(a - first) - 1;
    wrong_step += step_t[n] + attempts[a - 1].h != step_t[n + 1];
  }
  EXPECT_EQ(a, attempts.size());
  std::cout << method << ": " << summary.steps << " steps, " << summary.rejected_steps
            << " rejected (observed " << rejected << "), " << run_observer.calls.size()
            << " evaluations observed, " << summary.rhs_evals << " counted, " << no_step_calls
            << " serving no step; wrong stage times " << bad_time << ", stage 0 not at y_n "
            << bad_stage0 << ", incomplete attempts " << incomplete
            << ", accepted h not the step taken " << wrong_step << "\n";
  EXPECT_EQ(bad_time, 0);
  EXPECT_EQ(bad_stage0, 0);
  EXPECT_EQ(incomplete, 0);
  EXPECT_EQ(wrong_step, 0);
  EXPECT_GT(summary.rejected_steps, 0) << "the test must exercise rejections";
  EXPECT_EQ(rejected, summary.rejected_steps);
  EXPECT_EQ(no_step_calls, summary.rejected_steps);  // initial step given: no estimate
  EXPECT_EQ(static_cast<long>(run_observer.calls.size()), summary.rhs_evals);
  EXPECT_EQ(summary.rhs_evals,
            s * (summary.steps + summary.rejected_steps) + 1 + summary.rejected_steps);
}

INSTANTIATE_TEST_SUITE_P(EmbeddedMethods, AdaptiveStepStages,
                         ::testing::Values("merson", "ARKODE_DORMAND_PRINCE_7_4_5",
                                           "ARKODE_BOGACKI_SHAMPINE_4_2_3"));

// One output of a CVODE Adams run: time, state and P, C y − d there.
struct Sample {
  double t;
  std::vector<double> state;
  double P;
  double V;
};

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
// Longer than ~80 lines: CVODE's own history (steps, orders, step starts) is recorded and each
// RHS call checked against the step start it must serve, in one pass over the run.
TEST(CvodeAdamsStages, EveryCallServesTheRecordedStepStart) {
  const double rtol = 1e-8, t_end = 20.0;
  const Vector start = State(1.0, 0.0, 0.0, 0.0);
  Pendulum pendulum(1.0, 1.0, 9.8);
  MechanicalRhs rhs(pendulum, MultiplierOptions());
  for (double output_every : {0.0, 0.25}) {
    std::vector<Sample> samples;
    CallRecorder recorder(&rhs, &samples);
    StepperOptions options;  // through the seam; the driver's own statistics below
    options.kind = StepperKind::kCvodeAdams;
    options.rtol = rtol;
    options.atol = 1e-2 * rtol;
    std::unique_ptr<Stepper> stepper = MakeStepper(&rhs, options);
    const auto& driver = dynamic_cast<const CvodeAdamsDriver&>(*stepper);
    stepper->set_observer(&recorder);
    Vector P(1), V(1);
    const RunSummary summary =
        stepper->Run(0.0, start, t_end, output_every, [&](long, double t, const double* state) {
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

}  // namespace
}  // namespace dlm
