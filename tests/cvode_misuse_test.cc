// SPDX-License-Identifier: BSD-3-Clause
// A user's mistakes with the CVODE plugin never crash and never pass silently: each gives CVODE a
// failure and DLMGetLastErrorMessage a message that names the cause, or works. Run under the sanitizers too (no freed memory read).
// The program is C API code on the rod pendulum of the C examples (c_rod_model.h).
#include <cvode/cvode.h>
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <iostream>
#include <string>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#define DLM_LSAN_DISABLE() __lsan_disable()
#define DLM_LSAN_ENABLE() __lsan_enable()
#else
#define DLM_LSAN_DISABLE()
#define DLM_LSAN_ENABLE()
#endif

#include "../adapters/examples/c_rod_model.h"
#include "dlm/dlm_c.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/internal/sundials_handles.h"

namespace dlm {
namespace {

bool Contains(const char* text, const std::string& part) {
  return std::string(text).find(part) != std::string::npos;
}

// A CVODE program on the rod: its memory (BDF + dense Newton, or Adams + fixed point is not
// needed here), the state at rest on the circle, dlm attached by DLMCVodeInit.
struct Program {
  explicit Program(int lmm = CV_BDF) : ctx(internal::MakeContext()) {
    y.reset(N_VNew_Serial(4, ctx.get()));
    Start(N_VGetArrayPointer(y.get()));
    EXPECT_EQ(RodCreate(&l, &dlm), DLM_SUCCESS);
    cvode = CVodeCreate(lmm, ctx.get());
    // CVODE's messages of the failures provoked here are expected: kept, off the test log.
    sun::KeepCvodeErrors(ctx.get(), cvode, &cvode_message);
  }
  ~Program() {
    CVodeFree(&cvode);
    if (LS != nullptr) SUNLinSolFree(LS);
    if (A != nullptr) SUNMatDestroy(A);
    DLMFree(&dlm);
  }
  static void Start(double* s) {
    s[0] = 1.0, s[1] = 0.0, s[2] = 0.0, s[3] = 0.0;
  }
  int Init() { return DLMCVodeInit(dlm, cvode, FreeFallRhs, &data, 0.0, y.get()); }
  void Newton() {
    CVodeSStolerances(cvode, 1e-6, 1e-8);
    A = SUNDenseMatrix(4, 4, ctx.get());
    LS = SUNLinSol_Dense(y.get(), A, ctx.get());
    CVodeSetLinearSolver(cvode, LS, A);
  }
  int Run(double t_end) { return CVode(cvode, t_end, y.get(), &t, CV_NORMAL); }

  internal::ContextHandle ctx;
  std::string cvode_message;
  internal::NVectorHandle y;
  double l = 1.0;
  FreeFall data = {9.81, 0};
  void* dlm = nullptr;
  void* cvode = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  double t = 0.0;
};

TEST(CvodeMisuse, CVodeSetUserDataAfterInitStopsTheRunAndIsNamed) {
  Program p;
  ASSERT_EQ(p.Init(), DLM_SUCCESS) << DLMGetLastErrorMessage(p.dlm);
  p.Newton();
  FreeFall other = {9.81, 0};
  CVodeSetUserData(p.cvode, &other);  // the mistake
  EXPECT_LT(p.Run(1.0), 0);
  int flag = 0;
  DLMGetLastErrorFlag(p.dlm, &flag);
  std::cout << DLMGetLastErrorMessage(p.dlm) << "\n";
  EXPECT_NE(flag, DLM_SUCCESS);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(p.dlm), "CVodeSetUserData"));
}

TEST(CvodeMisuse, DLMFreeWhileAttachedThenCVodeFailsCleanly) {
  Program p;
  ASSERT_EQ(p.Init(), DLM_SUCCESS) << DLMGetLastErrorMessage(p.dlm);
  p.Newton();
  ASSERT_GE(p.Run(0.5), 0);
  DLMFree(&p.dlm);      // the mistake: CVODE still runs
  EXPECT_LT(p.Run(1.0), 0);
  std::cout << DLMGetLastErrorMessage(nullptr) << "\n";
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(nullptr), "DLMFree"));
}

TEST(CvodeMisuse, CVodeInitAfterInitIsReported) {
  for (int lmm : {CV_BDF, CV_ADAMS}) {
    // The mistake: the program's own CVodeInit after dlm's. CVODE allocates its vectors again and
    // loses the ones of the first CVodeInit (inside DLMCVodeInit): SUNDIALS' leak, not dlm's, so
    // leak checking is off from before the first allocation to after the second.
    DLM_LSAN_DISABLE();
    Program p(lmm);
    ASSERT_EQ(p.Init(), DLM_SUCCESS) << DLMGetLastErrorMessage(p.dlm);
    CVodeInit(p.cvode, FreeFallRhs, 0.0, p.y.get());
    DLM_LSAN_ENABLE();
    CVodeSetUserData(p.cvode, &p.data);
    p.Newton();
    const int flag = p.Run(1.0);
    double max_P = 0.0;
    const int query = DLMGetMaxViolations(p.dlm, &max_P, nullptr);
    std::cout << (lmm == CV_BDF ? "BDF" : "Adams") << ": CVode " << flag << ", query " << query
              << ": " << DLMGetLastErrorMessage(p.dlm) << "\n";
    EXPECT_TRUE(flag < 0 || query != DLM_SUCCESS);
    EXPECT_TRUE(Contains(DLMGetLastErrorMessage(p.dlm), "CVodeInit"));
  }
}

