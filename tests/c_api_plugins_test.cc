// SPDX-License-Identifier: BSD-3-Clause
// Tests of the C API beyond ERKStep and dense models (dlm_c.h): sparse models through the CSR
// functions (bad patterns refused naming the argument; the sparse back end chosen; the same
// motion as the dense path), block masses, velocity-level constraints, user weightings, and the
// ARKStep and CVODE attachments with their detach calls.
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "../adapters/examples/c_chain_model.h"
#include "dlm/dlm_c.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/internal/sundials_handles.h"
#include "support/c_chain_memory.h"

namespace dlm {
namespace {

bool Contains(const char* text, const std::string& part) {
  return std::string(text).find(part) != std::string::npos;
}

using testing::ChainMass;

// A chain memory with the mass declared as `mass` says (support/c_chain_memory.h).
void* NewChain(ChainModel* chain, ChainMass mass) {
  void* mem = testing::ChainMemory(chain, mass);
  EXPECT_NE(mem, nullptr) << DLMGetLastErrorMessage(nullptr);
  return mem;
}
// With diagonal mass blocks (`blocks`) or no mass call: the sparse path either way.
void* NewChain(ChainModel* chain, bool blocks) {
  return NewChain(chain, blocks ? ChainMass::kBlocks : ChainMass::kNone);
}

struct ChainRun {
  std::vector<double> state;
  double max_P = 0.0;
  std::string solver;
};

// ERKStep, merson, fixed h, `steps` steps from the straight chain; f = NULL or the program's.
ChainRun RunErk(void* mem, ChainModel* chain, bool own_f, double h, int steps) {
  internal::ContextHandle ctx = internal::MakeContext();
  const int n = 4 * chain->links;
  internal::NVectorHandle y(N_VNew_Serial(n, ctx.get()));
  ChainStart(chain->links, N_VGetArrayPointer(y.get()));
  internal::ErkStepHandle erk(ERKStepCreate(ChainFreeFall, 0.0, y.get(), ctx.get()));
  ERKStepSetTableNum(erk.get(), ARKODE_ZONNEVELD_5_3_4);
  sun::erk::SetFixedStep(erk.get(), h);
  ChainRun run;
  EXPECT_EQ(DLMAttachERKStep(mem, erk.get(), own_f ? ChainFreeFall : nullptr, chain, nullptr, 0.0,
                             y.get(), h),
            DLM_SUCCESS)
      << DLMGetLastErrorMessage(mem);
  double t = 0.0;
  for (int k = 0; k < steps; ++k) {
    if (sun::erk::Evolve(erk.get(), 100.0, y.get(), &t, ARK_ONE_STEP) < 0) {
      ADD_FAILURE() << DLMGetLastErrorMessage(mem);
      break;
    }
  }
  DLMGetMaxViolations(mem, &run.max_P, nullptr);
  run.state.assign(N_VGetArrayPointer(y.get()), N_VGetArrayPointer(y.get()) + n);
  run.solver = DLMGetLinearSolverName(mem);
  return run;
}

TEST(CApiSparse, BadPatternsAreRefusedNamingTheArgument) {
  void* mem = nullptr;
  ASSERT_EQ(DLMCreate(4, 2, &mem), DLM_SUCCESS);
  struct Case {
    std::vector<sunindextype> row_ptr, col_idx;
    sunindextype nnz;
    const char* message;
  };
  const std::vector<Case> cases = {
      {{1, 2, 4}, {0, 1, 2, 3}, 4, "row_ptr[0] = 1; expected 0"},
      {{0, 3, 2}, {0, 1, 2}, 2, "row_ptr[2] = 2 < row_ptr[1] = 3; row_ptr must be non-decreasing"},
      {{0, 2, 3}, {0, 1, 2, 3}, 4, "row_ptr[2] = 3; expected nnz = 4"},
      {{0, 2, 4}, {0, 1, 2, 4}, 4, "col_idx[3] = 4 is outside [0, 4)"},
      {{0, 2, 4}, {0, 1, -1, 3}, 4, "col_idx[2] = -1 is outside [0, 4)"},
      {{0, 2, 4}, {1, 1, 2, 3}, 4, "col_idx[1] = 1 repeats column 1 of row 0"},
      {{0, 2, 4}, {0, 1, 2, 3}, -1, "nnz = -1"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(DLMSetJacobianSparsity(mem, c.nnz, c.row_ptr.data(), c.col_idx.data()),
              DLM_ILL_INPUT);
    const char* message = DLMGetLastErrorMessage(mem);
    std::cout << message << "\n";
    EXPECT_TRUE(Contains(message, "DLMSetJacobianSparsity: ")) << message;
    EXPECT_TRUE(Contains(message, c.message)) << message;
  }
  EXPECT_EQ(DLMSetJacobianSparsity(mem, 4, nullptr, nullptr), DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "row_ptr is NULL"));
  EXPECT_EQ(DLMSetMassBlocks(mem, 3, ChainMassBlocks, 1), DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "block_size = 3; expected b >= 1 dividing"));
  // Values without a pattern is an incomplete model.
  EXPECT_EQ(DLMSetSparseJacobianFn(mem, ChainCvals), DLM_SUCCESS);
  DLMFree(&mem);
}

TEST(CApiSparse, ASparseChainGetsTheSparseBackEndAndTheDenseMotion) {
  ChainModel chain = {6, 9.81};
  void* sparse = NewChain(&chain, true);
  void* dense = NewChain(&chain, ChainMass::kDense);
  const ChainRun s = RunErk(sparse, &chain, false, 0.002, 300);
  const ChainRun d = RunErk(dense, &chain, true, 0.002, 300);
  double difference = 0.0;
  for (size_t i = 0; i < s.state.size(); ++i) {
    difference = std::max(difference, std::abs(s.state[i] - d.state[i]));
  }
  std::cout << "sparse: " << s.solver << "\ndense: " << d.solver << "\nmax |P| " << s.max_P << " / "
            << d.max_P << ", largest state difference after 300 steps " << difference << "\n";
  EXPECT_NE(s.solver.find("banded"), std::string::npos) << "a path graph: banded (auto)";
  EXPECT_EQ(d.solver, "dense");
  EXPECT_LT(difference, 1e-11);
  EXPECT_LT(s.max_P, 1e-8);
  DLMFree(&sparse);
  DLMFree(&dense);
}

// The largest difference between two runs' states.
double Difference(const ChainRun& a, const ChainRun& b) {
  double difference = 0.0;
  for (size_t i = 0; i < a.state.size(); ++i) {
    difference = std::max(difference, std::abs(a.state[i] - b.state[i]));
  }
  return difference;
}

// No mass call means M = I, a diagonal mass: a CSR pattern alone takes the sparse path (here the
// fused sweeps of a path graph), with the motion of the dense path to round-off (f = NULL both).
TEST(CApiSparse, WithoutAMassCallTheSparsePathIsTaken) {
  ChainModel chain = {6, 9.81};
  void* none = NewChain(&chain, ChainMass::kNone);
  void* dense = NewChain(&chain, ChainMass::kDense);
  const ChainRun s = RunErk(none, &chain, false, 0.002, 300);
  const ChainRun d = RunErk(dense, &chain, false, 0.002, 300);
  const double difference = Difference(s, d);
  std::cout << "no mass call: " << s.solver << "\ndense mass function: " << d.solver
            << "\nlargest state difference after 300 steps " << difference << "\n";
  EXPECT_NE(s.solver.find("fused tridiagonal sweeps"), std::string::npos) << s.solver;
  EXPECT_EQ(d.solver, "dense");
  EXPECT_LT(difference, 1e-11);
  DLMFree(&none);
  DLMFree(&dense);
}

// 2×2 mass blocks (column-major): coupled constant ones, and the identity declared varying.
int CoupledPairBlocks(sunrealtype, const sunrealtype*, sunrealtype* blocks, void* user_data) {
  const int points = static_cast<const ChainModel*>(user_data)->links;
  for (int k = 0; k < points; ++k) {
    blocks[4 * k] = blocks[4 * k + 3] = 1.0;
    blocks[4 * k + 1] = blocks[4 * k + 2] = 0.1;
  }
  return 0;
}

// Constant blocks that are diagonal are a diagonal mass: 2×2 identity blocks reach the fused
// sweeps and give the motion of no mass call to round-off. Blocks with a coupling, or declared
// varying, stay blocks (the sparse path without the sweeps).
TEST(CApiSparse, ConstantDiagonalBlocksAreADiagonalMass) {
  ChainModel chain = {6, 9.81};
  void* pairs = NewChain(&chain, ChainMass::kPairBlocks);
  void* none = NewChain(&chain, ChainMass::kNone);
  const ChainRun p = RunErk(pairs, &chain, false, 0.002, 300);
  const ChainRun n = RunErk(none, &chain, false, 0.002, 300);
  std::cout << "constant 2×2 identity blocks: " << p.solver << ", difference to no mass call "
            << Difference(p, n) << "\n";
  EXPECT_NE(p.solver.find("fused tridiagonal sweeps"), std::string::npos) << p.solver;
  EXPECT_LT(Difference(p, n), 1e-11);
  DLMFree(&pairs);
  DLMFree(&none);
  for (bool coupled : {true, false}) {
    void* mem = NewChain(&chain, ChainMass::kNone);
    ASSERT_EQ(coupled ? DLMSetMassBlocks(mem, 2, CoupledPairBlocks, 1)
                      : DLMSetMassBlocks(mem, 2, testing::ChainPairBlocks, 0),
              DLM_SUCCESS);
    const ChainRun run = RunErk(mem, &chain, false, 0.002, 50);
    std::cout << (coupled ? "coupled constant" : "varying identity") << " 2×2 blocks: "
              << run.solver << "\n";
    EXPECT_EQ(run.solver.find("fused"), std::string::npos) << run.solver;
    EXPECT_NE(run.solver.find("banded"), std::string::npos) << run.solver;
    EXPECT_LT(run.max_P, 1e-8);
    DLMFree(&mem);
  }
}

TEST(CApiSparse, TheLinearSolverCanBeChosen) {
  ChainModel chain = {6, 9.81};
  for (int solver : {DLM_LINEAR_SOLVER_KLU, DLM_LINEAR_SOLVER_CHOLESKY, DLM_LINEAR_SOLVER_DENSE}) {
    void* mem = NewChain(&chain, true);
    ASSERT_EQ(DLMSetLinearSolver(mem, solver), DLM_SUCCESS);
    const ChainRun run = RunErk(mem, &chain, false, 0.002, 50);
    std::cout << solver << ": " << run.solver << "\n";
    EXPECT_NE(run.solver.find("requested"), std::string::npos) << run.solver;
    EXPECT_LT(run.max_P, 1e-8);
    DLMFree(&mem);
  }
  void* mem = nullptr;
  ASSERT_EQ(DLMCreate(2, 1, &mem), DLM_SUCCESS);
  EXPECT_EQ(DLMSetLinearSolver(mem, 7), DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "solver is 7"));
  DLMFree(&mem);
}

