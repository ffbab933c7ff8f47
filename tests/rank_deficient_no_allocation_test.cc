// SPDX-License-Identifier: BSD-3-Clause
// The evaluations of the rank-loss paths allocate nothing once sized: least-squares multipliers
// of a redundant set on the dense path and on the sparse path (after the first rank-deficient
// evaluation, which sizes the sparse path's dense storage), and the augmented system
// [M Jᵀ; J 0] of A02 (after the first evaluation, which creates KLU's numeric object); the
// first-order class's least squares (pivoted Cholesky and complete orthogonal decomposition).
#include <gtest/gtest.h>

#include <iostream>
#include <memory>

#include "dlm/internal/first_order_rhs.h"
#include "dlm/internal/mechanical_rhs.h"
#include "dlm/internal/sparse_mechanical_rhs.h"
#include "problems/problem_registry.h"
#include "support/allocation_counter.h"
#include "support/test_models.h"

namespace dlm {
namespace {

using testing::CountAllocations;

long AllocationsIn1000Steps(SteppedRhs* rhs, const Vector& state) {
  Vector s_dot(state.size());
  rhs->BeginStep(0.0, state.data(), 0.01);
  rhs->Evaluate(0.0, state.data(), s_dot.data());  // sizes what is sized at first use
  return CountAllocations([&] {
    for (int i = 0; i < 1000; ++i) {
      rhs->BeginStep(0.01 * i, state.data(), 0.01);
      rhs->Evaluate(0.01 * i, state.data(), s_dot.data());
      rhs->EvaluateForOutput(0.01 * i, state.data());
    }
  });
}

TEST(RankLossNoAllocation, LeastSquaresEvaluationsDenseAndSparse) {
  testing::RedundantPendulum model;
  testing::DenseAsSparse sparse(model);
  MultiplierOptions options;
  options.rank_deficient = RankDeficient::kLeastSquares;
  Vector state(4);
  state << 0.6, -0.8, 0.8, 0.6;
  MechanicalRhs dense_rhs(model, options);
  EXPECT_EQ(AllocationsIn1000Steps(&dense_rhs, state), 0);
  EXPECT_GT(dense_rhs.counters().rank_deficient_evals, 1000);
  for (LinearSolverKind kind :
       {LinearSolverKind::kKlu, LinearSolverKind::kCholesky, LinearSolverKind::kBanded}) {
    options.linear_solver.kind = kind;
    SparseMechanicalRhs rhs(sparse, options);
    const long n = AllocationsIn1000Steps(&rhs, state);
    std::cout << ToString(kind) << ": " << n << " allocations in 1000 least-squares steps\n";
    // Every back end refuses S in place: KLU from the diagonal pivots of its refactorisation,
    // without the full factorisation that rebuilt its numeric object (32 allocations per
    // evaluation before; docs/notes/rank_deficient.md).
    EXPECT_EQ(n, 0);
  }
}

TEST(RankLossNoAllocation, AugmentedSystemOfA02) {
  const ProblemInstance p = MakeProblem(FindProblem("n-four-bar"), {{"N", 10.0}});
  for (RankDeficient mode : {RankDeficient::kError, RankDeficient::kLeastSquares}) {
    MultiplierOptions options;
    options.linear_solver.kind = LinearSolverKind::kKlu;
    options.rank_deficient = mode;
    std::unique_ptr<SteppedRhs> rhs = p.MakeRhs(options);
    const long n = AllocationsIn1000Steps(rhs.get(), p.StartState(p.x0, p.y0));
    std::cout << rhs->LinearSolverDescription() << ", " << ToString(mode) << ": " << n
              << " allocations in 1000 steps\n";
    EXPECT_EQ(n, 0);
  }
}

TEST(RankLossNoAllocation, FirstOrderLeastSquaresSymmetricAndUnsymmetric) {
  const testing::RedundantCircleFlow model;
  Vector state(2);
  state << 0.6, -0.8;
  for (Weighting z : {Weighting::kIdentity, Weighting::kInverseMass}) {
    MultiplierOptions options;
    options.z_weight = z;
    options.rank_deficient = RankDeficient::kLeastSquares;
    FirstOrderRhs rhs(model, options);
    const long n = AllocationsIn1000Steps(&rhs, state);
    std::cout << ToString(z) << ": " << n << " allocations in 1000 least-squares steps, "
              << rhs.counters().rank_deficient_evals << " rank-deficient evaluations\n";
    EXPECT_EQ(n, 0);
    EXPECT_GT(rhs.counters().rank_deficient_evals, 1000);
  }
}

}  // namespace
}  // namespace dlm
