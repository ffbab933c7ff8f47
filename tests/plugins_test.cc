// SPDX-License-Identifier: BSD-3-Clause
// Tests of the plugins for a user's own integrator (ErkPlugin, ArkStepPlugin, CvodePlugin),
// each through a small user program (support/plugin_programs.h): every stage sees the start of
// its own step; a linear constraint is met after one step from an inconsistent start where the
// plugin promises it; the violation stays bounded; a failing callback stops the run with its
// message; a sparse model gets the sparse back end of MakeConstrainedRhs; ImEx and mass
// matrices are refused; Detach gives the program its RHS back.
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <iostream>
#include <map>
#include <string>

#include "dlm/arkstep_plugin.h"
#include "dlm/constrained_rhs.h"
#include "dlm/cvode_plugin.h"
#include "dlm/erk_plugin.h"
#include "dlm/error.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/internal/sundials_handles.h"
#include "problems/inclined_line.h"
#include "problems/pendulum.h"
#include "support/plugin_programs.h"
#include "support/test_models.h"

namespace dlm {
namespace testing {
namespace {

struct Case {
  const char* name;
  std::unique_ptr<PluginProgram> (*make)(const MechanicalSystem&, const ProgramOptions&);
  double h;             // 0: adaptive (ERK/ARK); CVODE ignores it
  bool one_step_exact;  // the plugin's promise
};

const Case kCases[] = {
    {"erkstep-fixed", &MakeErkStepProgram, 0.01, true},
    {"arkstep-fixed", &MakeArkStepProgram, 0.01, true},
    {"arkstep-adaptive", &MakeArkStepProgram, 0.0, true},
    {"cvode-adams", &MakeCvodeProgram, 0.0, false},
};

Vector PendulumStart() {
  Vector s(4);
  s << 1.0, 0.0, 0.0, 0.0;
  return s;
}

// Records every evaluation's step start and checks it against the accepted steps.
class StartChecker : public StageObserver {
 public:
  explicit StartChecker(const MechanicalSystem& model) : model_(model), P_(model.nc()) {}
  void OnStage(double t, const double*, const double*, const StepStart& start) override {
    ++stages_;
    starts_[start.t] = start.P;
    if (start.h > 0.0 && (t < start.t - 1e-14 || t > start.t + start.h * (1 + 1e-12))) {
      ++outside_;
    }
  }
  // After a run with output after every step: each recorded start is an accepted (t_n, x_n).
  void Accepted(double t, const double* state) {
    Eigen::Map<const Vector> x(state, model_.nq());
    model_.Constraint(t, x, P_);
    accepted_[t] = P_;
  }
  // Largest |P_n(stage) − P(x_n)| over the starts; -1 when a start is not an accepted time.
  double MaxStartMismatch(long* unknown) const {
    double worst = 0.0;
    *unknown = 0;
    for (const auto& [t, P] : starts_) {
      auto it = accepted_.lower_bound(t - 1e-13);
      if (it == accepted_.end() || std::abs(it->first - t) > 1e-13) {
        ++*unknown;
        continue;
      }
      worst = std::max(worst, (P - it->second).cwiseAbs().maxCoeff());
    }
    return worst;
  }
  long stages() const { return stages_; }
  long outside() const { return outside_; }

