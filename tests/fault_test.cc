// SPDX-License-Identifier: BSD-3-Clause
// Faults met during a run, through the C++ API and the drivers a user calls (docs/faults.md "Bad
// input and faults"): NaN produced by the model (retried with a smaller step when the integrator
// can cut it, fatal with the component and the time when it persists), C Z Cᵀ singular on the
// dense and on every sparse back end (rank, size, time), a step too large for stability (growth
// detected, not a blow-up to inf), start values far from the manifold (pulled back), and user
// callbacks that throw or return error codes (SUNDIALS codes, message kept, nothing thrown).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "dlm/internal/callback_guard.h"
#include "dlm/internal/cvode_adams_driver.h"
#include "dlm/internal/erk_adaptive_driver.h"
#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/internal/mechanical_rhs.h"
#include "dlm/internal/sparse_mechanical_rhs.h"
#include "problems/problem_registry.h"
#include "support/test_models.h"

namespace dlm {
namespace {

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The pendulum whose force turns NaN in evaluations number [first, first + count) made at
// t >= t_fault (count < 0: from then on): a model that fails in the field.
class FaultyPendulum : public Pendulum {
 public:
  FaultyPendulum(double t_fault, long count) : Pendulum(1.0, 1.0, 9.8), t_fault_(t_fault),
                                               count_(count) {}
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override {
    Pendulum::Forces(t, x, y, f);
    if (t < t_fault_) return;
    if (count_ < 0 || faults_ < count_) {
      ++faults_;
      f[1] = std::numeric_limits<double>::quiet_NaN();
    }
  }
  long faults() const { return faults_; }

