// Tests of the stepping layer on ERKStep (StepHook through ErkFixedStepDriver): what each RHS
// evaluation sees. These catch what order tests cannot (docs/sundials.md "Bug #311"): Merson keeps
// a measured order of 4 even with SUNDIALS 6.4.1's stage-0 copy, so we check that stage 0 is
// evaluated exactly once per step, at the recorded step start, and that every other stage sees
// that step start and h. Classical RK4 through the layer must keep order 4 on a plain ODE.
#include "dlm/step_hook.h"

#include <gtest/gtest.h>

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>

#include <cmath>
#include <iostream>
#include <vector>

#include "dlm/butcher_tables.h"
#include "dlm/erk_fixed_step_driver.h"
#include "dlm/mechanical_rhs.h"
#include "problems/pendulum.h"
#include "support/test_models.h"

namespace dlm {
namespace {

struct StageCall {
  double t;
  std::vector<double> state;
  double start_t;
  double start_h;
};

class RecordingObserver : public StageObserver {
 public:
  void OnStage(double t, const double* state, const double*, const StepStart& start) override {
    calls.push_back({t, std::vector<double>(state, state + 4), start.t, start.h});
  }
  std::vector<StageCall> calls;
};

class StageTimesTest : public ::testing::TestWithParam<const char*> {};

TEST_P(StageTimesTest, StageZeroOncePerStepAtStepStartAndStagesSeeStartAndH) {
  const std::string method = GetParam();
  internal::ButcherTableHandle table = MakeButcherTable(method);
  const int stages = table->stages;
  const double h = 0.01;
  const long steps = 40;

  Pendulum pendulum(1.0, 1.0, 9.8);
  MechanicalRhs rhs(pendulum, MultiplierOptions());
  FixedStepOptions options;
  options.method = method;
  options.h = h;
  ErkFixedStepDriver driver(&rhs, options);
  RecordingObserver observer;
  driver.set_observer(&observer);
  std::vector<std::vector<double>> step_states;  // y_n after each step n (and y_0)
  std::vector<double> step_times;
  Vector start(4);
  start << 0.6, -0.8, 1.2, 0.9;
  const RunSummary summary = driver.Run(0.0, start, steps, 1, [&](long, double t, const double* s) {
    step_states.emplace_back(s, s + 4);
    step_times.push_back(t);
  });
  ASSERT_TRUE(summary.ok()) << summary.message;
  ASSERT_EQ(static_cast<long>(step_states.size()), steps + 1);

  // Every call belongs to the step whose start it sees: start.h == h, t = t_n + c_i h.
  std::vector<int> stage_zero_calls(steps + 1, 0);
  for (const StageCall& call : observer.calls) {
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
      EXPECT_EQ(call.state, step_states[n]) << method << ": stage 0 of step " << n
                                            << " is not at y_n";
    }
  }
  int wrong = 0;
  for (long n = 0; n <= steps; ++n) wrong += stage_zero_calls[n] != 1;
  std::cout << method << ": " << observer.calls.size() << " RHS calls for " << steps
            << " steps of " << stages << " stages; steps whose stage 0 was not evaluated "
            << "exactly once: " << wrong << "\n";
  EXPECT_EQ(wrong, 0);
  // s stages per step, plus stage 0 of the step after the last (evaluated at its end).
  EXPECT_EQ(static_cast<long>(observer.calls.size()), steps * stages + 1);
  EXPECT_EQ(summary.rhs_evals, steps * stages + 1);
}

INSTANTIATE_TEST_SUITE_P(Methods, StageTimesTest,
                         ::testing::Values("euler", "heun", "rk4", "merson",
                                           "ARKODE_HEUN_EULER_2_1_2",
                                           "ARKODE_BOGACKI_SHAMPINE_4_2_3",
                                           "ARKODE_DORMAND_PRINCE_7_4_5",
                                           "ARKODE_VERNER_8_5_6"));

// The error of the harmonic oscillator (ω = 2, x0 = 1 at rest) at t = 5 for step h.
double OscillatorError(const std::string& method, double h) {
  testing::HarmonicOscillator oscillator(2.0);
  MechanicalRhs rhs(oscillator, MultiplierOptions());
  FixedStepOptions options;
  options.method = method;
  options.h = h;
  ErkFixedStepDriver driver(&rhs, options);
  const long steps = std::lround(5.0 / h);
  Vector start(2);
  start << 1.0, 0.0;
  double x_end = 0.0;
  const RunSummary summary =
      driver.Run(0.0, start, steps, steps, [&](long, double, const double* s) { x_end = s[0]; });
  EXPECT_TRUE(summary.ok()) << summary.message;
  return std::abs(x_end - std::cos(2.0 * 5.0));
}

// Expected order 4 for rk4 and merson, 2 for heun (SUNDIALS 6.4.1 without the workaround gives
// rk4 order 3: the quotient would be about 8).
TEST(StepHook, PlainOdeKeepsTheOrderOfTheMethod) {
  const struct {
    const char* method;
    int order;
  } cases[] = {{"euler", 1}, {"heun", 2}, {"rk4", 4}, {"merson", 4}};
  for (const auto& c : cases) {
    const double e1 = OscillatorError(c.method, 0.01);
    const double e2 = OscillatorError(c.method, 0.005);
    const double q = e1 / e2;
    std::cout << c.method << ": error(h=0.01) = " << e1 << ", error(h=0.005) = " << e2
              << ", quotient " << q << " (order " << c.order << " predicts "
              << std::pow(2.0, c.order) << ")\n";
    EXPECT_GT(q, 0.85 * std::pow(2.0, c.order)) << c.method;
    EXPECT_LT(q, 1.15 * std::pow(2.0, c.order)) << c.method;
  }
}

// Documents why the layer sets a post-process-step function: plain ERKStep 6.4.1 in fixed steps
// with the classical RK4 table (c_4 = 1) and NO post-process function drops to order 3
// (upstream issue #311, fixed in 6.7.0). If this test fails, the installed SUNDIALS no longer has
// the bug; the layer's workaround stays harmless.
int OscillatorRhs(double, N_Vector y, N_Vector ydot, void*) {
  const double* s = N_VGetArrayPointer(y);
  double* d = N_VGetArrayPointer(ydot);
  d[0] = s[1];
  d[1] = -4.0 * s[0];
  return 0;
}

double PlainErkStepRk4Error(double h) {
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y(N_VNew_Serial(2, ctx.get()));
  N_VGetArrayPointer(y.get())[0] = 1.0;
  N_VGetArrayPointer(y.get())[1] = 0.0;
  internal::ErkStepHandle mem(ERKStepCreate(OscillatorRhs, 0.0, y.get(), ctx.get()));
  internal::ButcherTableHandle table = MakeButcherTable("rk4");
  ERKStepSetTable(mem.get(), table.get());
  ERKStepSetFixedStep(mem.get(), h);
  const long steps = std::lround(5.0 / h);
  double t = 0.0;
  for (long i = 0; i < steps; ++i) ERKStepEvolve(mem.get(), 5.0, y.get(), &t, ARK_ONE_STEP);
  return std::abs(N_VGetArrayPointer(y.get())[0] - std::cos(10.0));
}

TEST(StepHook, Sundials641CorruptsRk4WithoutThePostprocessFunction) {
  const double q = PlainErkStepRk4Error(0.01) / PlainErkStepRk4Error(0.005);
  std::cout << "plain ERKStep rk4 without post-process function: quotient " << q
            << " (order 3 gives 8, order 4 gives 16)\n";
  EXPECT_LT(q, 11.0);
}

}  // namespace
}  // namespace dlm
