// SPDX-License-Identifier: BSD-3-Clause
// Proves that the fused tridiagonal sweeps (tridiagonal_sweeps.h) allocate nothing: the chain
// through SparseMechanicalRhs with the banded back end, both formulations, X = Y = M⁻¹ and
// X = Y = I, BeginStep, Evaluate, EvaluateForOutput and Violations many times while malloc,
// calloc and realloc are counted (support/allocation_counter.h). A control shows that the
// counter sees an evaluation that allocates. Not built with sanitizers.
#include <gtest/gtest.h>

#include <iostream>
#include <vector>

#include "dlm/internal/sparse_mechanical_rhs.h"
#include "problems/chain.h"
#include "support/allocation_counter.h"

namespace dlm {
namespace {

using testing::CountAllocations;

TEST(TridiagonalSweepsNoAllocation, ChainEvaluationsAllocateNothing) {
  Chain chain(200, 2.0, 1.0, 9.81);
  Vector s = Vector::Zero(2 * chain.nq()), s_dot(2 * chain.nq());
  s.head(chain.nq()) = chain.StraightStart(0.5);
  s.tail(chain.nq()).setConstant(0.3);
  Vector P(chain.nc()), V(chain.nc());
  for (Formulation f : {Formulation::kDiscrete, Formulation::kClassical}) {
    for (Weighting w : {Weighting::kInverseMass, Weighting::kIdentity}) {
      MultiplierOptions o;
      o.formulation = f;
      o.x_weight = o.y_weight = w;
      o.linear_solver.kind = LinearSolverKind::kBanded;
      SparseMechanicalRhs rhs(chain, o);
      ASSERT_NE(rhs.LinearSolverDescription().find("fused"), std::string::npos);
      const long n = CountAllocations([&] {
        for (int i = 0; i < 200; ++i) {
          rhs.BeginStep(0.01 * i, s.data(), 0.01);
          rhs.Evaluate(0.01 * i, s.data(), s_dot.data());
          rhs.EvaluateForOutput(0.01 * i, s.data());
          rhs.Violations(0.01 * i, s.data(), P, V);
        }
      });
      std::cout << ToString(f) << ", X = Y = " << ToString(w) << ": " << n
                << " allocations in 200 steps\n";
      EXPECT_EQ(n, 0);
    }
  }
  // Control: the counter sees the allocations of constructing an RHS.
  const long control = CountAllocations([&] {
    MultiplierOptions o;
    o.linear_solver.kind = LinearSolverKind::kBanded;
    SparseMechanicalRhs rhs(chain, o);
  });
  EXPECT_GT(control, 0);
}

}  // namespace
}  // namespace dlm
