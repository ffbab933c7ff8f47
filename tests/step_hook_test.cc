// SPDX-License-Identifier: BSD-3-Clause
// Tests of the stepping layer on ERKStep (StepHook through ErkFixedStepDriver). Classical RK4
// through the layer must keep order 4 on a plain ODE. (What each RHS evaluation sees — stage 0
// exactly once per step at the recorded step start, every other stage with that start and h —
// is checked for every stepper in stepper_conformance_test.cc.)
#include "dlm/internal/step_hook.h"

#include <gtest/gtest.h>

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>

#include <cmath>
#include <iostream>
#include <vector>

#include "dlm/internal/butcher_tables.h"
#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/internal/mechanical_rhs.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/internal/sundials_handles.h"
#include "problems/pendulum.h"
#include "support/test_models.h"

namespace dlm {
namespace {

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
// (upstream issue #311, fixed in 6.7.0): SUNDIALS 7 keeps order 4 (docs/sundials.md "Bug #311").
// If this test fails, the installed SUNDIALS does not behave as its version says; the layer's
// workaround stays harmless either way.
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
  sun::erk::SetFixedStep(mem.get(), h);
  const long steps = std::lround(5.0 / h);
  double t = 0.0;
  for (long i = 0; i < steps; ++i) sun::erk::Evolve(mem.get(), 5.0, y.get(), &t, ARK_ONE_STEP);
  return std::abs(N_VGetArrayPointer(y.get())[0] - std::cos(10.0));
}

TEST(StepHook, Sundials641CorruptsRk4WithoutThePostprocessFunction) {
  const double q = PlainErkStepRk4Error(0.01) / PlainErkStepRk4Error(0.005);
  std::cout << "plain ERKStep rk4 without post-process function on SUNDIALS "
            << sun::kMajorVersion << ": quotient " << q << " (order 3 gives 8, order 4 gives 16)\n";
  if (sun::kMajorVersion < 7) {
    EXPECT_LT(q, 11.0);  // the bug
  } else {
    EXPECT_GT(q, 13.0);  // fixed
  }
}

}  // namespace
}  // namespace dlm
