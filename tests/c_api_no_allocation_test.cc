// SPDX-License-Identifier: BSD-3-Clause
// Proves that integrating via the C API allocates nothing per step (docs/style.md): the callback
// adapter (CCallbackSystem) passes Eigen's storage to the C callbacks and the plugin's RHS and
// post-process functions allocate nothing, so whole ERKStep steps count zero heap allocations,
// for the free-motion path and the forces path with a varying mass. Not built with sanitizers.
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <iostream>
#include <vector>

#include "dlm/dlm_c.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/internal/sundials_handles.h"
#include "support/allocation_counter.h"
#include "support/c_chain_memory.h"

namespace dlm {
namespace {

// The unit-mass pendulum's free fall and rod constraint, g = 9.8.
int FreeFall(double, N_Vector y, N_Vector ydot, void*) {
  const double* s = N_VGetArrayPointer(y);
  double* d = N_VGetArrayPointer(ydot);
  d[0] = s[2], d[1] = s[3], d[2] = 0.0, d[3] = -9.8;
  return 0;
}
int Mass(sunrealtype, const sunrealtype*, sunrealtype* M, void*) {
  M[0] = 1.0, M[1] = 0.0, M[2] = 0.0, M[3] = 1.0;
  return 0;
}
int Forces(sunrealtype, const sunrealtype*, const sunrealtype*, sunrealtype* f, void*) {
  f[0] = 0.0, f[1] = -9.8;
  return 0;
}
int P(sunrealtype, const sunrealtype* x, sunrealtype* p, void*) {
  p[0] = x[0] * x[0] + x[1] * x[1] - 1.0;
  return 0;
}
int C(sunrealtype, const sunrealtype* x, sunrealtype* c, void*) {
  c[0] = 2.0 * x[0], c[1] = 2.0 * x[1];
  return 0;
}
int A(sunrealtype, const sunrealtype*, const sunrealtype* y, sunrealtype* a, void*) {
  a[0] = 2.0 * (y[0] * y[0] + y[1] * y[1]);
  return 0;
}

// Control: the counter sees the C API's allocations (DLMCreate sizes the memory).
TEST(CApiNoAllocation, CounterSeesDLMCreate) {
  void* dlm_mem = nullptr;
  const long n = testing::CountAllocations([&] { DLMCreate(2, 1, &dlm_mem); });
  DLMFree(&dlm_mem);
  EXPECT_GT(n, 0);
}

TEST(CApiNoAllocation, ErkStepStepsAllocateNothing) {
  for (bool forces_path : {false, true}) {
    for (int x_weight : {DLM_WEIGHT_INVERSE_MASS, DLM_WEIGHT_IDENTITY}) {
      internal::ContextHandle ctx = internal::MakeContext();
      internal::NVectorHandle y(N_VNew_Serial(4, ctx.get()));
      double* s = N_VGetArrayPointer(y.get());
      s[0] = 1.0, s[1] = 0.0, s[2] = 0.0, s[3] = 0.0;
      internal::ErkStepHandle mem(ERKStepCreate(FreeFall, 0.0, y.get(), ctx.get()));
      ERKStepSetTableNum(mem.get(), ARKODE_ZONNEVELD_5_3_4);
      sun::erk::SetFixedStep(mem.get(), 0.01);
      void* dlm_mem = nullptr;
      ASSERT_EQ(DLMCreate(2, 1, &dlm_mem), DLM_SUCCESS);
      DLMSetConstraintFn(dlm_mem, P);
      DLMSetJacobianFn(dlm_mem, C);
      DLMSetAccelerationTermFn(dlm_mem, A);
      DLMSetWeighting(dlm_mem, x_weight, DLM_WEIGHT_INVERSE_MASS);
      if (forces_path) {
        DLMSetMassFn(dlm_mem, Mass, /*constant=*/0);
        DLMSetForcesFn(dlm_mem, Forces);
      }
      ASSERT_EQ(DLMAttachERKStep(dlm_mem, mem.get(), forces_path ? nullptr : FreeFall, nullptr,
                                 nullptr, 0.0, y.get(), 0.01),
                DLM_SUCCESS)
          << DLMGetLastErrorMessage(dlm_mem);
      double t = 0.0;
      ASSERT_GE(sun::erk::Evolve(mem.get(), 1.0, y.get(), &t, ARK_ONE_STEP), 0);  // warm-up
      int flag = 0;
      const long n = testing::CountAllocations([&] {
        for (int k = 0; k < 1000 && flag >= 0; ++k) {
          flag = sun::erk::Evolve(mem.get(), 100.0, y.get(), &t, ARK_ONE_STEP);
        }
      });
      ASSERT_GE(flag, 0) << DLMGetLastErrorMessage(dlm_mem);
      std::cout << (forces_path ? "forces path, varying M" : "free-motion RHS")
                << ", X = " << (x_weight == DLM_WEIGHT_IDENTITY ? "I" : "M^-1") << ": " << n
                << " allocations in 1000 ERKStep steps\n";
      EXPECT_EQ(n, 0);
      DLMFree(&dlm_mem);
    }
  }
}

// The sparse chain through the CSR functions without a mass call (the fused sweeps of the
// banded back end) and the dense chain from the same sparse values (a dense mass function), on
// ERKStep and ARKStep.
TEST(CApiNoAllocation, SparseModelStepsAllocateNothing) {
  for (bool sparse : {true, false}) {
    for (bool arkstep : {false, true}) {
      ChainModel chain = {8, 9.81};
      internal::ContextHandle ctx = internal::MakeContext();
      internal::NVectorHandle y(N_VNew_Serial(4 * chain.links, ctx.get()));
      ChainStart(chain.links, N_VGetArrayPointer(y.get()));
      void* dlm_mem = testing::ChainMemory(
          &chain, sparse ? testing::ChainMass::kNone : testing::ChainMass::kDense);
      ASSERT_NE(dlm_mem, nullptr);
      void* mem = arkstep ? ARKStepCreate(ChainFreeFall, nullptr, 0.0, y.get(), ctx.get())
                          : ERKStepCreate(ChainFreeFall, 0.0, y.get(), ctx.get());
      int flag = 0;
      if (arkstep) {
        sun::ark::SetFixedStep(mem, 0.001);
        flag = DLMAttachARKStep(dlm_mem, mem, nullptr, nullptr, nullptr, 0.0, y.get(), 0.001);
      } else {
        sun::erk::SetFixedStep(mem, 0.001);
        flag = DLMAttachERKStep(dlm_mem, mem, nullptr, nullptr, nullptr, 0.0, y.get(), 0.001);
      }
      ASSERT_EQ(flag, DLM_SUCCESS) << DLMGetLastErrorMessage(dlm_mem);
      auto step = [&] {
        double t = 0.0;
        return arkstep ? sun::ark::Evolve(mem, 100.0, y.get(), &t, ARK_ONE_STEP)
                       : sun::erk::Evolve(mem, 100.0, y.get(), &t, ARK_ONE_STEP);
      };
      ASSERT_GE(step(), 0);  // warm-up
      const long n = testing::CountAllocations([&] {
        for (int k = 0; k < 500 && flag >= 0; ++k) flag = step();
      });
      ASSERT_GE(flag, 0) << DLMGetLastErrorMessage(dlm_mem);
      std::cout << (sparse ? "sparse" : "dense from sparse values") << " chain on "
                << (arkstep ? "ARKStep" : "ERKStep") << " (" << DLMGetLinearSolverName(dlm_mem)
                << "): " << n << " allocations in 500 steps\n";
      EXPECT_EQ(n, 0);
      if (arkstep) {
        sun::ark::Free(&mem);
      } else {
        sun::erk::Free(&mem);
      }
      DLMFree(&dlm_mem);
    }
  }
}

// CVODE Adams through DLMCVodeInit: the step-start recovery (CVodeGetDky into vectors made at
// the initialisation) allocates nothing either.
TEST(CApiNoAllocation, CvodeStepsAllocateNothing) {
  ChainModel chain = {8, 9.81};
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y(N_VNew_Serial(4 * chain.links, ctx.get()));
  ChainStart(chain.links, N_VGetArrayPointer(y.get()));
  void* dlm_mem = testing::ChainMemory(&chain, testing::ChainMass::kDense);
  ASSERT_NE(dlm_mem, nullptr);
  void* mem = CVodeCreate(CV_ADAMS, ctx.get());
  ASSERT_EQ(DLMCVodeInit(dlm_mem, mem, ChainFreeFall, &chain, 0.0, y.get()), DLM_SUCCESS)
      << DLMGetLastErrorMessage(dlm_mem);
  CVodeSStolerances(mem, 1e-8, 1e-10);
  SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(y.get(), 0, ctx.get());
  CVodeSetNonlinearSolver(mem, nls);
  double t = 0.0;
  int flag = 0;
  for (int k = 0; k < 20 && flag >= 0; ++k) flag = CVode(mem, 10.0, y.get(), &t, CV_ONE_STEP);
  const long n = testing::CountAllocations([&] {
    for (int k = 0; k < 300 && flag >= 0; ++k) flag = CVode(mem, 10.0, y.get(), &t, CV_ONE_STEP);
  });
  ASSERT_GE(flag, 0) << DLMGetLastErrorMessage(dlm_mem);
  std::cout << "CVODE Adams, dense chain from sparse values: " << n
            << " allocations in 300 steps (to t = " << t << ")\n";
  EXPECT_EQ(n, 0);
  CVodeFree(&mem);
  SUNNonlinSolFree(nls);
  DLMFree(&dlm_mem);
}

}  // namespace
}  // namespace dlm
