// SPDX-License-Identifier: BSD-3-Clause
// Rank loss of C Z Cᵀ (docs/notes/rank_deficient.md): the minimum-norm least-squares solve
// against Eigen's complete orthogonal decomposition, redundant-but-consistent constraints on the
// dense path and on every sparse back end (the motion of the independent subset, violations at
// round-off, the smallest rank and its time counted), an inconsistent redundant set reported
// with its residual, and the default `error` naming the flag that changes it.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/internal/least_squares_solver.h"
#include "dlm/internal/mechanical_rhs.h"
#include "dlm/internal/sparse_mechanical_rhs.h"
#include "problems/pendulum.h"
#include "problems/problem_registry.h"
#include "support/minimum_norm_check.h"
#include "support/test_models.h"

namespace dlm {
namespace {

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The redundant pendulum with its second constraint |x|² = 1.21 contradicting the first.
class InconsistentPendulum : public testing::RedundantPendulum {
 public:
  void Constraint(double, ConstVectorRef x, VectorRef P) const override {
    P << x.squaredNorm() - 1.0, x.squaredNorm() - 1.21;
  }
};

// A positive semidefinite n×n S = A Aᵀ of rank r, A n×r with entries in [−1, 1].
Matrix SemidefiniteOfRank(int n, int r, unsigned seed) {
  std::srand(seed);
  const Matrix A = Matrix::Random(n, r);
  return A * A.transpose();
}

TEST(LeastSquaresSolver, MinimumNormSolutionEqualsEigensCompleteOrthogonalDecomposition) {
  for (const auto& [n, r] : {std::pair<int, int>{6, 3}, {20, 19}, {40, 1}, {12, 12}}) {
    testing::ExpectMinimumNormSolution<LeastSquaresSolver>(SemidefiniteOfRank(n, r, 7u + n), r);
  }
}

TEST(LeastSquaresSolver, InconsistentRightHandSideHasAnOrderOneResidualAndZeroSIsRankZero) {
  const Matrix S = SemidefiniteOfRank(8, 4, 3u);
  LeastSquaresSolver solver(8);
  solver.Factorize(S, kDefaultRelativePivot);
  Vector b = Vector::Random(8);  // generic: not in the 4-dimensional range of S
  const double residual = solver.SolveInPlace(b);
  std::cout << "inconsistent b: relative residual " << residual << "\n";
  EXPECT_GT(residual, 0.1);
  EXPECT_EQ(solver.Factorize(Matrix::Zero(8, 8), kDefaultRelativePivot), 0);
  Vector zero_rhs = Vector::Zero(8);
  EXPECT_EQ(solver.SolveInPlace(zero_rhs), 0.0);
}

struct RunResult {
  RunSummary summary;
  Vector final_state;
  double max_violation = 0.0;  // max over steps of |P| and |V| of every constraint
};

// rk4, h = 0.01, 100 steps from (0.6, −0.8) at rest, t0 = 0.25.
RunResult RunPendulum(SteppedRhs* rhs) {
  FixedStepOptions o;
  o.method = "rk4";
  o.h = 0.01;
  ErkFixedStepDriver driver(rhs, o);
  Vector start(4);
  start << 0.6, -0.8, 0.0, 0.0;
  RunResult result;
  Vector P(rhs->num_position_residuals()), V(rhs->num_velocity_residuals());
  result.summary = driver.Run(0.25, start, 100, 1, [&](long, double t, const double* state) {
    rhs->Violations(t, state, P, V);
    result.max_violation =
        std::max({result.max_violation, P.cwiseAbs().maxCoeff(), V.cwiseAbs().maxCoeff()});
    result.final_state = Eigen::Map<const Vector>(state, 4);
  });
  return result;
}

MultiplierOptions LeastSquaresOptions(LinearSolverKind kind = LinearSolverKind::kAuto) {
  MultiplierOptions options;
  options.rank_deficient = RankDeficient::kLeastSquares;
  options.linear_solver.kind = kind;
  return options;
}

// The independent subset: the pendulum of length 1 with the same mass, gravity and start.
RunResult IndependentSubset() {
  Pendulum model(1.0, 1.0, 9.8);
  MechanicalRhs rhs(model, MultiplierOptions());
  return RunPendulum(&rhs);
}

void ExpectBehavesAsIndependentSubset(SteppedRhs* rhs, const RunResult& subset) {
  const RunResult r = RunPendulum(rhs);
  ASSERT_TRUE(r.summary.ok()) << r.summary.message;
  const double difference = (r.final_state - subset.final_state).cwiseAbs().maxCoeff();
  std::cout << rhs->LinearSolverDescription().substr(0, 30)
            << ": |state - subset's| = " << difference << ", max violation " << r.max_violation
            << " (subset " << subset.max_violation << "), min rank " << rhs->counters().min_rank
            << " at t = " << rhs->counters().min_rank_t << " in "
            << rhs->counters().rank_deficient_evals << " evaluations\n";
  EXPECT_LT(difference, 1e-12);  // the same motion to round-off
  // The violations are the independent subset's (the method's level at h = 0.01, 1.6e-9)
  // up to round-off: the redundant row adds nothing.
  EXPECT_LT(std::abs(r.max_violation - subset.max_violation), 1e-14);
  EXPECT_EQ(rhs->counters().min_rank, 1);
  EXPECT_EQ(rhs->counters().min_rank_t, 0.25);
  EXPECT_EQ(rhs->counters().rank_deficient_evals, rhs->counters().rhs_evals);
}

TEST(RedundantConsistent, DenseMovesAsTheIndependentSubsetWithMinimumNormMultipliers) {
  const RunResult subset = IndependentSubset();
  testing::RedundantPendulum model;
  MechanicalRhs rhs(model, LeastSquaresOptions());
  ExpectBehavesAsIndependentSubset(&rhs, subset);
  // Minimum norm: the two identical rows share the force equally, λ₁ = λ₂ (fresh objects: no
  // step start, no compensation terms).
  MechanicalRhs fresh(model, LeastSquaresOptions());
  fresh.EvaluateForOutput(0.25, Vector((Vector(4) << 0.6, -0.8, 0.0, 0.0).finished()).data());
  EXPECT_NEAR(fresh.lambda()[0], fresh.lambda()[1], 1e-14);
  Pendulum single(1.0, 1.0, 9.8);
  MechanicalRhs single_rhs(single, MultiplierOptions());
  single_rhs.EvaluateForOutput(0.25, Vector((Vector(4) << 0.6, -0.8, 0.0, 0.0).finished()).data());
  EXPECT_NEAR(fresh.lambda()[0] + fresh.lambda()[1], single_rhs.lambda()[0], 1e-13);
}

TEST(RedundantConsistent, EverySparseBackEndMovesAsTheIndependentSubset) {
  const RunResult subset = IndependentSubset();
  testing::RedundantPendulum inner;
  testing::DenseAsSparse model(inner);
  for (LinearSolverKind kind : {LinearSolverKind::kDense, LinearSolverKind::kKlu,
                                LinearSolverKind::kCholesky, LinearSolverKind::kBanded}) {
    SCOPED_TRACE(ToString(kind));
    SparseMechanicalRhs rhs(model, LeastSquaresOptions(kind));
    ExpectBehavesAsIndependentSubset(&rhs, subset);
  }
}

TEST(RedundantConsistent, DefaultErrorNamesTheRankAndTheFlag) {
  testing::RedundantPendulum model;
  MechanicalRhs rhs(model, MultiplierOptions());
  const RunResult r = RunPendulum(&rhs);
  EXPECT_EQ(r.summary.status, ReturnCode::kSingularMatrix);
  EXPECT_TRUE(Contains(r.summary.message, "rank 1 of 2")) << r.summary.message;
  EXPECT_TRUE(Contains(r.summary.message, "--rank-deficient least-squares")) << r.summary.message;
  testing::DenseAsSparse sparse(model);
  SparseMechanicalRhs sparse_rhs(sparse, MultiplierOptions());
  const RunResult s = RunPendulum(&sparse_rhs);
  EXPECT_TRUE(Contains(s.summary.message, "--rank-deficient least-squares")) << s.summary.message;
}

TEST(RedundantInconsistent, IsReportedWithItsResidualOnEveryPath) {
  InconsistentPendulum model;
  testing::DenseAsSparse sparse(model);
  std::vector<std::unique_ptr<SteppedRhs>> paths;
  paths.push_back(std::make_unique<MechanicalRhs>(model, LeastSquaresOptions()));
  for (LinearSolverKind kind : {LinearSolverKind::kDense, LinearSolverKind::kKlu,
                                LinearSolverKind::kCholesky, LinearSolverKind::kBanded}) {
    paths.push_back(std::make_unique<SparseMechanicalRhs>(sparse, LeastSquaresOptions(kind)));
  }
  for (auto& rhs : paths) {
    const RunResult r = RunPendulum(rhs.get());
    std::cout << rhs->LinearSolverDescription().substr(0, 30) << ": " << r.summary.message << "\n";
    EXPECT_EQ(r.summary.status, ReturnCode::kSingularMatrix);
    EXPECT_TRUE(Contains(r.summary.message, "inconsistent")) << r.summary.message;
    EXPECT_TRUE(Contains(r.summary.message, "numerical rank 1")) << r.summary.message;
    EXPECT_TRUE(Contains(r.summary.message, "|S z - b|/|b| = ")) << r.summary.message;
    EXPECT_TRUE(Contains(r.summary.message, "t = 0.25")) << r.summary.message;
    EXPECT_EQ(r.summary.steps, 0);
  }
}

TEST(RedundantInconsistent, ChainAtThePivotThroughTheFusedSweepsIsReported) {
  // All nodes at the pivot: C = 0 (rank 0) while P = −l² ≠ 0 asks for a correction.
  const ProblemInstance chain = MakeProblem(FindProblem("chain"), {{"links", 3.0}});
  std::unique_ptr<SteppedRhs> rhs = chain.MakeRhs(LeastSquaresOptions(LinearSolverKind::kBanded));
  ASSERT_TRUE(Contains(rhs->LinearSolverDescription(), "fused")) << rhs->LinearSolverDescription();
  FixedStepOptions o;
  o.method = "rk4";
  o.h = 0.01;
  ErkFixedStepDriver driver(rhs.get(), o);
  const RunSummary s = driver.Run(0.0, Vector::Zero(12), 10, 1, nullptr);
  std::cout << "chain at the pivot, fused sweeps: " << s.message << "\n";
  EXPECT_EQ(s.status, ReturnCode::kSingularMatrix);
  EXPECT_TRUE(Contains(s.message, "numerical rank 0")) << s.message;
  EXPECT_TRUE(Contains(s.message, "inconsistent")) << s.message;
}

TEST(RankDeficientOption, NamesRoundTripAndBadValuesAreRefused) {
  for (const std::string& name : RankDeficientNames()) {
    RankDeficient mode;
    ASSERT_TRUE(FromString(name, &mode));
    EXPECT_EQ(ToString(mode), name);
  }
  RankDeficient mode;
  EXPECT_FALSE(FromString("average", &mode));
  MultiplierOptions options;
  options.inconsistency_tolerance = 0.0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_TRUE(Contains(why, "inconsistency_tolerance")) << why;
}

}  // namespace
}  // namespace dlm