// A particle in the plane that may not move in y: A = [0 1], b = 0 (nv = 1, nc = 0).
int NoY(sunrealtype, const sunrealtype*, sunrealtype* A, void*) {
  A[0] = 0.0, A[1] = 1.0;
  return 0;
}
int Zero(sunrealtype, const sunrealtype*, const sunrealtype*, sunrealtype* a, void*) {
  a[0] = 0.0;
  return 0;
}
int Fall(sunrealtype, N_Vector y, N_Vector ydot, void*) {
  const double* s = N_VGetArrayPointer(y);
  double* d = N_VGetArrayPointer(ydot);
  d[0] = s[2], d[1] = s[3], d[2] = 1.0, d[3] = -9.8;
  return 0;
}

TEST(CApiVelocity, AVelocityConstraintIsMetAfterOneStep) {
  void* mem = nullptr;
  ASSERT_EQ(DLMCreate(2, 0, &mem), DLM_SUCCESS);
  EXPECT_EQ(DLMSetVelocityConstraintFns(mem, 3, NoY, nullptr, Zero), DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "nv = 3"));
  ASSERT_EQ(DLMSetVelocityConstraintFns(mem, 1, NoY, nullptr, Zero), DLM_SUCCESS);
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y(N_VNew_Serial(4, ctx.get()));
  double* s = N_VGetArrayPointer(y.get());
  s[0] = 0.0, s[1] = 0.0, s[2] = 1.0, s[3] = 0.5;  // v_y = 0.5 violates A y = 0
  internal::ErkStepHandle erk(ERKStepCreate(Fall, 0.0, y.get(), ctx.get()));
  ERKStepSetTableNum(erk.get(), ARKODE_ZONNEVELD_5_3_4);
  sun::erk::SetFixedStep(erk.get(), 0.01);
  ASSERT_EQ(DLMAttachERKStep(mem, erk.get(), Fall, nullptr, nullptr, 0.0, y.get(), 0.01),
            DLM_SUCCESS)
      << DLMGetLastErrorMessage(mem);
  double t = 0.0, abs_V = 1.0;
  ASSERT_GE(sun::erk::Evolve(erk.get(), 1.0, y.get(), &t, ARK_ONE_STEP), 0);
  ASSERT_EQ(DLMComputeViolations(mem, t, y.get(), nullptr, &abs_V), DLM_SUCCESS)
      << DLMGetLastErrorMessage(mem);
  std::cout << "|A y| after one step: " << abs_V << ", v_x " << s[2] << "\n";
  EXPECT_LT(abs_V, 1e-14);
  EXPECT_NEAR(s[2], 1.01, 1e-12) << "the free direction keeps its force";
  DLMFree(&mem);
}

