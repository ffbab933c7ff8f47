// SPDX-License-Identifier: BSD-3-Clause
// IFToMM A02 (the N four-bar mechanism, docs/problems.md §6) through the dense path and
// the augmented sparse path (KLU on [M Jᵀ; J 0]), from the vertical start (singular positions
// passed) and from the flat singular start (least-squares multipliers), against the exact
// parallelogram motion; the redundant four-bar (consistent: the same motion; inconsistent:
// reported). Requirement of the benchmark: B0 within 1e-3 at each of 400 outputs over 20 s.
#include "problems/n_four_bar.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include "dlm/internal/erk_fixed_step_driver.h"
#include "problems/problem_registry.h"

namespace dlm {
namespace {

TEST(ParallelogramMotion, EllipticSolutionMatchesANumericalIntegrationFromBothStarts) {
  for (double theta0 : {M_PI / 2.0, 0.0}) {
    const ParallelogramMotion exact(40, 9.81, theta0, -1.0);
    // At t = 0 the start itself (from the vertical start the top of a turn, cn = 0, where
    // Boost's dn was off by 1e-4).
    double theta_start = 0.0, rate_start = 0.0;
    exact.Angle(0.0, &theta_start, &rate_start);
    std::cout << "theta0 = " << theta0
              << ": |theta(0) - theta0| = " << std::abs(theta_start - theta0)
              << ", |theta'(0) + 1| = " << std::abs(rate_start + 1.0) << "\n";
    EXPECT_LT(std::abs(theta_start - theta0), 1e-12);
    EXPECT_LT(std::abs(rate_start + 1.0), 1e-12);
    // rk4 with h = 1e-4 on θ̈ = −ω₀² cos θ (error ~1e-13 over 20 s).
    const double w2 = exact.omega0_squared(), h = 1e-4;
    double th = theta0, om = -1.0, worst = 0.0;
    auto acc = [w2](double a) { return -w2 * std::cos(a); };
    for (long k = 1; k <= 200000; ++k) {
      const double k1 = om, l1 = acc(th);
      const double k2 = om + 0.5 * h * l1, l2 = acc(th + 0.5 * h * k1);
      const double k3 = om + 0.5 * h * l2, l3 = acc(th + 0.5 * h * k2);
      const double k4 = om + h * l3, l4 = acc(th + h * k3);
      th += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
      om += h / 6.0 * (l1 + 2 * l2 + 2 * l3 + l4);
      if (k % 1000 == 0) {
        double theta, theta_dot;
        exact.Angle(k * h, &theta, &theta_dot);
        worst = std::max({worst, std::abs(theta - th), std::abs(theta_dot - om)});
      }
    }
    std::cout << "theta0 = " << theta0 << ": max |elliptic - rk4| over 20 s = " << worst << "\n";
    EXPECT_LT(worst, 1e-9);
  }
}

struct FourBarRun {
  RunSummary summary;
  double max_b0_error = 0.0;      // max over the outputs of |B0 − B0_exact|
  double max_energy_drift = 0.0;  // max |E − E0| / |E0|
  double max_abs_P = 0.0;         // max over the outputs of |P|∞
  std::string solver;
};

// rk4 with step h to t = 20, output every 0.05 (400 outputs), from the problem's start.
FourBarRun RunFourBar(const std::string& problem, ParameterValues params, LinearSolverKind kind,
                      double h) {
  const ProblemInstance p = MakeProblem(FindProblem(problem), params);
  MultiplierOptions options;
  options.linear_solver.kind = kind;
  options.rank_deficient = RankDeficient::kLeastSquares;
  std::unique_ptr<SteppedRhs> rhs = p.MakeRhs(options);
  const auto& model = static_cast<const NFourBar&>(*p.mechanical);
  const bool flat = params.count("flat") > 0 && params["flat"] == 1.0;
  const ParallelogramMotion exact(model.links(), model.g(), flat ? 0.0 : M_PI / 2.0, -1.0);
  FixedStepOptions o;
  o.method = "rk4";
  o.h = h;
  ErkFixedStepDriver driver(rhs.get(), o);
  const int nq = model.nq();
  const double e0 = model.Energy(p.x0, p.y0);
  FourBarRun r;
  r.solver = rhs->LinearSolverDescription();
  Vector P(model.nc());
  const long steps = std::lround(20.0 / h), every = std::lround(0.05 / h);
  r.summary = driver.Run(
      0.0, p.StartState(p.x0, p.y0), steps, every, [&](long, double t, const double* state) {
        Eigen::Map<const Vector> x(state, nq), y(state + nq, nq);
        double theta, theta_dot;
        exact.Angle(t, &theta, &theta_dot);
        r.max_b0_error =
            std::max(r.max_b0_error, std::hypot(x[0] - std::cos(theta), x[1] - std::sin(theta)));
        r.max_energy_drift =
            std::max(r.max_energy_drift, std::abs(model.Energy(x, y) - e0) / std::abs(e0));
        model.Constraint(t, x, P);
        r.max_abs_P = std::max(r.max_abs_P, P.cwiseAbs().maxCoeff());
      });
  std::cout << problem << (flat ? " flat" : "") << ", " << r.solver.substr(0, 40)
            << ", rk4 h = " << h << ": max B0 error " << r.max_b0_error
            << ", relative energy drift " << r.max_energy_drift << ", max |P| " << r.max_abs_P
            << ", min rank " << r.summary.min_rank << " at t = " << r.summary.min_rank_t << "\n";
  return r;
}

// The step the registry entry recommends (n-four-bar's description: rk4 --step 0.01).
constexpr double kRecommendedStep = 0.01;

TEST(NFourBar, MeetsA02AccuracyFromTheVerticalStartDenseAndSparse) {
  for (LinearSolverKind kind : {LinearSolverKind::kDense, LinearSolverKind::kKlu}) {
    const FourBarRun r = RunFourBar("n-four-bar", {}, kind, kRecommendedStep);
    ASSERT_TRUE(r.summary.ok()) << r.summary.message;
    EXPECT_LT(r.max_b0_error, 1e-3);      // A02's requirement (got 2.9e-4)
    EXPECT_LT(r.max_energy_drift, 1e-5);  // relative (got 1.4e-6)
    EXPECT_EQ(r.summary.min_rank, -1);    // no step start lands on a singular instant
  }
}

TEST(NFourBar, MeetsA02AccuracyFromTheFlatSingularStartDenseAndSparse) {
  for (LinearSolverKind kind : {LinearSolverKind::kDense, LinearSolverKind::kKlu}) {
    const FourBarRun r = RunFourBar("n-four-bar", {{"flat", 1.0}}, kind, kRecommendedStep);
    ASSERT_TRUE(r.summary.ok()) << r.summary.message;
    EXPECT_LT(r.max_b0_error, 1e-3);      // A02's requirement (got 1.5e-6)
    EXPECT_LT(r.max_energy_drift, 1e-5);  // relative (got 6.9e-6)
    EXPECT_EQ(r.summary.min_rank, 41);    // C has rank N + 1 of 2N + 1 on the ground line
    EXPECT_EQ(r.summary.min_rank_t, 0.0);
  }
}

// Ten rk4 steps of h = 0.01 of the problem from its default start with `options`.
RunSummary TenRk4Steps(const ProblemInstance& p, const MultiplierOptions& options) {
  std::unique_ptr<SteppedRhs> rhs = p.MakeRhs(options);
  FixedStepOptions o;
  o.method = "rk4";
  o.h = 0.01;
  ErkFixedStepDriver driver(rhs.get(), o);
  return driver.Run(0.0, p.StartState(p.x0, p.y0), 10, 1, nullptr);
}

TEST(NFourBar, FlatStartWithoutLeastSquaresStopsNamingRankAndFlag) {
  const ProblemInstance p = MakeProblem(FindProblem("n-four-bar"), {{"flat", 1.0}});
  for (LinearSolverKind kind : {LinearSolverKind::kDense, LinearSolverKind::kKlu}) {
    MultiplierOptions options;
    options.linear_solver.kind = kind;
    const RunSummary s = TenRk4Steps(p, options);
    std::cout << s.message << "\n";
    EXPECT_EQ(s.status, ReturnCode::kSingularMatrix);
    EXPECT_NE(s.message.find("rank 41 of 81"), std::string::npos) << s.message;
    EXPECT_NE(s.message.find("--rank-deficient least-squares"), std::string::npos) << s.message;
  }
}

TEST(RedundantFourBar, ConsistentExtraCranksMoveAsA02DenseAndSparse) {
  for (double flat : {0.0, 1.0}) {
    for (LinearSolverKind kind : {LinearSolverKind::kDense, LinearSolverKind::kKlu}) {
      const FourBarRun plain = RunFourBar("n-four-bar", {{"N", 4.0}, {"flat", flat}}, kind, 0.01);
      const FourBarRun r =
          RunFourBar("redundant-four-bar", {{"N", 4.0}, {"flat", flat}}, kind, 0.01);
      ASSERT_TRUE(r.summary.ok()) << r.summary.message;
      // 13 rows: 9 independent (2N + 1) at every position, 5 (N + 1) on the ground line.
      EXPECT_EQ(r.summary.min_rank, flat == 1.0 ? 5 : 9);
      EXPECT_LT(r.max_b0_error, 1e-3);
      // The redundant rows change nothing beyond round-off from the vertical start (the same
      // error, 3.0e-4, to all digits printed), and 0.2 % of the error from the singular flat
      // start (1.524e-6 against 1.520e-6: the truncated pivots there are not the same).
      EXPECT_NEAR(r.max_b0_error, plain.max_b0_error, 0.01 * plain.max_b0_error);
      EXPECT_LT(r.max_abs_P, 2.0 * plain.max_abs_P + 1e-13);
    }
  }
}

TEST(RedundantFourBar, InconsistentExtraCranksAreReportedWithTheResidual) {
  const ProblemInstance p = MakeProblem(FindProblem("redundant-four-bar"), {{"length", 1.1}});
  for (LinearSolverKind kind : {LinearSolverKind::kDense, LinearSolverKind::kKlu}) {
    MultiplierOptions options;
    options.linear_solver.kind = kind;
    options.rank_deficient = RankDeficient::kLeastSquares;
    const RunSummary s = TenRk4Steps(p, options);
    std::cout << s.message << "\n";
    EXPECT_EQ(s.status, ReturnCode::kSingularMatrix);
    EXPECT_NE(s.message.find("inconsistent"), std::string::npos) << s.message;
    EXPECT_NE(s.message.find("|S z - b|/|b| = "), std::string::npos) << s.message;
  }
}

}  // namespace
}  // namespace dlm