TEST(CvodeMisuse, ASecondInitOfTheSameMemoryIsRefused) {
  Program p;
  ASSERT_EQ(p.Init(), DLM_SUCCESS) << DLMGetLastErrorMessage(p.dlm);
  EXPECT_EQ(p.Init(), DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(p.dlm), "DLMCVodeReInit"));
}

TEST(CvodeMisuse, TwoMemoriesWithOneUserDataAreRefused) {
  Program a, b;
  ASSERT_EQ(a.Init(), DLM_SUCCESS) << DLMGetLastErrorMessage(a.dlm);
  EXPECT_EQ(DLMCVodeInit(b.dlm, b.cvode, FreeFallRhs, &a.data, 0.0, b.y.get()), DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(b.dlm), "user_data"));
}

TEST(CvodeMisuse, APlainCVodeReInitWorksWhenConsistentAndIsNamedWhenNot) {
  Program p;
  ASSERT_EQ(p.Init(), DLM_SUCCESS) << DLMGetLastErrorMessage(p.dlm);
  p.Newton();
  ASSERT_GE(p.Run(1.0), 0) << DLMGetLastErrorMessage(p.dlm);
  // Consistent: on the circle, at rest.
  Program::Start(N_VGetArrayPointer(p.y.get()));
  ASSERT_EQ(CVodeReInit(p.cvode, 0.0, p.y.get()), CV_SUCCESS);
  EXPECT_GE(p.Run(1.0), 0) << DLMGetLastErrorMessage(p.dlm);
  double abs_P = 0.0;
  DLMComputeViolations(p.dlm, p.t, p.y.get(), &abs_P, nullptr);
  EXPECT_LT(abs_P, 1e-5);
  // Inconsistent: off the circle.
  N_VGetArrayPointer(p.y.get())[0] = 1.2;
  ASSERT_EQ(CVodeReInit(p.cvode, 0.0, p.y.get()), CV_SUCCESS);
  EXPECT_LT(p.Run(1.0), 0);
  std::cout << DLMGetLastErrorMessage(p.dlm) << "\n";
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(p.dlm), "DLMCVodeReInit"));
  // DLMCVodeReInit pulls it onto the constraints.
  ASSERT_EQ(DLMCVodeReInit(p.dlm, p.cvode, 0.0, p.y.get()), DLM_SUCCESS)
      << DLMGetLastErrorMessage(p.dlm);
  EXPECT_GE(p.Run(1.0), 0) << DLMGetLastErrorMessage(p.dlm);
  DLMComputeViolations(p.dlm, p.t, p.y.get(), &abs_P, nullptr);
  EXPECT_LT(abs_P, 1e-5);
}

// A program whose free motion turns NaN after t = 0.3.
int NanAfter(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  FreeFallRhs(t, y, ydot, user_data);
  if (t > 0.3) N_VGetArrayPointer(ydot)[3] = NAN;
  return 0;
}

TEST(CvodeMisuse, ANonFiniteValueStopsAfterABoundedNumberOfStepCuts) {
  for (int lmm : {CV_BDF, CV_ADAMS}) {
    Program p(lmm);
    ASSERT_EQ(DLMCVodeInit(p.dlm, p.cvode, NanAfter, &p.data, 0.0, p.y.get()), DLM_SUCCESS);
    p.Newton();
    CVodeSetMaxNumSteps(p.cvode, 100000);
    EXPECT_LT(p.Run(1.0), 0);
    long steps = 0;
    CVodeGetNumSteps(p.cvode, &steps);
    int flag = 0;
    DLMGetLastErrorFlag(p.dlm, &flag);
    std::cout << steps << " steps: " << DLMGetLastErrorMessage(p.dlm) << "\n";
    EXPECT_LT(steps, 2000);
    EXPECT_EQ(flag, DLM_NON_FINITE);
    EXPECT_TRUE(Contains(DLMGetLastErrorMessage(p.dlm), "at t = 0.3"));
  }
}

// The program's own callbacks get the program's user data, as without dlm.
int CountingRoot(sunrealtype, N_Vector y, sunrealtype* g, void* user_data) {
  ++static_cast<FreeFall*>(user_data)->steps;  // crashes or miscounts with another pointer
  g[0] = N_VGetArrayPointer(y)[1] + 0.5;
  return 0;
}

TEST(CvodeMisuse, RootAndJacobianFunctionsGetTheProgramsUserData) {
  Program p;
  ASSERT_EQ(p.Init(), DLM_SUCCESS) << DLMGetLastErrorMessage(p.dlm);
  p.Newton();
  CVodeRootInit(p.cvode, 1, CountingRoot);
  int flag = p.Run(2.0);
  EXPECT_EQ(flag, CV_ROOT_RETURN) << DLMGetLastErrorMessage(p.dlm);
  EXPECT_GT(p.data.steps, 0);
  EXPECT_NEAR(N_VGetArrayPointer(p.y.get())[1], -0.5, 1e-4);
}

}  // namespace
}  // namespace dlm
