// SPDX-License-Identifier: BSD-3-Clause
// What a C program sees when dlm fails inside an integration (docs/c_api.md "When dlm fails"):
// each class of failure — a callback's fatal (< 0) or recoverable (> 0) return, a non-finite
// value, a singular C M⁻¹ Cᵀ, a failure at a step start — provoked under ERKStep and ARKStep
// (fixed and adaptive steps) and CVODE, with the integrator's return code, dlm's flag and its
// message asserted. Then every class of failure the C API reports (its calls, the attachments,
// the integrations) is provoked once and its message scanned: a C program must read C names
// (DLMSetRankDeficient, DLM_LINEAR_SOLVER_DENSE), never C++ ones or command-line flags.
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <regex>
#include <string>
#include <vector>

#include "dlm/dlm_c.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/internal/sundials_handles.h"
#include "support/c_chain_memory.h"

namespace dlm {
namespace {

// --- The pendulum (unit mass, rod of length 1) with a fault switched on from t = 0.05. -------

enum class Fault {
  kNone,
  kForcesFatal,        // the forces callback returns −1
  kForcesRecoverable,  // … returns +1
  kForcesNonFinite,    // … writes NaN
  kStartFatal,         // P (read at step starts only) returns −1
  kSingular,           // C = 0: C M⁻¹ Cᵀ singular
};
constexpr double kFaultTime = 0.05;

struct Pendulum {
  Fault fault = Fault::kNone;
};

bool Faulty(sunrealtype t, void* user_data, Fault fault) {
  return t >= kFaultTime && static_cast<const Pendulum*>(user_data)->fault == fault;
}
int Forces(sunrealtype t, const sunrealtype*, const sunrealtype*, sunrealtype* f, void* ud) {
  f[0] = 0.0, f[1] = -9.81;
  if (Faulty(t, ud, Fault::kForcesFatal)) return -1;
  if (Faulty(t, ud, Fault::kForcesRecoverable)) return 1;
  if (Faulty(t, ud, Fault::kForcesNonFinite)) f[1] = std::numeric_limits<double>::quiet_NaN();
  return 0;
}
int RodP(sunrealtype t, const sunrealtype* x, sunrealtype* P, void* ud) {
  P[0] = x[0] * x[0] + x[1] * x[1] - 1.0;
  return Faulty(t, ud, Fault::kStartFatal) ? -1 : 0;
}
int RodC(sunrealtype t, const sunrealtype* x, sunrealtype* C, void* ud) {
  const double scale = Faulty(t, ud, Fault::kSingular) ? 0.0 : 2.0;
  C[0] = scale * x[0], C[1] = scale * x[1];
  return 0;
}
int RodAcc(sunrealtype, const sunrealtype*, const sunrealtype* y, sunrealtype* a, void*) {
  a[0] = 2.0 * (y[0] * y[0] + y[1] * y[1]);
  return 0;
}
int FreeFall(sunrealtype, N_Vector y, N_Vector ydot, void*) {
  const double* s = N_VGetArrayPointer(y);
  double* d = N_VGetArrayPointer(ydot);
  d[0] = s[2], d[1] = s[3], d[2] = 0.0, d[3] = -9.81;
  return 0;
}

// A memory for the pendulum, f = NULL (dlm's free motion from the forces).
void* PendulumMemory(Pendulum* pendulum) {
  void* mem = nullptr;
  EXPECT_EQ(DLMCreate(2, 1, &mem), DLM_SUCCESS);
  EXPECT_EQ(DLMSetUserData(mem, pendulum), DLM_SUCCESS);
  EXPECT_EQ(DLMSetConstraintFn(mem, RodP), DLM_SUCCESS);
  EXPECT_EQ(DLMSetJacobianFn(mem, RodC), DLM_SUCCESS);
  EXPECT_EQ(DLMSetAccelerationTermFn(mem, RodAcc), DLM_SUCCESS);
  EXPECT_EQ(DLMSetForcesFn(mem, Forces), DLM_SUCCESS);
  return mem;
}

// The pendulum's start (1, 0) at rest, a serial vector.
internal::NVectorHandle Start(SUNContext ctx) {
  internal::NVectorHandle y(N_VNew_Serial(4, ctx));
  double* s = N_VGetArrayPointer(y.get());
  s[0] = 1.0, s[1] = 0.0, s[2] = 0.0, s[3] = 0.0;
  return y;
}

enum class Integrator { kErkFixed, kErkAdaptive, kArkFixed, kArkAdaptive, kCvode };
const char* Name(Integrator integrator) {
  switch (integrator) {
    case Integrator::kErkFixed:
      return "ERKStep fixed";
    case Integrator::kErkAdaptive:
      return "ERKStep adaptive";
    case Integrator::kArkFixed:
      return "ARKStep fixed";
    case Integrator::kArkAdaptive:
      return "ARKStep adaptive";
    case Integrator::kCvode:
      return "CVODE Adams";
  }
  return "";
}

// What a run to t = 1 under `integrator` ended with.
struct Outcome {
  int integrator_flag = 0;  // ERKStepEvolve's, ARKStepEvolve's or CVode's return
  int dlm_flag = 0;         // DLMGetLastErrorFlag
  std::string message;      // DLMGetLastErrorMessage
};

// Runs `mem` under `integrator` from the pendulum's start to t = 1 (f = NULL), in the program's
// usual loop.
Outcome RunUnder(void* mem, Integrator integrator) {
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y = Start(ctx.get());
  Outcome outcome;
  double t = 0.0;
  const bool fixed = integrator == Integrator::kErkFixed || integrator == Integrator::kArkFixed;
  const double h = fixed ? 0.01 : 0.0;
  if (integrator == Integrator::kErkFixed || integrator == Integrator::kErkAdaptive) {
    internal::ErkStepHandle erk(ERKStepCreate(FreeFall, 0.0, y.get(), ctx.get()));
    if (fixed) {
      sun::erk::SetFixedStep(erk.get(), h);
    } else {
      sun::erk::SStolerances(erk.get(), 1e-8, 1e-10);
    }
    EXPECT_EQ(DLMAttachERKStep(mem, erk.get(), nullptr, nullptr, nullptr, 0.0, y.get(), h),
              DLM_SUCCESS)
        << DLMGetLastErrorMessage(mem);
    outcome.integrator_flag = sun::erk::Evolve(erk.get(), 1.0, y.get(), &t, ARK_NORMAL);
  } else if (integrator != Integrator::kCvode) {
    void* ark = ARKStepCreate(FreeFall, nullptr, 0.0, y.get(), ctx.get());
    if (fixed) {
      sun::ark::SetFixedStep(ark, h);
    } else {
      sun::ark::SStolerances(ark, 1e-8, 1e-10);
    }
    EXPECT_EQ(DLMAttachARKStep(mem, ark, nullptr, nullptr, nullptr, 0.0, y.get(), h), DLM_SUCCESS)
        << DLMGetLastErrorMessage(mem);
    outcome.integrator_flag = sun::ark::Evolve(ark, 1.0, y.get(), &t, ARK_NORMAL);
    sun::ark::Free(&ark);
  } else {
    void* cvode = CVodeCreate(CV_ADAMS, ctx.get());
    EXPECT_EQ(DLMCVodeInit(mem, cvode, nullptr, nullptr, 0.0, y.get()), DLM_SUCCESS)
        << DLMGetLastErrorMessage(mem);
    CVodeSStolerances(cvode, 1e-8, 1e-10);
    SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(y.get(), 0, ctx.get());
    CVodeSetNonlinearSolver(cvode, nls);
    CVodeSetMaxNumSteps(cvode, 500);
    outcome.integrator_flag = CVode(cvode, 1.0, y.get(), &t, CV_NORMAL);
    CVodeFree(&cvode);
    SUNNonlinSolFree(nls);
  }
  EXPECT_EQ(DLMGetLastErrorFlag(mem, &outcome.dlm_flag), DLM_SUCCESS);
  outcome.message = DLMGetLastErrorMessage(mem);
  return outcome;
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// One row of the table in docs/c_api.md: the fault, dlm's flag, what the message names, and the
// return of each integrator (fixed ERKStep/ARKStep, adaptive ERKStep/ARKStep, CVODE).
struct Expected {
  Fault fault;
  int dlm_flag;
  const char* names;
  int fixed, adaptive, cvode;
};

// SUNDIALS 6.4.1 and 7.1.1: the explicit steppers stop at the first failed RHS call (an explicit
// stage cannot be retried: ARK_UNREC_RHSFUNC_ERR for a recoverable one; with fixed steps dlm
// makes it fatal), and a failure at a step start comes from the post-process function. CVODE's
// fixed-point corrector takes a recoverable failure as a convergence failure (the step is cut
// until CVODE's error test fails at the smallest step: CV_ERR_FAILURE); a fatal one ends the run
// with CV_RHSFUNC_FAIL on 7.x, but with CV_CONV_FAILURE on 6.4, whose SUNNonlinSol_FixedPoint
// leaves its loop on a failed system call and reports SUN_NLS_CONV_RECVR instead of the call's
// flag. A non-finite value that persists while CVODE cuts the step is made fatal by dlm after
// ten cuts (CvodePluginOptions::max_nonfinite_retries).
TEST(CApiFailures, EachIntegratorReturnsItsCodeAndDlmSaysWhy) {
  const int cvode_fatal = sun::kMajorVersion >= 7 ? CV_RHSFUNC_FAIL : CV_CONV_FAILURE;
  const Expected table[] = {
      {Fault::kForcesFatal, DLM_CALLBACK_FAIL, "the forces function B + F (DLMSetForcesFn)",
       ARK_RHSFUNC_FAIL, ARK_RHSFUNC_FAIL, cvode_fatal},
      {Fault::kForcesRecoverable, DLM_RECOVERABLE, "the forces function B + F (DLMSetForcesFn)",
       ARK_RHSFUNC_FAIL, ARK_UNREC_RHSFUNC_ERR, CV_ERR_FAILURE},
      {Fault::kForcesNonFinite, DLM_NON_FINITE, "is nan", ARK_RHSFUNC_FAIL, ARK_UNREC_RHSFUNC_ERR,
       cvode_fatal},
      {Fault::kStartFatal, DLM_CALLBACK_FAIL, "the constraint function P (DLMSetConstraintFn)",
       ARK_POSTPROCESS_STEP_FAIL, ARK_POSTPROCESS_STEP_FAIL, cvode_fatal},
      {Fault::kSingular, DLM_SINGULAR_MATRIX, "is singular", ARK_RHSFUNC_FAIL, ARK_RHSFUNC_FAIL,
       cvode_fatal},
  };
  for (const Expected& row : table) {
    for (Integrator integrator :
         {Integrator::kErkFixed, Integrator::kErkAdaptive, Integrator::kArkFixed,
          Integrator::kArkAdaptive, Integrator::kCvode}) {
      Pendulum pendulum;
      pendulum.fault = row.fault;
      void* mem = PendulumMemory(&pendulum);
      const Outcome outcome = RunUnder(mem, integrator);
      const int expected =
          integrator == Integrator::kCvode ? row.cvode
          : (integrator == Integrator::kErkFixed || integrator == Integrator::kArkFixed)
              ? row.fixed
              : row.adaptive;
      std::cout << Name(integrator) << ": " << outcome.integrator_flag << ", "
                << DLMGetReturnFlagName(outcome.dlm_flag) << ": " << outcome.message << "\n";
      EXPECT_EQ(outcome.integrator_flag, expected) << Name(integrator);
      EXPECT_EQ(outcome.dlm_flag, row.dlm_flag) << Name(integrator);
      EXPECT_TRUE(Contains(outcome.message, row.names)) << outcome.message;
      EXPECT_TRUE(Contains(outcome.message, "at t = 0.0")) << outcome.message;
      DLMFree(&mem);
    }
  }
}

// --- Every class of failure, its message in C terms. -----------------------------------------

// What a C program must not read in a message: C++ scopes, the C++ types and enumerators of the
// library, and `dlm run`'s command-line flags.
const std::regex kCxxNames(
    "::|\\b(ErkPlugin|ArkStepPlugin|CvodePlugin|MultiplierOptions|LinearSolverOptions|"
    "LinearSolverKind|RankDeficient|Weighting|Formulation|ReturnCode|MechanicalSystem|"
    "MechanicalRhs|SparseMechanicalRhs|AugmentedMechanicalRhs|MakeConstrainedRhs|SteppedRhs|"
    "SpdSolver|StepHook|PluginLink|HasSparseJacobian|HasSparseMass|MassBlockSize|"
    "JacobianValues|Forces|ConstraintJacobian|AccelerationTerm|ConstraintTimeTerm|MassBlocks|"
    "rank_deficient|inconsistency_tolerance|relative_pivot|"
    "k[A-Z][a-z]+[A-Za-z]*)\\b|--[a-z]");

// The messages gathered from the provoked failures, with where each came from.
struct Messages {
  std::vector<std::pair<std::string, std::string>> seen;
  void Add(const std::string& where, const char* message) {
    EXPECT_NE(std::string(message), "") << where << ": no message";
    seen.emplace_back(where, message);
  }
  // Adds mem's message after `flag` (which must be a failure).
  void After(const std::string& where, int flag, void* mem) {
    EXPECT_NE(flag, DLM_SUCCESS) << where;
    Add(where, DLMGetLastErrorMessage(mem));
  }
};

int NegativeMass(sunrealtype, const sunrealtype*, sunrealtype* M, void*) {
  M[0] = -1.0, M[1] = 0.0, M[2] = 0.0, M[3] = -1.0;
  return 0;
}
int NegativeBlocks(sunrealtype, const sunrealtype*, sunrealtype* blocks, void* user_data) {
  for (int i = 0; i < 2 * static_cast<const ChainModel*>(user_data)->links; ++i) blocks[i] = -1.0;
  return 0;
}
int ZeroValues(sunrealtype, const sunrealtype*, sunrealtype* values, void* user_data) {
  const ChainModel* chain = static_cast<const ChainModel*>(user_data);
  for (sunindextype p = 0; p < ChainNnz(chain->links); ++p) values[p] = 0.0;
  return 0;
}
int Weight(sunrealtype, const sunrealtype*, sunrealtype* W, void* user_data) {
  return testing::ChainDenseMass(0.0, nullptr, W, user_data);
}
int Fails(sunrealtype, const sunrealtype*, sunrealtype*, void*) { return -1; }
int ImplicitNothing(sunrealtype, N_Vector, N_Vector ydot, void*) {
  N_VConst(0.0, ydot);
  return 0;
}

// Runs a chain memory under ERKStep (fixed h = 0.002, 20 steps, f = NULL) and adds the message
// of its attachment's or its run's failure.
void ChainFailure(Messages* messages, const std::string& where, void* mem, ChainModel* chain) {
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y(N_VNew_Serial(4 * chain->links, ctx.get()));
  ChainStart(chain->links, N_VGetArrayPointer(y.get()));
  internal::ErkStepHandle erk(ERKStepCreate(ChainFreeFall, 0.0, y.get(), ctx.get()));
  sun::erk::SetFixedStep(erk.get(), 0.002);
  int flag = DLMAttachERKStep(mem, erk.get(), nullptr, nullptr, nullptr, 0.0, y.get(), 0.002);
  double t = 0.0;
  if (flag == DLM_SUCCESS) flag = sun::erk::Evolve(erk.get(), 0.04, y.get(), &t, ARK_NORMAL);
  messages->After(where, flag, mem);
}

TEST(CApiFailures, EveryMessageNamesCFunctionsAndConstants) {
  Messages messages;
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y = Start(ctx.get());
  // The calls: a NULL memory, bad sizes, bad values, a model fixed by an attachment.
  messages.After("NULL memory", DLMSetFormulation(nullptr, DLM_DISCRETE), nullptr);
  void* none = nullptr;
  messages.After("DLMCreate", DLMCreate(0, 1, &none), nullptr);
  Pendulum pendulum;
  void* mem = PendulumMemory(&pendulum);
  messages.After("DLMSetFormulation", DLMSetFormulation(mem, 9), mem);
  messages.After("DLMSetWeighting", DLMSetWeighting(mem, 9, 0), mem);
  messages.After("DLMSetLinearSolver", DLMSetLinearSolver(mem, 9), mem);
  messages.After("DLMSetRankDeficient", DLMSetRankDeficient(mem, 9), mem);
  messages.After("DLMSetBaumgarteGains", DLMSetBaumgarteGains(mem, -1.0, 0.0), mem);
  messages.After("DLMSetMassBlocks", DLMSetMassBlocks(mem, 3, nullptr, 1), mem);
  messages.After("DLMSetVelocityConstraintFns",
                 DLMSetVelocityConstraintFns(mem, 5, nullptr, nullptr, RodAcc), mem);
  messages.After("DLMSetForcesFn", DLMSetForcesFn(mem, nullptr), mem);
  const sunindextype row_ptr[] = {1, 2}, col_idx[] = {0};
  messages.After("DLMSetJacobianSparsity", DLMSetJacobianSparsity(mem, 1, row_ptr, col_idx), mem);
  messages.After("DLMSetVelocityConstraintSparsity",
                 DLMSetVelocityConstraintSparsity(mem, 1, row_ptr, col_idx), mem);
  messages.After("DLMGetNumRhsEvals before attaching", DLMGetNumRhsEvals(mem, nullptr), mem);
  long count = 0;
  messages.After("DLMGetNumStepStarts before attaching", DLMGetNumStepStarts(mem, &count), mem);
  messages.After("DLMDetachERKStep before attaching", DLMDetachERKStep(mem, 0.0, y.get()), mem);
  messages.After("DLMDetachCVode before DLMCVodeInit", DLMDetachCVode(mem), mem);
  {
    internal::ErkStepHandle erk(ERKStepCreate(FreeFall, 0.0, y.get(), ctx.get()));
    sun::erk::SetFixedStep(erk.get(), 0.01);
    messages.After("DLMAttachERKStep NULL",
                   DLMAttachERKStep(mem, nullptr, nullptr, nullptr, nullptr, 0.0, y.get(), 0.01),
                   mem);
    messages.After("DLMAttachERKStep h",
                   DLMAttachERKStep(mem, erk.get(), nullptr, nullptr, nullptr, 0.0, y.get(), -1.0),
                   mem);
    messages.After(
        "DLMAttachERKStep t0",
        DLMAttachERKStep(mem, erk.get(), nullptr, nullptr, nullptr, std::nan(""), y.get(), 0.01),
        mem);
    internal::NVectorHandle short_y(N_VNew_Serial(3, ctx.get()));
    messages.After(
        "DLMAttachERKStep y0 length",
        DLMAttachERKStep(mem, erk.get(), nullptr, nullptr, nullptr, 0.0, short_y.get(), 0.01), mem);
    N_VGetArrayPointer(y.get())[3] = std::nan("");
    messages.After("DLMAttachERKStep y0 NaN",
                   DLMAttachERKStep(mem, erk.get(), nullptr, nullptr, nullptr, 0.0, y.get(), 0.01),
                   mem);
    N_VGetArrayPointer(y.get())[3] = 0.0;
    ASSERT_EQ(DLMAttachERKStep(mem, erk.get(), nullptr, nullptr, nullptr, 0.0, y.get(), 0.01),
              DLM_SUCCESS)
        << DLMGetLastErrorMessage(mem);
    messages.After("a setter after attaching", DLMSetFormulation(mem, DLM_CLASSICAL), mem);
    messages.After("DLMDetachERKStep with f = NULL", DLMDetachERKStep(mem, 0.0, y.get()), mem);
  }
  DLMFree(&mem);
  // The attachments: an incomplete model, refused set-ups, a back end the model cannot use.
  {
    void* incomplete = nullptr;
    ASSERT_EQ(DLMCreate(2, 1, &incomplete), DLM_SUCCESS);
    internal::ErkStepHandle erk(ERKStepCreate(FreeFall, 0.0, y.get(), ctx.get()));
    messages.After(
        "incomplete model",
        DLMAttachERKStep(incomplete, erk.get(), nullptr, nullptr, nullptr, 0.0, y.get(), 0.01),
        incomplete);
    DLMFree(&incomplete);
  }
  {
    Pendulum p;
    void* m = PendulumMemory(&p);
    void* ark = ARKStepCreate(FreeFall, ImplicitNothing, 0.0, y.get(), ctx.get());
    messages.After("ImEx ARKStep",
                   DLMAttachARKStep(m, ark, FreeFall, nullptr, nullptr, 0.0, y.get(), 0.01), m);
    sun::ark::Free(&ark);
    ark = ARKStepCreate(FreeFall, nullptr, 0.0, y.get(), ctx.get());
    SUNMatrix M = SUNDenseMatrix(4, 4, ctx.get());
    SUNLinearSolver LS = SUNLinSol_Dense(y.get(), M, ctx.get());
    sun::ark::SetMassLinearSolver(ark, LS, M, SUNTRUE);
    messages.After("ARKStep with a mass matrix solver",
                   DLMAttachARKStep(m, ark, FreeFall, nullptr, nullptr, 0.0, y.get(), 0.01), m);
    sun::ark::Free(&ark);
    SUNLinSolFree(LS);
    SUNMatDestroy(M);
    DLMFree(&m);
  }
  // An attachment of the pendulum at t0 = kFaultTime that `configure` makes fail.
  const auto refused = [&](const std::string& where, const std::function<void(void*)>& configure,
                           Fault fault) {
    Pendulum p;
    p.fault = fault;
    void* m = PendulumMemory(&p);
    configure(m);
    internal::ErkStepHandle erk(ERKStepCreate(FreeFall, 0.0, y.get(), ctx.get()));
    messages.After(
        where, DLMAttachERKStep(m, erk.get(), nullptr, nullptr, nullptr, kFaultTime, y.get(), 0.01),
        m);
    DLMFree(&m);
  };
  refused(
      "a sparse back end for a dense model",
      [](void* m) { EXPECT_EQ(DLMSetLinearSolver(m, DLM_LINEAR_SOLVER_KLU), DLM_SUCCESS); },
      Fault::kNone);
  refused(
      "a mass that is not positive definite",
      [](void* m) { EXPECT_EQ(DLMSetMassFn(m, NegativeMass, 1), DLM_SUCCESS); }, Fault::kNone);
  refused(
      "a failure at the start", [](void*) {}, Fault::kStartFatal);
  // The integrations: every fault under every integrator.
  for (Fault fault : {Fault::kForcesFatal, Fault::kForcesRecoverable, Fault::kForcesNonFinite,
                      Fault::kStartFatal, Fault::kSingular}) {
    for (Integrator integrator :
         {Integrator::kErkFixed, Integrator::kArkAdaptive, Integrator::kCvode}) {
      Pendulum p;
      p.fault = fault;
      void* m = PendulumMemory(&p);
      const Outcome outcome = RunUnder(m, integrator);
      messages.Add(std::string(Name(integrator)) + " fault", outcome.message.c_str());
      DLMFree(&m);
    }
  }
  {
    Pendulum p;
    p.fault = Fault::kSingular;
    void* m = PendulumMemory(&p);
    ASSERT_EQ(DLMSetRankDeficient(m, DLM_RANK_LEAST_SQUARES), DLM_SUCCESS);
    // C = 0 while Ċy − ḋ = 2|y|² > 0: no multiplier satisfies the set (least squares says so).
    const Outcome outcome = RunUnder(m, Integrator::kErkFixed);
    EXPECT_EQ(outcome.dlm_flag, DLM_SINGULAR_MATRIX);
    messages.Add("an inconsistent set under least squares", outcome.message.c_str());
    DLMFree(&m);
  }
  // The sparse back ends: a singular S in the fused sweeps and in KLU, a mass block that is not
  // positive definite, a user weighting with a sparse back end, a failing sparse callback.
  ChainModel chain = {4, 9.81};
  for (int solver : {DLM_LINEAR_SOLVER_AUTO, DLM_LINEAR_SOLVER_KLU, DLM_LINEAR_SOLVER_CHOLESKY}) {
    void* m = testing::ChainMemory(&chain, testing::ChainMass::kNone);
    ASSERT_EQ(DLMSetSparseJacobianFn(m, ZeroValues), DLM_SUCCESS);
    ASSERT_EQ(DLMSetLinearSolver(m, solver), DLM_SUCCESS);
    ChainFailure(&messages, "singular sparse S, solver " + std::to_string(solver), m, &chain);
    DLMFree(&m);
  }
  {
    void* m = testing::ChainMemory(&chain, testing::ChainMass::kNone);
    ASSERT_EQ(DLMSetSparseJacobianFn(m, ZeroValues), DLM_SUCCESS);
    ASSERT_EQ(DLMSetRankDeficient(m, DLM_RANK_LEAST_SQUARES), DLM_SUCCESS);
    ChainFailure(&messages, "inconsistent sparse set under least squares", m, &chain);
    DLMFree(&m);
  }
  {
    void* m = testing::ChainMemory(&chain, testing::ChainMass::kNone);
    ASSERT_EQ(DLMSetMassBlocks(m, 1, NegativeBlocks, 1), DLM_SUCCESS);
    ChainFailure(&messages, "a mass block that is not positive definite", m, &chain);
    DLMFree(&m);
  }
  {
    void* m = testing::ChainMemory(&chain, testing::ChainMass::kNone);
    ASSERT_EQ(DLMSetWeightMatrixFns(m, Weight, Weight), DLM_SUCCESS);
    ASSERT_EQ(DLMSetLinearSolver(m, DLM_LINEAR_SOLVER_BANDED), DLM_SUCCESS);
    ChainFailure(&messages, "a user weighting with a sparse back end", m, &chain);
    DLMFree(&m);
  }
  {
    void* m = testing::ChainMemory(&chain, testing::ChainMass::kNone);
    ASSERT_EQ(DLMSetSparseJacobianFn(m, Fails), DLM_SUCCESS);
    ChainFailure(&messages, "a failing sparse Jacobian", m, &chain);
    DLMFree(&m);
  }
  // CVODE: its detach without f.
  {
    Pendulum p;
    void* m = PendulumMemory(&p);
    void* cvode = CVodeCreate(CV_ADAMS, ctx.get());
    ASSERT_EQ(DLMCVodeInit(m, cvode, nullptr, nullptr, 0.0, y.get()), DLM_SUCCESS)
        << DLMGetLastErrorMessage(m);
    messages.After("DLMDetachCVode with f = NULL", DLMDetachCVode(m), m);
    CVodeFree(&cvode);
    DLMFree(&m);
  }

  for (const auto& [where, message] : messages.seen) {
    std::cout << where << ": " << message << "\n";
    std::smatch match;
    EXPECT_FALSE(std::regex_search(message, match, kCxxNames))
        << where << ": '" << match.str() << "' in: " << message;
  }
  EXPECT_GE(messages.seen.size(), 50u);
}

}  // namespace
}  // namespace dlm
