// SPDX-License-Identifier: BSD-3-Clause
// Rank loss of C Z Cᵀ in the first-order class (FirstOrderRhs, docs/notes/rank_deficient.md):
// the complete orthogonal decomposition for an unsymmetric S against Eigen's, a redundant
// consistent first-order set moving as its independent subset with its violations at round-off
// (Z = I: symmetric S, pivoted Cholesky; Z = G⁻¹ with an unsymmetric G: unsymmetric S, QR with
// column pivoting), the smallest rank counted, an inconsistent set reported with its size, and
// the default `error` naming the flag.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>

#include "dlm/internal/complete_orthogonal_solver.h"
#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/error.h"
#include "dlm/internal/first_order_rhs.h"
#include "support/minimum_norm_check.h"
#include "support/test_models.h"

namespace dlm {
namespace {

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// An unsymmetric n×n matrix of rank r, A Bᵀ with A, B n×r, entries in [−1, 1].
Matrix UnsymmetricOfRank(int n, int r, unsigned seed) {
  std::srand(seed);
  const Matrix A = Matrix::Random(n, r), B = Matrix::Random(n, r);
  return A * B.transpose();
}

TEST(CompleteOrthogonalSolver, MinimumNormSolutionEqualsEigensAndInconsistencyIsOrderOne) {
  for (const auto& [n, r] : {std::pair<int, int>{6, 3}, {20, 19}, {40, 1}, {12, 12}}) {
    CompleteOrthogonalSolver solver = testing::ExpectMinimumNormSolution<CompleteOrthogonalSolver>(
        UnsymmetricOfRank(n, r, 11u + n), r);
    if (r < n) {
      Vector generic = Vector::Random(n);  // not in the range of S
      const double inconsistent = solver.SolveInPlace(generic);
      std::cout << "  generic b: relative residual " << inconsistent << "\n";
      EXPECT_GT(inconsistent, 0.05);
    }
  }
  CompleteOrthogonalSolver zero(5);
  EXPECT_EQ(zero.Factorize(Matrix::Zero(5, 5), kDefaultRelativePivot), 0);
}

struct Trajectory {
  Vector x;                // the state at the end
  double max_abs_P = 0.0;  // over the steps
  RhsCounters counters;
};

// rk4, h = 0.01, 200 steps from (1, 0).
Trajectory RunRk4(const FirstOrderSystem& model, const MultiplierOptions& options) {
  FirstOrderRhs rhs(model, options);
  FixedStepOptions o;
  o.method = "rk4";
  o.h = 0.01;
  ErkFixedStepDriver driver(&rhs, o);
  Trajectory out;
  Vector P(model.nc());
  const RunSummary s =
      driver.Run(0.0, Eigen::Vector2d(1.0, 0.0), 200, 1, [&](long, double t, const double* x) {
        model.Constraint(t, Eigen::Map<const Vector>(x, 2), P);
        out.max_abs_P = std::max(out.max_abs_P, P.cwiseAbs().maxCoeff());
        out.x = Eigen::Map<const Vector>(x, 2);
      });
  EXPECT_TRUE(s.ok()) << s.message;
  out.counters = rhs.counters();
  return out;
}

TEST(FirstOrderRankLoss, RedundantConsistentSetMovesAsItsIndependentSubset) {
  const testing::CircleFlow independent;
  const testing::RedundantCircleFlow redundant;
  for (Weighting z : {Weighting::kIdentity, Weighting::kInverseMass}) {
    MultiplierOptions options;
    options.z_weight = z;
    const Trajectory reference = RunRk4(independent, options);
    options.rank_deficient = RankDeficient::kLeastSquares;
    const Trajectory r = RunRk4(redundant, options);
    const double difference = (r.x - reference.x).cwiseAbs().maxCoeff();
    std::cout << ToString(z) << ": |x - x_independent| = " << difference << ", max |P| "
              << r.max_abs_P << " (independent " << reference.max_abs_P << "), min rank "
              << r.counters.min_rank << " at t = " << r.counters.min_rank_t << ", "
              << r.counters.rank_deficient_evals << " rank-deficient evaluations\n";
    EXPECT_LT(difference, 1e-12);
    // The violations of the independent set (round-off of rk4's stages), the second row three
    // times the first.
    EXPECT_LE(r.max_abs_P, 3.0 * reference.max_abs_P + 1e-15);
    EXPECT_LT(r.max_abs_P, 1e-11);
    EXPECT_EQ(r.counters.min_rank, 1);
    EXPECT_EQ(r.counters.min_rank_t, 0.0);
    EXPECT_GE(r.counters.rank_deficient_evals, 800);  // every evaluation of the 200 steps
  }
}

// The message of the kSingularMatrix error the first evaluation at (1, 0) throws, or "" (a
// test failure) when it throws none.
std::string SingularMatrixError(const FirstOrderSystem& model, const MultiplierOptions& options) {
  FirstOrderRhs rhs(model, options);
  const Eigen::Vector2d x(1.0, 0.0);
  Vector x_dot(2);
  rhs.BeginStep(0.0, x.data(), 0.01);
  try {
    rhs.Evaluate(0.0, x.data(), x_dot.data());
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ReturnCode::kSingularMatrix);
    return e.what();
  }
  ADD_FAILURE() << ToString(options.z_weight) << ", " << ToString(options.rank_deficient)
                << ": the evaluation was accepted";
  return "";
}

TEST(FirstOrderRankLoss, InconsistentSetIsReportedWithItsSizeAndDefaultNamesTheFlag) {
  const testing::RedundantCircleFlow inconsistent(1.1);
  const testing::RedundantCircleFlow redundant;
  for (Weighting z : {Weighting::kIdentity, Weighting::kInverseMass}) {
    MultiplierOptions options;
    options.z_weight = z;
    options.rank_deficient = RankDeficient::kLeastSquares;
    const std::string reported = SingularMatrixError(inconsistent, options);
    std::cout << ToString(z) << ": " << reported << "\n";
    EXPECT_TRUE(Contains(reported, "inconsistent")) << reported;
    EXPECT_TRUE(Contains(reported, "(2×2) has numerical rank 1")) << reported;
    options.rank_deficient = RankDeficient::kError;  // the default refuses the redundant set
    const std::string refused = SingularMatrixError(redundant, options);
    EXPECT_TRUE(Contains(refused, "--rank-deficient least-squares")) << refused;
  }
}

}  // namespace
}  // namespace dlm