 private:
  const MechanicalSystem& model_;
  Vector P_;
  std::map<double, Vector> starts_, accepted_;
  long stages_ = 0, outside_ = 0;
};

TEST(Plugins, EveryStageSeesTheStartOfItsStep) {
  for (const Case& c : kCases) {
    Pendulum pendulum(1.0, 1.0, 9.8);
    ProgramOptions options;
    options.h = c.h;
    auto program = c.make(pendulum, options);
    StartChecker checker(pendulum);
    program->set_observer(&checker);
    const RunSummary s =
        program->Run(0.0, PendulumStart(), 2.0, 0.0,
                     [&](long, double t, const double* state) { checker.Accepted(t, state); });
    ASSERT_TRUE(s.ok()) << c.name << ": " << s.message;
    long unknown = 0;
    const double mismatch = checker.MaxStartMismatch(&unknown);
    std::cout << c.name << ": " << s.steps << " steps, " << checker.stages()
              << " evaluations, starts not at an accepted step " << unknown
              << ", max |P_n − P(x_n)| " << mismatch << ", stages outside [t_n, t_n + h] "
              << checker.outside() << "\n";
    EXPECT_EQ(unknown, 0) << c.name;
    EXPECT_EQ(checker.outside(), 0) << c.name;
    // ERKStep/ARKStep: the recorded start is bitwise; CVODE: recovered to round-off.
    EXPECT_LE(mismatch, c.one_step_exact ? 0.0 : 1e-13) << c.name;
  }
}

TEST(Plugins, LinearConstraintMetAfterOneStepWhereTheyPromiseIt) {
  for (const Case& c : kCases) {
    InclinedLine line(1.0, 9.8, 0.3);
    ProgramOptions options;
    options.h = c.h;
    options.rtol = 1e-6;
    options.atol = 1e-8;
    auto program = c.make(line, options);
    Vector start(4);
    start << 0.0, 0.1, 1.0, 0.5;  // off the line, velocity not along it
    std::vector<double> P_after;
    const RunSummary s =
        program->Run(0.0, start, 0.5, 0.0, [&](long step, double t, const double* st) {
          Vector P(1);
          line.Constraint(t, Eigen::Map<const Vector>(st, 2), P);
          if (step > 0) P_after.push_back(std::abs(P[0]));
        });
    ASSERT_TRUE(s.ok()) << c.name << ": " << s.message;
    ASSERT_GE(P_after.size(), 2u);
    std::cout << c.name << ": |P| after step 1: " << P_after[0] << ", at the end " << P_after.back()
              << "\n";
    if (c.one_step_exact) {
      EXPECT_LT(P_after[0], 1e-14) << c.name;
    }
    EXPECT_LT(P_after.back(), 1e-9) << c.name << ": pulled back";
  }
}

TEST(Plugins, ViolationStaysBoundedOnThePendulum) {
  for (const Case& c : kCases) {
    Pendulum pendulum(1.0, 1.0, 9.8);
    ProgramOptions options;
    options.h = c.h;
    auto program = c.make(pendulum, options);
    const RunSummary s = program->Run(0.0, PendulumStart(), 20.0, 0.5, nullptr);
    ASSERT_TRUE(s.ok()) << c.name << ": " << s.message;
    std::cout << c.name << ": " << s.steps << " steps, " << s.rhs_evals << " evaluations, max |P| "
              << s.max_abs_P << ", max |V| " << s.max_abs_V << "\n";
    EXPECT_LT(s.max_abs_P, 1e-7) << c.name;
    EXPECT_LT(s.max_abs_V, 1e-6) << c.name;
  }
}

// The pendulum whose constraint Jacobian fails after t = 0.05.
class FailingPendulum : public Pendulum {
 public:
  FailingPendulum() : Pendulum(1.0, 1.0, 9.8) {}
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override {
    if (t > 0.05) throw Error(ReturnCode::kCallbackFailed, "the test's Jacobian fails here");
    Pendulum::ConstraintJacobian(t, x, C);
  }
};

TEST(Plugins, AFailingCallbackStopsTheRunWithItsMessage) {
  for (const Case& c : kCases) {
    FailingPendulum pendulum;
    ProgramOptions options;
    options.h = c.h;
    auto program = c.make(pendulum, options);
    const RunSummary s = program->Run(0.0, PendulumStart(), 1.0, 0.1, nullptr);
    std::cout << c.name << ": " << s.message << "\n";
    EXPECT_EQ(s.status, ReturnCode::kCallbackFailed) << c.name;
    EXPECT_NE(s.message.find("the test's Jacobian fails here"), std::string::npos) << c.name;
    EXPECT_LT(s.t_final, 0.11) << c.name;
  }
}

TEST(Plugins, ASparseModelGetsTheSparseBackEndOfTheLibrary) {
  Pendulum pendulum(1.0, 1.0, 9.8);
  DenseAsSparse sparse(pendulum);
  MultiplierOptions multiplier;
  const std::string expected = MakeConstrainedRhs(sparse, multiplier)->LinearSolverDescription();
  for (const Case& c : kCases) {
    for (bool own_rhs : {true, false}) {  // the program's RHS, or f = NULL (dlm's free motion)
      ProgramOptions options;
      options.h = c.h;
      options.own_rhs = own_rhs;
      auto program = c.make(sparse, options);
      const RunSummary s = program->Run(0.0, PendulumStart(), 2.0, 0.5, nullptr);
      ASSERT_TRUE(s.ok()) << c.name << ": " << s.message;
      std::cout << c.name << (own_rhs ? ", own f: " : ", f = NULL: ") << s.linear_solver
                << ", max |P| " << s.max_abs_P << "\n";
      EXPECT_EQ(s.linear_solver, expected) << c.name;
      EXPECT_NE(s.linear_solver, "dense") << c.name;
      EXPECT_LT(s.max_abs_P, 1e-7) << c.name;
    }
  }
}

int FreeFall(double, N_Vector y, N_Vector ydot, void*) {
  const double* s = N_VGetArrayPointer(y);
  double* d = N_VGetArrayPointer(ydot);
  d[0] = s[2], d[1] = s[3], d[2] = 0.0, d[3] = -9.8;
  return 0;
}

TEST(ArkStepPlugin, FixedStepsEvaluateOncePerStageAsErkStepDoes) {
  const double h = 0.01;
  internal::ContextHandle ctx = internal::MakeContext();
  Pendulum pendulum(1.0, 1.0, 9.8);
  // The same set-up through ERKStep and ARKStep: the same stepping layer, bit for bit.
  internal::NVectorHandle ye(N_VNew_Serial(4, ctx.get())), ya(N_VNew_Serial(4, ctx.get()));
  for (N_Vector y : {ye.get(), ya.get()}) {
    N_VConst(0.0, y);
    N_VGetArrayPointer(y)[0] = 1.0;
  }
  internal::ErkStepHandle erk(ERKStepCreate(FreeFall, 0.0, ye.get(), ctx.get()));
  void* ark = ARKStepCreate(FreeFall, nullptr, 0.0, ya.get(), ctx.get());
  ARKodeButcherTable table = ARKodeButcherTable_LoadERK(ARKODE_ZONNEVELD_5_3_4);
  ERKStepSetTable(erk.get(), table);
  ARKStepSetTables(ark, table->q, table->p, nullptr, table);
  sun::erk::SetFixedStep(erk.get(), h);
  sun::ark::SetFixedStep(ark, h);
  ErkPlugin erk_plugin(pendulum);
  ArkStepPlugin ark_plugin(pendulum);
  ASSERT_EQ(erk_plugin.Attach(erk.get(), FreeFall, nullptr, nullptr, 0.0, ye.get(), h), 0);
  ASSERT_EQ(ark_plugin.Attach(ark, FreeFall, nullptr, nullptr, 0.0, ya.get(), h), 0)
      << ark_plugin.last_error();
  double max_difference = 0.0;
  const long steps = 200;
  for (long k = 0; k < steps; ++k) {
    double t = 0.0;
    ASSERT_GE(sun::erk::Evolve(erk.get(), 10.0, ye.get(), &t, ARK_ONE_STEP), 0);
    ASSERT_GE(sun::ark::Evolve(ark, 10.0, ya.get(), &t, ARK_ONE_STEP), 0) << ark_plugin.last_error();
    for (int i = 0; i < 4; ++i) {
      max_difference = std::max(max_difference, std::abs(N_VGetArrayPointer(ye.get())[i] -
                                                         N_VGetArrayPointer(ya.get())[i]));
    }
  }
  long nfe = 0, nfi = 0;
  sun::ark::GetNumRhsEvals(ark, &nfe, &nfi);
  std::cout << "ARKStep fixed: " << steps << " steps, ARKStep's fe calls " << nfe
            << ", constrained evaluations " << ark_plugin.counters().rhs_evals << " (reused "
            << ark_plugin.reused_evaluations() << "), ERKStep's " << erk_plugin.counters().rhs_evals
            << "; largest difference from ERKStep's states " << max_difference << "\n";
  // The same method and step starts; ARKStep forms the stages with other vector operations.
  EXPECT_LT(max_difference, 1e-13);
  if (sun::kArkStepCallsAfterStep) {  // SUNDIALS 6.4
    EXPECT_EQ(nfe, steps * (table->stages + 1) + 1) << "one extra call per step (Hermite)";
    EXPECT_EQ(ark_plugin.reused_evaluations(), steps - 1) << "the extra call serves stage 0";
  } else {  // 7.x: no extra call, nothing to reuse
    EXPECT_EQ(nfe, steps * table->stages);
    EXPECT_EQ(ark_plugin.reused_evaluations(), 0);
  }
  EXPECT_LE(ark_plugin.counters().rhs_evals, steps * table->stages + 2);
  ARKodeButcherTable_Free(table);
  sun::ark::Free(&ark);
}

int ImplicitPart(double, N_Vector, N_Vector ydot, void*) {
  N_VConst(0.0, ydot);
  return 0;
}

TEST(ArkStepPlugin, RefusesImExAndMassMatrices) {
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y(N_VNew_Serial(4, ctx.get()));
  N_VConst(0.0, y.get());
  N_VGetArrayPointer(y.get())[0] = 1.0;
  Pendulum pendulum(1.0, 1.0, 9.8);
  {
    void* imex = ARKStepCreate(FreeFall, ImplicitPart, 0.0, y.get(), ctx.get());
    ArkStepPlugin plugin(pendulum);
    EXPECT_EQ(plugin.Attach(imex, FreeFall, nullptr, nullptr, 0.0, y.get(), 0.01),
              static_cast<int>(ReturnCode::kIllInput));
    std::cout << plugin.last_error() << "\n";
    EXPECT_NE(plugin.last_error().find("implicit part fi"), std::string::npos);
    sun::ark::Free(&imex);
  }
  {
    void* mem = ARKStepCreate(FreeFall, nullptr, 0.0, y.get(), ctx.get());
    SUNMatrix M = SUNDenseMatrix(4, 4, ctx.get());
    SUNLinearSolver LS = SUNLinSol_Dense(y.get(), M, ctx.get());
    sun::ark::SetMassLinearSolver(mem, LS, M, SUNFALSE);
    ArkStepPlugin plugin(pendulum);
    EXPECT_EQ(plugin.Attach(mem, FreeFall, nullptr, nullptr, 0.0, y.get(), 0.01),
              static_cast<int>(ReturnCode::kIllInput));
    std::cout << plugin.last_error() << "\n";
    EXPECT_NE(plugin.last_error().find("mass matrix"), std::string::npos);
    sun::ark::Free(&mem);
    SUNLinSolFree(LS);
    SUNMatDestroy(M);
  }
}

TEST(Plugins, DetachGivesTheProgramItsRhsBack) {
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y(N_VNew_Serial(4, ctx.get()));
  N_VConst(0.0, y.get());
  N_VGetArrayPointer(y.get())[0] = 1.0;
  Pendulum pendulum(1.0, 1.0, 9.8);
  internal::ErkStepHandle erk(ERKStepCreate(FreeFall, 0.0, y.get(), ctx.get()));
  sun::erk::SetFixedStep(erk.get(), 0.01);
  ErkPlugin plugin(pendulum);
  ASSERT_EQ(plugin.Attach(erk.get(), FreeFall, nullptr, nullptr, 0.0, y.get(), 0.01), 0);
  double t = 0.0;
  ASSERT_GE(sun::erk::Evolve(erk.get(), 0.5, y.get(), &t, ARK_NORMAL), 0);
  const long evals = plugin.counters().rhs_evals;
  ASSERT_EQ(plugin.Detach(t, y.get()), 0) << plugin.last_error();
  const double y_before = N_VGetArrayPointer(y.get())[3];
  ASSERT_GE(sun::erk::Evolve(erk.get(), 1.0, y.get(), &t, ARK_NORMAL), 0);
  EXPECT_EQ(plugin.counters().rhs_evals, evals) << "dlm's RHS is no longer called";
  EXPECT_NEAR(N_VGetArrayPointer(y.get())[3], y_before - 9.8 * 0.5, 1e-9) << "free fall";
  EXPECT_LT(plugin.Detach(t, y.get()), 0) << "nothing attached any more";
}

TEST(CvodePlugin, RefusesAnOrderCapAboveEight) {
  CvodePluginOptions options;
  options.max_order = 9;
  Pendulum pendulum(1.0, 1.0, 9.8);
  EXPECT_THROW(CvodePlugin(pendulum, MultiplierOptions(), options), Error);
}

TEST(CvodePlugin, PullsAnInconsistentStartOntoTheConstraints) {
  Pendulum pendulum(1.0, 1.0, 9.8);
  ProgramOptions options;
  auto program = MakeCvodeProgram(pendulum, options);
  Vector start(4);
  start << 1.05, 0.0, 0.0, 0.1;  // |P| ≈ 0.1, C y = 0 but off the circle
  double first_P = -1.0;
  const RunSummary s =
      program->Run(0.0, start, 5.0, 0.1, [&](long step, double t, const double* st) {
        Vector P(1);
        pendulum.Constraint(t, Eigen::Map<const Vector>(st, 2), P);
        if (step == 1) first_P = std::abs(P[0]);
      });
  ASSERT_TRUE(s.ok()) << s.message;
  std::cout << "CVODE from |P| = 0.1: " << s.steps << " steps, |P| at t = 0.1 " << first_P
            << ", max |P| over the steps " << s.max_abs_P << "\n";
  EXPECT_LT(first_P, 1e-8);
  EXPECT_LT(s.max_abs_P, 1e-7);
}

}  // namespace
}  // namespace testing
}  // namespace dlm
