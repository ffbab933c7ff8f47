// SPDX-License-Identifier: BSD-3-Clause
// Tests of the version layer (adapters/dlm/internal/sundials_compat.h) on the SUNDIALS of the
// build: the contexts dlm owns keep standard output clean (SUNDIALS 7 writes its warnings there
// by default) and keep SUNDIALS' error text for dlm's messages instead of printing it, and the
// tables whose last stage ERKStep reuses as the next stage 0 are the ones the layer names.
#include "dlm/internal/sundials_compat.h"

#include <arkode/arkode_erkstep.h>
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>

#include <cstdio>
#include <iostream>
#include <string>

#include "dlm/internal/butcher_tables.h"
#include "dlm/internal/sundials_handles.h"

namespace dlm {
namespace {

int Zero(sunrealtype, N_Vector, N_Vector ydot, void*) {
  N_VConst(0.0, ydot);
  return 0;
}

// "t + h = t on the next step" is a warning of ARKODE (ARK_WARNING): on 6.4 it reaches the
// error handler, which drops it; on 7.x it goes through the context's SUNLogger.
TEST(SundialsCompat, WarningsOfOwnedContextsStayOffStandardOutput) {
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y(N_VNew_Serial(1, ctx.get()));
  N_VConst(1.0, y.get());
  internal::ErkStepHandle mem(ERKStepCreate(Zero, 1.0, y.get(), ctx.get()));
  std::string message;
  ASSERT_EQ(sun::KeepArkodeErrors(ctx.get(), mem.get(), &message), 0);
  ASSERT_EQ(sun::erk::SetFixedStep(mem.get(), 1e-20), 0);
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  double t = 0.0;
  const int flag = sun::erk::Evolve(mem.get(), 2.0, y.get(), &t, ARK_ONE_STEP);
  std::fflush(nullptr);
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  std::cout << "SUNDIALS " << sun::kMajorVersion << ": flag " << flag << ", stdout '" << out
            << "', stderr '" << err << "'\n";
  EXPECT_GE(flag, 0);
  EXPECT_EQ(out, "");
  if (sun::kMajorVersion >= 7) {
    EXPECT_NE(err.find("t + h = t"), std::string::npos) << err;
  }
}

// An error of a set-up call: its text is kept for dlm's message and nothing is printed.
TEST(SundialsCompat, ErrorTextOfOwnedContextsIsKeptNotPrinted) {
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y(N_VNew_Serial(1, ctx.get()));
  N_VConst(1.0, y.get());
  internal::ErkStepHandle mem(ERKStepCreate(Zero, 0.0, y.get(), ctx.get()));
  std::string message;
  ASSERT_EQ(sun::KeepArkodeErrors(ctx.get(), mem.get(), &message), 0);
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const int flag = sun::erk::SStolerances(mem.get(), -1.0, 1e-8);
  std::fflush(nullptr);
  const std::string printed =
      ::testing::internal::GetCapturedStdout() + ::testing::internal::GetCapturedStderr();
  std::cout << "flag " << flag << ", kept '" << message << "', printed '" << printed << "'\n";
  EXPECT_LT(flag, 0);
  EXPECT_NE(message.find("SStolerances: "), std::string::npos) << message;
  EXPECT_NE(message.find("tol < 0"), std::string::npos) << message;  // "rtol", "reltol"
  EXPECT_EQ(printed, "");
}

// SUNDIALS 7 copies the last stage into the next stage 0 for b = last row of A; 6.4 never does
// once a post-process function is set (docs/sundials.md "SUNDIALS 7.1.1").
TEST(SundialsCompat, StifflyAccurateTablesAreTheReusedOnesOnSeven) {
  const bool seven = sun::kMajorVersion >= 7;
  for (const char* fsal : {"ARKODE_BOGACKI_SHAMPINE_4_2_3", "ARKODE_DORMAND_PRINCE_7_4_5"}) {
    EXPECT_EQ(sun::ReusesLastStage(MakeButcherTable(fsal).get()), seven) << fsal;
  }
  for (const char* other : {"euler", "heun", "rk4", "merson", "ARKODE_ZONNEVELD_5_3_4"}) {
    EXPECT_FALSE(sun::ReusesLastStage(MakeButcherTable(other).get())) << other;
  }
}

}  // namespace
}  // namespace dlm
