// SPDX-License-Identifier: BSD-3-Clause
// Tests of the baseline erk-projection (comparisons/baselines/erk_projection.h): ERKStep on the
// classical multiplier with a projection after every step in the post-process-step function.
// On the planar pendulum (m = l = 1, g = 9.8) against the exact libration: the constraint is at
// the projection tolerance after every step (fixed and ERKStep-controlled steps), the order in
// fixed steps is the table's (rk4: 4, Dormand–Prince: 5), the extra f evaluations the
// post-process function causes are counted (and match ERKStep's own count), an inconsistent
// start at radius 2 is pulled onto the circle by the first projection, and without the
// projection the same ODE drifts. The tied knife edge checks rheonomic and velocity-level rows
// with a configuration-dependent mass; the chain checks the sparse projection against the dense
// one. Every test prints what it measured.
#include "baselines/erk_projection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "dlm/error.h"
#include "dlm/internal/butcher_tables.h"
#include "dlm/internal/sundials_compat.h"
#include "problems/chain.h"
#include "problems/pendulum.h"
#include "problems/pendulum_exact.h"
#include "support/test_models.h"

namespace dlm {
namespace {

constexpr double kGravity = 9.8;

struct PendulumRun {
  RunSummary summary;
  ErkProjectionStats stats;
  double error = 0.0;       // ‖x(t_end) − x_exact‖∞
  double max_step_P = 0.0;  // max |P| over the step ends
  double max_step_V = 0.0;
  long outputs = 0;
};

PendulumRun RunPendulum(const ErkProjectionOptions& o, double t_end, double output_every,
                        const Eigen::Vector2d& x0 = Eigen::Vector2d(1.0, 0.0)) {
  const Pendulum pendulum(1.0, 1.0, kGravity);
  const PendulumExact exact(kGravity, 1.0, Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.0, 0.0));
  ErkProjection solver(pendulum, o);
  PendulumRun r;
  r.summary = solver.Run(0.0, x0, Eigen::Vector2d(0.0, 0.0), t_end, output_every,
                         [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef) {
                           if (t > 0.0) {
                             r.max_step_P = std::max(r.max_step_P, std::abs(x.squaredNorm() - 1.0));
                             r.max_step_V = std::max(r.max_step_V, std::abs(2.0 * x.dot(y)));
                           }
                           if (t == t_end) r.error = (x - exact.At(t).x).cwiseAbs().maxCoeff();
                           ++r.outputs;
                         });
  r.stats = solver.stats();
  EXPECT_TRUE(r.summary.ok()) << r.summary.message;
  return r;
}

void Print(const char* what, const PendulumRun& r) {
  std::printf(
      "%s: steps %ld, attempts %ld, rhs %ld (ERKStep %ld), fresh stage 0 %ld, extra %ld, "
      "unprojected reuses %ld, GN updates %ld (max %d), max |P| %.3e, max |V| %.3e, error %.3e\n",
      what, r.summary.steps, r.stats.attempts, r.summary.rhs_evals, r.stats.arkode_rhs_evals,
      r.stats.fresh_stage0_evals, r.stats.extra_rhs_evals, r.stats.unprojected_stage0_reuses,
      r.stats.gauss_newton_updates, r.stats.max_gauss_newton_updates, r.max_step_P, r.max_step_V,
      r.error);
}

TEST(ErkProjectionOptionsTest, BadValuesAreNamed) {
  ErkProjectionOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.method = "rk4";  // no embedding, adaptive steps
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("embedding"), std::string::npos) << why;
  o.h = 0.01;  // fixed steps: fine
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.projection_tolerance = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("projection_tolerance"), std::string::npos) << why;
  o = ErkProjectionOptions();
  o.metric = ProjectionMetric::kErrorWeights;
  EXPECT_FALSE(o.IsValid(&why));
  const Pendulum pendulum(1.0, 1.0, kGravity);
  EXPECT_THROW(ErkProjection(pendulum, o), Error);
  ErkProjectionOptions fixed;
  fixed.method = "rk4";
  fixed.h = 0.03;
  ErkProjection solver(pendulum, fixed);
  EXPECT_THROW(
      solver.Run(0.0, Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.0, 0.0), 1.0, 0.0, nullptr),
      Error);  // t_end not a whole multiple of h
}