// X = Y = the identity given as matrices: the same motion as DLM_WEIGHT_IDENTITY.
int IdentityWeight(sunrealtype, const sunrealtype*, sunrealtype* W, void* user_data) {
  const int n = 2 * static_cast<const ChainModel*>(user_data)->links;
  for (int i = 0; i < n * n; ++i) W[i] = (i % (n + 1) == 0) ? 1.0 : 0.0;
  return 0;
}

TEST(CApiWeights, UserMatricesGiveTheMotionOfTheNamedWeighting) {
  ChainModel chain = {3, 9.81};
  void* user = NewChain(&chain, false);
  void* named = NewChain(&chain, false);
  EXPECT_EQ(DLMSetWeightMatrixFns(user, nullptr, nullptr), DLM_ILL_INPUT);
  ASSERT_EQ(DLMSetWeightMatrixFns(user, IdentityWeight, IdentityWeight), DLM_SUCCESS);
  ASSERT_EQ(DLMSetWeighting(named, DLM_WEIGHT_IDENTITY, DLM_WEIGHT_IDENTITY), DLM_SUCCESS);
  const ChainRun u = RunErk(user, &chain, true, 0.002, 200);
  const ChainRun w = RunErk(named, &chain, true, 0.002, 200);
  double difference = 0.0;
  for (size_t i = 0; i < u.state.size(); ++i) {
    difference = std::max(difference, std::abs(u.state[i] - w.state[i]));
  }
  std::cout << "user X = Y = I against DLM_WEIGHT_IDENTITY: " << difference << "\n";
  EXPECT_LT(difference, 1e-12);
  DLMFree(&user);
  DLMFree(&named);
  // The sparse back ends take no user weightings: MakeConstrainedRhs gives such a model the
  // dense path (its C scattered from the sparse values).
  void* sparse = NewChain(&chain, true);
  ASSERT_EQ(DLMSetWeightMatrixFns(sparse, IdentityWeight, IdentityWeight), DLM_SUCCESS);
  const ChainRun d = RunErk(sparse, &chain, true, 0.002, 200);
  difference = 0.0;
  for (size_t i = 0; i < d.state.size(); ++i) {
    difference = std::max(difference, std::abs(d.state[i] - w.state[i]));
  }
  std::cout << "sparse model with user weightings: " << d.solver << ", difference " << difference
            << "\n";
  EXPECT_EQ(d.solver, "dense");
  EXPECT_LT(difference, 1e-12);
  DLMFree(&sparse);
}