 private:
  double t_fault_;
  long count_;
  mutable long faults_ = 0;
};

// The pendulum whose force callback throws a std::exception at t >= 0.2 (a user bug).
class ThrowingPendulum : public Pendulum {
 public:
  ThrowingPendulum() : Pendulum(1.0, 1.0, 9.8) {}
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override {
    if (t >= 0.2) throw std::runtime_error("sensor table exhausted");
    Pendulum::Forces(t, x, y, f);
  }
};

Vector PendulumStart() {
  Vector s(4);
  s << 1.0, 0.0, 0.0, 0.0;
  return s;
}

AdaptiveStepOptions Adaptive() {
  AdaptiveStepOptions o;
  o.method = "merson";
  o.rtol = 1e-6;
  o.atol = 1e-8;
  return o;
}

TEST(NanDuringRun, FixedStepsStopWithTheComponentAndTheTime) {
  FaultyPendulum model(0.5, -1);
  MechanicalRhs rhs(model, MultiplierOptions());
  FixedStepOptions o;
  o.method = "rk4";
  o.h = 0.01;
  ErkFixedStepDriver driver(&rhs, o);
  const RunSummary s = driver.Run(0.0, PendulumStart(), 100, 1, nullptr);
  std::cout << "fixed steps, NaN from t = 0.5: " << s.message << "\n";
  EXPECT_EQ(s.status, ReturnCode::kNonFinite);
  EXPECT_TRUE(Contains(s.message, "f[1]")) << s.message;
  EXPECT_TRUE(Contains(s.message, "t = 0.5")) << s.message;
  EXPECT_LT(s.t_final, 0.5 + 1e-12);  // nothing after the fault counts as a result
}

TEST(NanDuringRun, AdaptiveStepsRetryATransientFaultWithASmallerStep) {
  FaultyPendulum model(0.5, 2);  // two NaN evaluations, then healthy again
  MechanicalRhs rhs(model, MultiplierOptions());
  ErkAdaptiveDriver driver(&rhs, Adaptive());
  const RunSummary s = driver.Run(0.0, PendulumStart(), 1.0, 0.0, nullptr);
  std::cout << "adaptive, transient NaN: status " << ToString(s.status) << ", "
            << s.rejected_steps << " rejected of " << s.steps << " steps, faults "
            << model.faults() << ", max |P| " << s.max_abs_P << "\n";
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(model.faults(), 2);
  EXPECT_GE(s.rejected_steps, 1);  // the failed attempt was cut, not accepted
  EXPECT_DOUBLE_EQ(s.t_final, 1.0);
  EXPECT_LT(s.max_abs_P, 1e-6);
}

TEST(NanDuringRun, AdaptiveStepsReportAPersistentFaultWithComponentAndTime) {
  FaultyPendulum model(0.5, -1);
  MechanicalRhs rhs(model, MultiplierOptions());
  ErkAdaptiveDriver driver(&rhs, Adaptive());
  const RunSummary s = driver.Run(0.0, PendulumStart(), 1.0, 0.0, nullptr);
  std::cout << "adaptive, persistent NaN: " << s.message << "\n";
  EXPECT_EQ(s.status, ReturnCode::kNonFinite);
  EXPECT_TRUE(Contains(s.message, "f[1]")) << s.message;
  EXPECT_TRUE(Contains(s.message, "t = 0.5")) << s.message;
  EXPECT_GE(s.rejected_steps, 1);
  EXPECT_LT(s.t_final, 0.5);
}

TEST(NanDuringRun, CvodeAdamsReportsAPersistentFaultWithComponentAndTime) {
  FaultyPendulum model(0.5, -1);
  MechanicalRhs rhs(model, MultiplierOptions());
  CvodeAdamsOptions o;
  o.rtol = 1e-6;
  o.atol = 1e-8;
  o.max_steps = 20000;  // the steps shrink towards t = 0.5; do not wait for a million
  CvodeAdamsDriver driver(&rhs, o);
  const RunSummary s = driver.Run(0.0, PendulumStart(), 1.0, 0.0, nullptr);
  std::cout << "cvode-adams, persistent NaN: " << s.message << "\n";
  EXPECT_FALSE(s.ok());
  EXPECT_TRUE(Contains(s.message, "f[1]")) << s.message;
  EXPECT_LT(s.t_final, 0.5);
}

// A singular C Z Cᵀ through a whole run: the message names the rank, the size and the time.
void ExpectSingularRun(SteppedRhs* rhs, const Vector& start, const std::string& rank_text) {
  FixedStepOptions o;
  o.method = "rk4";
  o.h = 0.01;
  ErkFixedStepDriver driver(rhs, o);
  const RunSummary s = driver.Run(0.25, start, 10, 1, nullptr);
  std::cout << rhs->LinearSolverDescription().substr(0, 40) << ": " << s.message << "\n";
  EXPECT_EQ(s.status, ReturnCode::kSingularMatrix);
  EXPECT_TRUE(Contains(s.message, rank_text)) << s.message;
  EXPECT_TRUE(Contains(s.message, "t = 0.25")) << s.message;
  EXPECT_EQ(s.steps, 0);
}

TEST(SingularConstraints, RedundantConstraintsDenseNameRankSizeAndTime) {
  testing::RedundantPendulum model;
  MechanicalRhs rhs(model, MultiplierOptions());
  Vector start(4);
  start << 0.6, -0.8, 0.0, 0.0;
  ExpectSingularRun(&rhs, start, "rank 1 of 2");
}

TEST(SingularConstraints, ZeroLengthPendulumDenseNamesRankSizeAndTime) {
  Pendulum model(1.0, 1.0, 9.8);
  MechanicalRhs rhs(model, MultiplierOptions());
  ExpectSingularRun(&rhs, Vector::Zero(4), "rank 0 of 1");
}

TEST(SingularConstraints, RedundantConstraintsEverySparseBackEndNamesRankSizeAndTime) {
  testing::RedundantPendulum inner;
  testing::DenseAsSparse model(inner);
  Vector start(4);
  start << 0.6, -0.8, 0.0, 0.0;
  for (LinearSolverKind kind : {LinearSolverKind::kDense, LinearSolverKind::kKlu,
                                LinearSolverKind::kCholesky, LinearSolverKind::kBanded}) {
    SCOPED_TRACE(ToString(kind));
    MultiplierOptions options;
    options.linear_solver.kind = kind;
    SparseMechanicalRhs rhs(model, options);
    ExpectSingularRun(&rhs, start, "rank 1 of 2");
  }
}

TEST(SingularConstraints, SingularConfigurationOfAChainOnTheSparsePath) {
  // Every node of a 3-link chain at the pivot: all links have length zero, C = 0.
  const ProblemInstance chain = MakeProblem(FindProblem("chain"), {{"links", 3.0}});
  for (LinearSolverKind kind :
       {LinearSolverKind::kKlu, LinearSolverKind::kCholesky, LinearSolverKind::kBanded}) {
    SCOPED_TRACE(ToString(kind));
    MultiplierOptions options;
    options.linear_solver.kind = kind;
    std::unique_ptr<SteppedRhs> rhs = chain.MakeRhs(options);
    ExpectSingularRun(rhs.get(), Vector::Zero(rhs->state_size()), "rank 0 of 3");
  }
}

TEST(StepTooLarge, GrowthIsDetectedAndReportedBeforeOverflow) {
  // rk4's stability limit on the 100-link chain is about 0.54/√N = 0.054 (docs/notes/bench_scaling.md).
  const ProblemInstance chain = MakeProblem(FindProblem("chain"), {{"links", 100.0}});
  const Vector start = chain.StartState(chain.x0, chain.y0);
  for (double h : {0.01, 0.1}) {
    std::unique_ptr<SteppedRhs> rhs = chain.MakeRhs(MultiplierOptions());
    FixedStepOptions o;
    o.method = "rk4";
    o.h = h;
    ErkFixedStepDriver driver(rhs.get(), o);
    const RunSummary s = driver.Run(0.0, start, static_cast<long>(std::lround(5.0 / h)), 1,
                                    nullptr);
    std::cout << "chain N=100 rk4 h=" << h << ": " << ToString(s.status) << " " << s.message
              << " (max |P| " << s.max_abs_P << ", max |V| " << s.max_abs_V << ")\n";
    if (h == 0.01) {
      EXPECT_TRUE(s.ok()) << s.message;  // a stable step is never called a blow-up
      EXPECT_LT(s.max_abs_P, 1e-6);
    } else {
      EXPECT_EQ(s.status, ReturnCode::kUnstable);
      EXPECT_TRUE(Contains(s.message, "too large")) << s.message;
      EXPECT_TRUE(std::isfinite(s.max_abs_P) && std::isfinite(s.max_abs_V));
      EXPECT_LT(s.t_final, 5.0);
    }
  }
}

TEST(StepTooLarge, MonitorCanBeSwitchedOffAndRejectsBadLimits) {
  FixedStepOptions o;
  std::string why;
  o.growth.growth = 0.5;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_TRUE(Contains(why, "growth")) << why;
  o.growth.growth = 0.0;
  EXPECT_TRUE(o.IsValid(&why)) << why;
}

TEST(FarFromManifold, FixedStepsPullTheStartBackInTheFirstSteps) {
  // Documented behaviour: the discrete multiplier removes P_n/h² in each step, so a start with
  // |x| = 2 (P = 3) or |x| = 30 (P = 899) is on the manifold after a few steps.
  for (double r : {2.0, 30.0}) {
    Pendulum model(1.0, 1.0, 9.8);
    MechanicalRhs rhs(model, MultiplierOptions());
    FixedStepOptions o;
    o.method = "rk4";
    o.h = 0.01;
    ErkFixedStepDriver driver(&rhs, o);
    Vector start(4);
    start << r, 0.0, 0.0, 0.0;
    Vector P(1), V(1);
    double P_after_3 = 0.0, P_last = 0.0;
    const RunSummary s = driver.Run(0.0, start, 100, 1, [&](long step, double t, const double* x) {
      rhs.Violations(t, x, P, V);
      if (step == 3) P_after_3 = std::abs(P[0]);
      P_last = std::abs(P[0]);
    });
    std::cout << "start |x| = " << r << ": |P| " << r * r - 1 << " -> " << P_after_3
              << " after 3 steps, " << P_last << " after 100\n";
    ASSERT_TRUE(s.ok()) << s.message;
    EXPECT_LT(P_after_3, 1e-6 * (r * r - 1));
    EXPECT_LT(P_last, 1e-6);
  }
}

TEST(FarFromManifold, AStartWhereTheFirstStepCannotReachItIsAClearError) {
  // At the pivot the constraint gives no direction to pull back along: refused at t = 0.
  Pendulum model(1.0, 1.0, 9.8);
  MechanicalRhs rhs(model, MultiplierOptions());
  ErkFixedStepDriver driver(&rhs, FixedStepOptions());
  const RunSummary s = driver.Run(0.0, Vector::Zero(4), 10, 1, nullptr);
  EXPECT_EQ(s.status, ReturnCode::kSingularMatrix);
  EXPECT_TRUE(Contains(s.message, "far from the constraint manifold")) << s.message;
}

TEST(UserCallback, AThrowingModelStopsTheRunWithItsMessage) {
  ThrowingPendulum model;
  MechanicalRhs rhs(model, MultiplierOptions());
  FixedStepOptions o;
  o.h = 0.01;
  ErkFixedStepDriver driver(&rhs, o);
  RunSummary s;
  EXPECT_NO_THROW(s = driver.Run(0.0, PendulumStart(), 50, 1, nullptr));
  std::cout << "throwing model: " << s.message << "\n";
  EXPECT_EQ(s.status, ReturnCode::kCallbackFailed);
  EXPECT_TRUE(Contains(s.message, "sensor table exhausted")) << s.message;
  EXPECT_LT(s.t_final, 0.2 + 1e-12);
}

TEST(UserCallback, ReturnedErrorCodesBecomeSundialsCodesWithTheirMessage) {
  Pendulum model(1.0, 1.0, 9.8);
  for (int code : {-7, 3}) {
    MechanicalRhs rhs(model, MultiplierOptions());
    rhs.set_free_motion([code](double, const double*, double*) { return code; });
    FixedStepOptions o;
    o.h = 0.01;
    ErkFixedStepDriver driver(&rhs, o);
    const RunSummary s = driver.Run(0.0, PendulumStart(), 5, 1, nullptr);
    std::cout << "free motion returning " << code << ": " << ToString(s.status) << " "
              << s.message << "\n";
    EXPECT_FALSE(s.ok());
    EXPECT_EQ(s.status, code < 0 ? ReturnCode::kCallbackFailed : ReturnCode::kRecoverable);
    EXPECT_TRUE(Contains(s.message, "returned " + std::to_string(code))) << s.message;
  }
}

TEST(UserCallback, GuardMapsEveryExceptionToASundialsCode) {
  CallbackError error;
  EXPECT_EQ(GuardCallback(&error, [] {}), 0);
  EXPECT_FALSE(error.failed());
  EXPECT_EQ(GuardCallback(&error, [] { throw Error(ReturnCode::kNonFinite, "nan in f"); }), 1);
  EXPECT_EQ(error.message(), "nan in f");
  // The first recoverable failure is kept against later recoverable ones (it is the cause) ...
  EXPECT_EQ(GuardCallback(&error, [] { throw Error(ReturnCode::kRecoverable, "later"); }), 1);
  EXPECT_EQ(error.message(), "nan in f");
  // ... and a fatal one replaces it, and is kept.
  EXPECT_EQ(GuardCallback(&error, [] { throw Error(ReturnCode::kSingularMatrix, "rank"); }), -1);
  EXPECT_EQ(error.code(), ReturnCode::kSingularMatrix);
  EXPECT_EQ(GuardCallback(&error, [] { throw std::out_of_range("other"); }), -1);
  EXPECT_EQ(error.message(), "rank");
  error.Clear();
  EXPECT_EQ(GuardCallback(&error, [] { throw Error(ReturnCode::kSingularMatrix, "rank"); }), -1);
  EXPECT_EQ(error.code(), ReturnCode::kSingularMatrix);
  error.Clear();
  EXPECT_EQ(GuardCallback(&error, [] { throw std::out_of_range("index 9"); }), -1);
  EXPECT_EQ(error.code(), ReturnCode::kCallbackFailed);
  EXPECT_EQ(error.message(), "index 9");
  error.Clear();
  EXPECT_EQ(GuardCallback(&error, [] { throw 42; }), -1);
  EXPECT_TRUE(Contains(error.message(), "unknown type")) << error.message();
}

TEST(SizeMismatch, StartStateOfTheWrongSizeIsRefused) {
  Pendulum model(1.0, 1.0, 9.8);
  MechanicalRhs rhs(model, MultiplierOptions());
  ErkFixedStepDriver driver(&rhs, FixedStepOptions());
  try {
    driver.Run(0.0, Vector::Zero(6), 1, 1, nullptr);
    ADD_FAILURE() << "expected Error(kIllInput)";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ReturnCode::kIllInput);
    EXPECT_TRUE(Contains(e.what(), "6 components")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "expects 4")) << e.what();
  }
}

TEST(NonFiniteInput, StartValuesAndParametersAreRefusedNamingTheComponent) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ProblemInstance p = MakeProblem(FindProblem("pendulum"), {});
  Vector y(2);
  y << 0.0, std::numeric_limits<double>::infinity();
  try {
    p.StartState(p.x0, y);
    ADD_FAILURE() << "expected Error(kIllInput)";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ReturnCode::kIllInput);
    EXPECT_TRUE(Contains(e.what(), "y[1]")) << e.what();
  }
  try {
    MakeProblem(FindProblem("pendulum"), {{"g", nan}});
    ADD_FAILURE() << "expected Error(kIllInput)";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ReturnCode::kIllInput);
    EXPECT_TRUE(Contains(e.what(), "'g'")) << e.what();
  }
}

}  // namespace
}  // namespace dlm