// After every step P and V are at the projection tolerance (V, linear in y, at round-off), with
// fixed steps and under ERKStep's own control, for an FSAL and a non-FSAL table.
TEST(ErkProjectionTest, ConstraintAtTheProjectionToleranceAfterEveryStep) {
  for (const char* method : {"rk4", "ARKODE_DORMAND_PRINCE_7_4_5", "ARKODE_CASH_KARP_6_4_5"}) {
    for (double h : {0.0, 0.01}) {
      if (h == 0.0 && std::string(method) == "rk4") continue;
      ErkProjectionOptions o;
      o.method = method;
      o.h = h;
      o.rtol = o.atol = 1e-6;
      o.projection_tolerance = 1e-12;
      const PendulumRun r = RunPendulum(o, 10.0, 0.0);
      Print((std::string(method) + (h > 0 ? " fixed" : " adaptive")).c_str(), r);
      EXPECT_LE(r.max_step_P, 1e-12) << method;
      EXPECT_LE(r.summary.max_abs_P, 1e-12) << method;
      EXPECT_LE(r.max_step_V, 1e-13) << method;
      EXPECT_EQ(r.outputs, r.summary.steps + 1) << method;
      EXPECT_EQ(r.stats.projections, r.summary.steps) << method;
    }
  }
}

// A looser tolerance is met, not exceeded: steps that leave |P| below it are not moved.
TEST(ErkProjectionTest, LooseToleranceIsHeldNotExceeded) {
  ErkProjectionOptions o;
  o.method = "rk4";
  o.h = 0.01;
  o.projection_tolerance = 1e-6;
  const PendulumRun r = RunPendulum(o, 10.0, 0.0);
  Print("rk4 h 0.01, tolerance 1e-6", r);
  EXPECT_LE(r.max_step_P, 1e-6);
  EXPECT_LT(r.stats.gauss_newton_updates, r.summary.steps);  // most steps need no update
}

// Fixed steps: the error at t = 1 falls as h^q with the table's order q (the projection does
// not lower it; on SUNDIALS 7 this also shows the FSAL table's reuse of its unprojected last
// stage harmless).
TEST(ErkProjectionTest, OrderIsTheTables) {
  struct Case {
    const char* method;
    int order;
    double h;
  };
  for (const Case c : {Case{"rk4", 4, 0.02}, Case{"ARKODE_DORMAND_PRINCE_7_4_5", 5, 0.05}}) {
    ErkProjectionOptions o;
    o.method = c.method;
    double previous = 0.0;
    for (int k = 0; k < 3; ++k) {
      o.h = c.h / std::pow(2.0, k);
      const PendulumRun r = RunPendulum(o, 1.0, 0.0);
      if (k > 0) {
        const double order = std::log2(previous / r.error);
        std::printf("%s: h %.5f error %.3e observed order %.2f (expected %d)\n", c.method, o.h,
                    r.error, order, c.order);
        EXPECT_NEAR(order, c.order, 0.35) << c.method;
      }
      previous = r.error;
    }
  }
}

// The f evaluations: every RHS call is ERKStep's; on 6.4.1 each projection is followed by a fresh
// stage 0 (one f per step more than the FSAL table's own s − 1), on 7.x by none (the FSAL table
// reuses its unprojected last stage); a non-FSAL table costs nothing extra.
TEST(ErkProjectionTest, ExtraEvaluationsAreCounted) {
  ErkProjectionOptions o;
  o.method = "ARKODE_DORMAND_PRINCE_7_4_5";  // 7 stages, FSAL
  o.h = 0.01;
  const PendulumRun dp5 = RunPendulum(o, 1.0, 0.0);
  Print("DP5 fixed", dp5);
  EXPECT_TRUE(dp5.stats.fsal);
  EXPECT_EQ(dp5.summary.rhs_evals, dp5.stats.arkode_rhs_evals);
  if (!sun::ReusesLastStage(MakeButcherTable(o.method).get())) {  // 6.4.1
    EXPECT_EQ(dp5.stats.fresh_stage0_evals, dp5.summary.steps);
    EXPECT_EQ(dp5.stats.extra_rhs_evals, dp5.summary.steps);
    EXPECT_EQ(dp5.stats.unprojected_stage0_reuses, 0);
    // Two calls at t0 (measured: rk4 has one there), then 6 stages and the fresh stage 0 of
    // the next step per step.
    EXPECT_EQ(dp5.summary.rhs_evals, 2 + 7 * dp5.summary.steps);
  } else {  // 7.x
    EXPECT_EQ(dp5.stats.fresh_stage0_evals, 0);
    EXPECT_EQ(dp5.stats.unprojected_stage0_reuses, dp5.summary.steps);
    // Stage 0 at t0, then the 6 other stages per step; OrderIsTheTables shows the reuse harmless.
    EXPECT_EQ(dp5.summary.rhs_evals, 1 + 6 * dp5.summary.steps);
  }
  o.method = "rk4";
  const PendulumRun rk4 = RunPendulum(o, 1.0, 0.0);
  Print("rk4 fixed", rk4);
  EXPECT_FALSE(rk4.stats.fsal);
  EXPECT_EQ(rk4.stats.extra_rhs_evals, 0);
  // 6.4 evaluates stage 0 of the next step at the end of each step (one call more in all),
  // 7.x lazily inside the step that uses it.
  EXPECT_EQ(rk4.summary.rhs_evals, (sun::kLazyStageZero ? 0 : 1) + 4 * rk4.summary.steps);
}