TEST(CApiIntegrators, ArkStepAndCvodeKeepTheChainOnItsConstraints) {
  ChainModel chain = {4, 9.81};
  internal::ContextHandle ctx = internal::MakeContext();
  const int n = 16;
  for (int adaptive : {0, 1}) {
    void* mem = NewChain(&chain, false);
    internal::NVectorHandle y(N_VNew_Serial(n, ctx.get()));
    ChainStart(chain.links, N_VGetArrayPointer(y.get()));
    void* ark = ARKStepCreate(ChainFreeFall, nullptr, 0.0, y.get(), ctx.get());
    ARKStepSetTableNum(ark, ARKODE_DIRK_NONE, ARKODE_ZONNEVELD_5_3_4);
    const double h = adaptive ? 0.0 : 0.002;
    if (adaptive) {
      sun::ark::SStolerances(ark, 1e-8, 1e-10);
    } else {
      sun::ark::SetFixedStep(ark, h);
    }
    ASSERT_EQ(DLMAttachARKStep(mem, ark, ChainFreeFall, &chain, nullptr, 0.0, y.get(), h),
              DLM_SUCCESS)
        << DLMGetLastErrorMessage(mem);
    double t = 0.0, max_P = 0.0;
    for (int k = 1; k <= 10; ++k) {
      ASSERT_GE(sun::ark::Evolve(ark, 0.1 * k, y.get(), &t, ARK_NORMAL), 0)
          << DLMGetLastErrorMessage(mem);
    }
    DLMGetMaxViolations(mem, &max_P, nullptr);
    std::cout << "ARKStep " << (adaptive ? "adaptive" : "fixed") << ": max |P| " << max_P << "\n";
    EXPECT_LT(max_P, 1e-8);
    // Detach: the program's own RHS again (free fall: no constraint force).
    long evals = 0, evals_after = 0;
    DLMGetNumRhsEvals(mem, &evals);
    ASSERT_EQ(DLMDetachARKStep(mem, t, y.get()), DLM_SUCCESS) << DLMGetLastErrorMessage(mem);
    ASSERT_GE(sun::ark::Evolve(ark, t + 0.1, y.get(), &t, ARK_NORMAL), 0);
    DLMGetNumRhsEvals(mem, &evals_after);
    EXPECT_EQ(evals_after, evals);
    sun::ark::Free(&ark);
    DLMFree(&mem);
  }
  {
    void* mem = NewChain(&chain, false);
    internal::NVectorHandle y(N_VNew_Serial(n, ctx.get()));
    ChainStart(chain.links, N_VGetArrayPointer(y.get()));
    void* cvode = CVodeCreate(CV_ADAMS, ctx.get());
    // In place of CVodeInit(cvode, ChainFreeFall, 0.0, y):
    ASSERT_EQ(DLMCVodeInit(mem, cvode, ChainFreeFall, &chain, 0.0, y.get()), DLM_SUCCESS)
        << DLMGetLastErrorMessage(mem);
    CVodeSStolerances(cvode, 1e-8, 1e-10);
    SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(y.get(), 0, ctx.get());
    CVodeSetNonlinearSolver(cvode, nls);
    CVodeSetMaxNumSteps(cvode, 100000);
    double t = 0.0, max_P = 0.0;
    for (int k = 1; k <= 10; ++k) {
      ASSERT_GE(CVode(cvode, 0.1 * k, y.get(), &t, CV_NORMAL), 0) << DLMGetLastErrorMessage(mem);
    }
    DLMGetMaxViolations(mem, &max_P, nullptr);
    long steps = 0;
    CVodeGetNumSteps(cvode, &steps);
    std::cout << "CVODE Adams: " << steps << " steps, max |P| at step starts " << max_P << "\n";
    EXPECT_LT(max_P, 1e-7);
    EXPECT_EQ(DLMDetachCVode(mem), DLM_SUCCESS);
    long evals = 0, evals_after = 0;
    DLMGetNumRhsEvals(mem, &evals);
    ASSERT_GE(CVode(cvode, 1.1, y.get(), &t, CV_NORMAL), 0);
    DLMGetNumRhsEvals(mem, &evals_after);
    EXPECT_EQ(evals_after, evals) << "pass-through: the program's f only";
    CVodeFree(&cvode);
    SUNNonlinSolFree(nls);
    DLMFree(&mem);
  }
}

int ImplicitNothing(sunrealtype, N_Vector, N_Vector ydot, void*) {
  N_VConst(0.0, ydot);
  return 0;
}

TEST(CApiIntegrators, AnImExArkStepIsRefused) {
  ChainModel chain = {2, 9.81};
  void* mem = NewChain(&chain, false);
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y(N_VNew_Serial(8, ctx.get()));
  ChainStart(2, N_VGetArrayPointer(y.get()));
  void* ark = ARKStepCreate(ChainFreeFall, ImplicitNothing, 0.0, y.get(), ctx.get());
  EXPECT_EQ(DLMAttachARKStep(mem, ark, ChainFreeFall, &chain, nullptr, 0.0, y.get(), 0.01),
            DLM_ILL_INPUT);
  EXPECT_TRUE(Contains(DLMGetLastErrorMessage(mem), "implicit part fi"))
      << DLMGetLastErrorMessage(mem);
  EXPECT_EQ(DLMDetachERKStep(mem, 0.0, y.get()), DLM_ILL_INPUT);
  sun::ark::Free(&ark);
  DLMFree(&mem);
}

}  // namespace
}  // namespace dlm
