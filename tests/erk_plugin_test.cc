// SPDX-License-Identifier: BSD-3-Clause
// Tests of ErkPlugin, dlm inside an existing ERKStep program: with fixed steps it reproduces the
// stepping layer of ErkFixedStepDriver bit for bit; the user's user data and post-process
// function keep working; with ERKStep's own adaptive steps the violation stays bounded.
#include "dlm/erk_plugin.h"

#include <gtest/gtest.h>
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
#include "support/erk_program.h"

namespace dlm {
namespace {

struct UserData {
  double g = 9.8;
  long postprocess_calls = 0;
};

constexpr ARKRhsFn FreeFall = testing::FreeFall<UserData>;

int CountCalls(double, N_Vector, void* user_data) {
  ++static_cast<UserData*>(user_data)->postprocess_calls;
  return 0;
}

// A user's ERKStep set-up: table `method`, fixed step h (0: adaptive with tolerances).
struct UserProgram : testing::ErkProgram {
  UserData data;

  UserProgram(const std::string& method, double h, double rtol)
      : ErkProgram(FreeFall, method, h, rtol) {
    if (h <= 0.0) sun::erk::SetMaxNumSteps(mem.get(), 1000000);
    sun::erk::SetUserData(mem.get(), &data);
    sun::erk::SetPostprocessStepFn(mem.get(), CountCalls);
  }
};

TEST(ErkPlugin, FixedStepsReproduceTheSteppingLayerBitForBit) {
  const double h = 0.01;
  const long steps = 300;
  for (const char* method : {"merson", "rk4", "ARKODE_DORMAND_PRINCE_7_4_5"}) {
    UserProgram user(method, h, 0.0);
    Pendulum rod(1.0, 1.0, 9.8);
    ErkPlugin plugin(rod);
    ASSERT_EQ(plugin.Attach(user.mem.get(), FreeFall, &user.data, CountCalls, 0.0, user.y.get(),
                            h),
              0)
        << plugin.last_error();
    std::vector<std::vector<double>> plugin_states;
    double t = 0.0;
    for (long k = 0; k < steps; ++k) {
      ASSERT_GE(sun::erk::Evolve(user.mem.get(), 10.0, user.y.get(), &t, ARK_ONE_STEP), 0);
      plugin_states.emplace_back(user.state(), user.state() + 4);
    }

    Pendulum pendulum(1.0, 1.0, 9.8);
    MechanicalRhs rhs(pendulum, MultiplierOptions());
    FixedStepOptions options;
    options.method = method;
    options.h = h;
    ErkFixedStepDriver driver(&rhs, options);
    Vector start(4);
    start << 1.0, 0.0, 0.0, 0.0;
    long mismatches = 0;
    driver.Run(0.0, start, steps, 1, [&](long step, double, const double* s) {
      if (step > 0) mismatches += std::vector<double>(s, s + 4) != plugin_states[step - 1];
    });
    std::cout << method << ": " << mismatches << " of " << steps
              << " steps differ from the stepping layer; user post-process calls "
              << user.data.postprocess_calls << "\n";
    EXPECT_EQ(mismatches, 0) << method;
    EXPECT_EQ(user.data.postprocess_calls, steps) << "the user's post-process function is chained";
    EXPECT_EQ(plugin.counters().step_starts, steps + 1);
  }
}

TEST(ErkPlugin, AdaptiveStepsKeepTheViolationBounded) {
  for (const char* method : {"merson", "ARKODE_DORMAND_PRINCE_7_4_5"}) {
    UserProgram user(method, 0.0, 1e-8);
    Pendulum rod(1.0, 1.0, 9.8);
    ErkPlugin plugin(rod);
    ASSERT_EQ(plugin.Attach(user.mem.get(), FreeFall, &user.data, CountCalls, 0.0, user.y.get(),
                            0.0),
              0);
    double early = 0.0, late = 0.0, t = 0.0;
    while (t < 240.0) {
      ASSERT_GE(sun::erk::Evolve(user.mem.get(), 240.0, user.y.get(), &t, ARK_ONE_STEP), 0)
          << plugin.last_error();
      const double* s = user.state();
      const double P = std::abs(s[0] * s[0] + s[1] * s[1] - 1.0);
      if (t < 24.0) early = std::max(early, P);
      if (t > 216.0) late = std::max(late, P);
    }
    long steps = 0;
    sun::erk::GetNumSteps(user.mem.get(), &steps);
    std::cout << method << " adaptive, rtol 1e-8: " << steps << " steps, max |P| first 24 s "
              << early << ", last 24 s " << late << "\n";
    EXPECT_LT(early, 1e-6);
    EXPECT_LT(late, 2.0 * early + 1e-12);
    EXPECT_EQ(user.data.postprocess_calls, steps);
  }
}

TEST(ErkPlugin, AttachRefusesAStateOfTheWrongSize) {
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y(N_VNew_Serial(3, ctx.get()));
  N_VConst(0.0, y.get());
  internal::ErkStepHandle mem(ERKStepCreate(FreeFall, 0.0, y.get(), ctx.get()));
  Pendulum rod(1.0, 1.0, 9.8);
  ErkPlugin plugin(rod);
  EXPECT_LT(plugin.Attach(mem.get(), FreeFall, nullptr, nullptr, 0.0, y.get(), 0.01), 0);
  EXPECT_NE(plugin.last_error().find("expects 4"), std::string::npos) << plugin.last_error();
}

}  // namespace
}  // namespace dlm