// The pendulum from radius 2 at rest: the first projection puts it on the circle (Gauss–Newton,
// several updates), and the run then follows the motion from (1, 0) at rest (the projection of
// (2, 0) after one short step).
TEST(ErkProjectionTest, InconsistentStartIsProjectedAfterTheFirstStep) {
  ErkProjectionOptions o;
  o.rtol = o.atol = 1e-8;
  const PendulumRun r = RunPendulum(o, 2.0, 0.0, Eigen::Vector2d(2.0, 0.0));
  Print("from radius 2", r);
  EXPECT_LE(r.max_step_P, 1e-12);
  EXPECT_GE(r.stats.max_gauss_newton_updates, 2);
  EXPECT_GT(r.stats.first_position_correction, 0.5);
}

// Without the projection the classical ODE drifts off the circle; with it, it stays on.
TEST(ErkProjectionTest, WithoutTheProjectionTheSameOdeDrifts) {
  ErkProjectionOptions o;
  o.rtol = o.atol = 1e-6;
  o.project = false;
  const PendulumRun bare = RunPendulum(o, 20.0, 0.0);
  o.project = true;
  const PendulumRun projected = RunPendulum(o, 20.0, 0.0);
  std::printf("t = 20: max |P| bare %.3e, projected %.3e\n", bare.max_step_P, projected.max_step_P);
  EXPECT_GT(bare.max_step_P, 1e-7);
  EXPECT_LE(projected.max_step_P, 1e-12);
  EXPECT_EQ(bare.stats.projections, 0);
}

// Rheonomic position row, velocity-level row, configuration-dependent mass (the dense projection
// at run-time sizes): P and V at the tolerance after every step.
TEST(ErkProjectionTest, RheonomicAndNonholonomicRows) {
  const testing::TiedKnifeEdge knife;
  ErkProjectionOptions o;
  o.rtol = o.atol = 1e-8;
  ErkProjection solver(knife, o);
  Vector x0(4), y0(4);
  x0 << 0.0, 0.0, 0.3, 0.0;
  y0 << std::cos(0.3), std::sin(0.3), 0.5,
      testing::TiedKnifeEdge::kEps * testing::TiedKnifeEdge::kOmega;
  double worst_P = 0.0, worst_V = 0.0;
  const RunSummary r = solver.Run(
      0.0, x0, y0, 3.0, 0.0, [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef) {
        Vector P(1), V(1);
        knife.Constraint(t, x, P);
        V[0] = std::sin(x[2]) * y[0] - std::cos(x[2]) * y[1];
        const double d = testing::TiedKnifeEdge::kEps * testing::TiedKnifeEdge::kOmega *
                         std::cos(testing::TiedKnifeEdge::kOmega * t);
        worst_P = std::max(worst_P, std::abs(P[0]));
        worst_V = std::max({worst_V, std::abs(V[0]), std::abs(y[3] - d)});
      });
  ASSERT_TRUE(r.ok()) << r.message;
  std::printf("knife edge: steps %ld, max |P| %.3e, max |V| %.3e (%s)\n", r.steps, worst_P, worst_V,
              solver.ProjectionDescription().c_str());
  EXPECT_LE(worst_P, 1e-12);
  EXPECT_LE(worst_V, 1e-12);
}

// The chain declares its structure: the sparse projection (banded) gives the dense projection's
// motion to round-off, and both keep every rod at the tolerance.
TEST(ErkProjectionTest, SparseProjectionAgreesWithDense) {
  const Chain chain(8, 1.0, 1.0, 9.81);
  const Vector start = chain.StraightStart(M_PI / 4.0);
  Vector ends[2];
  for (int k = 0; k < 2; ++k) {
    ErkProjectionOptions o;
    o.method = "rk4";
    o.h = 1e-3;
    o.linear_solver.kind = k == 0 ? LinearSolverKind::kDense : LinearSolverKind::kAuto;
    ErkProjection solver(chain, o);
    double worst = 0.0;
    const RunSummary r =
        solver.Run(0.0, start, Vector::Zero(chain.nq()), 0.5, 0.0,
                   [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef) {
                     Vector P(chain.nc());
                     chain.Constraint(t, x, P);
                     worst = std::max(worst, P.cwiseAbs().maxCoeff());
                     ends[k].resize(2 * chain.nq());
                     ends[k] << x, y;
                   });
    ASSERT_TRUE(r.ok()) << r.message;
    std::printf("chain 8, %s: steps %ld, max |P| %.3e, projection %s\n", k == 0 ? "dense" : "auto",
                r.steps, worst, solver.ProjectionDescription().c_str());
    EXPECT_LE(worst, 1e-12);
  }
  const double difference = (ends[0] - ends[1]).cwiseAbs().maxCoeff();
  std::printf("chain 8: dense and sparse projections differ by %.3e\n", difference);
  EXPECT_LE(difference, 1e-11);
}

}  // namespace
}  // namespace dlm
