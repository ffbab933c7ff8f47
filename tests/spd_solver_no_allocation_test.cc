// SPDX-License-Identifier: BSD-3-Clause
// Proves the SpdSolver promise (spd_solver.h) that Factorize and Solve allocate nothing after
// Analyze, for every back end: malloc, calloc and realloc are interposed for this test program
// and counted (support/allocation_counter.h); each back end is analysed once, then factorises
// many value sets in the same pattern and solves one- and two-column right-hand sides. A
// control shows the counter works. Not built with sanitizers, which interpose malloc themselves.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include "dlm/internal/spd_solver.h"
#include "support/allocation_counter.h"
#include "support/rod_matrices.h"

namespace dlm {
namespace {

using Index = std::int64_t;

using testing::CountAllocations;

// Value sets of the chain's tridiagonal S (n rods at random angles).
std::vector<SparseMatrix> ChainValues(Index n, int sets) {
  std::vector<SparseMatrix> values;
  std::mt19937_64 rng(11);
  for (int s = 0; s < sets; ++s) values.push_back(testing::ChainRodMatrix(n, rng));
  return values;
}

// Value sets of the K×K net's S (2K(K−1) rods on a jittered grid).
std::vector<SparseMatrix> NetValues(Index K, int sets) {
  std::vector<SparseMatrix> values;
  std::mt19937_64 rng(12);
  for (int s = 0; s < sets; ++s) values.push_back(testing::NetRodMatrix(K, rng));
  return values;
}

TEST(SpdSolverNoAllocation, CounterSeesAllocations) {
  const long n = CountAllocations([] {
    std::vector<double> v(100);
    volatile double sink = v[7];
    (void)sink;
  });
  EXPECT_GT(n, 0);
}

TEST(SpdSolverNoAllocation, FactorizeAndSolveAllocateNothingAfterAnalyze) {
  struct Workload {
    const char* what;
    std::vector<SparseMatrix> values;
    bool dense_too;  // within reach of the dense back end's n³ cost
  };
  std::vector<Workload> workloads;
  workloads.push_back({"chain n = 300", ChainValues(300, 4), true});
  workloads.push_back({"chain n = 1000", ChainValues(1000, 4), true});
  workloads.push_back({"chain n = 20000", ChainValues(20000, 4), false});
  workloads.push_back({"net K = 12", NetValues(12, 4), true});
  workloads.push_back({"net K = 60", NetValues(60, 4), false});
  for (const Workload& w : workloads) {
    const Index n = w.values.front().rows();
    const Matrix B0 = Matrix::Random(n, 2);
    Matrix two(n, 2);
    Matrix one(n, 1);
    for (LinearSolverKind kind :
         {LinearSolverKind::kDense, LinearSolverKind::kKlu, LinearSolverKind::kCholesky,
          LinearSolverKind::kBanded, LinearSolverKind::kAuto}) {
      if (kind == LinearSolverKind::kDense && !w.dense_too) continue;
      LinearSolverOptions options;
      options.kind = kind;
      auto solver = SpdSolver::Create(options);
      solver->Analyze(w.values.front());
      const int rounds = kind == LinearSolverKind::kDense ? 4 : 20;
      bool all_accepted = true;
      const long count = CountAllocations([&] {
        for (int i = 0; i < rounds; ++i) {
          all_accepted &= solver->Factorize(w.values[i % w.values.size()]);
          two = B0;
          solver->Solve(two);
          one = B0.col(0);
          solver->Solve(one);
        }
      });
      EXPECT_TRUE(all_accepted) << w.what << ", " << ToString(kind);
      std::cout << w.what << ", " << ToString(kind) << ": " << count << " allocations in " << rounds
                << " factorisations and " << 2 * rounds << " solves\n";
      EXPECT_EQ(count, 0) << w.what << ", " << ToString(kind);
    }
  }
}

}  // namespace
}  // namespace dlm
