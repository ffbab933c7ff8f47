// Proves the SpdSolver promise (spd_solver.h) that Factorize and Solve allocate nothing after
// Analyze, for every back end: malloc, calloc and realloc are interposed for this test program
// and counted (support/allocation_counter.h); each back end is analysed once, then factorises
// many value sets in the same pattern and solves one- and two-column right-hand sides. A
// control shows the counter works. Not built with sanitizers, which interpose malloc themselves.
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "dlm/spd_solver.h"
#include "support/allocation_counter.h"

namespace dlm {
namespace {

using Index = std::int64_t;
using Triplet = Eigen::Triplet<double, Index>;

using testing::CountAllocations;

// S = C M⁻¹ Cᵀ for rods (a, b) between particles at x with unit masses.
SparseMatrix RodMatrix(const std::vector<Eigen::Vector2d>& x,
                       const std::vector<std::pair<Index, Index>>& rods) {
  std::vector<std::vector<std::pair<Index, Eigen::Vector2d>>> incident(x.size());
  for (Index r = 0; r < static_cast<Index>(rods.size()); ++r) {
    const Eigen::Vector2d g = (x[rods[r].second] - x[rods[r].first]).normalized();
    incident[rods[r].first].emplace_back(r, -g);
    incident[rods[r].second].emplace_back(r, g);
  }
  std::vector<Triplet> triplets;
  for (const auto& list : incident) {
    for (const auto& [r, gr] : list) {
      for (const auto& [s, gs] : list) triplets.emplace_back(r, s, gr.dot(gs));
    }
  }
  SparseMatrix S(static_cast<Index>(rods.size()), static_cast<Index>(rods.size()));
  S.setFromTriplets(triplets.begin(), triplets.end());
  S.makeCompressed();
  return S;
}

// Value sets of the chain's tridiagonal S (n rods at random angles).
std::vector<SparseMatrix> ChainValues(Index n, int sets) {
  std::vector<SparseMatrix> values;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI);
  std::vector<std::pair<Index, Index>> rods;
  for (Index i = 0; i < n; ++i) rods.emplace_back(i, i + 1);
  for (int s = 0; s < sets; ++s) {
    std::vector<Eigen::Vector2d> x(1, Eigen::Vector2d::Zero());
    for (Index i = 0; i < n; ++i) {
      const double t = angle(rng);
      x.push_back(x.back() + Eigen::Vector2d(std::cos(t), std::sin(t)));
    }
    values.push_back(RodMatrix(x, rods));
  }
  return values;
}

// Value sets of the K×K net's S (2K(K−1) rods on a jittered grid).
std::vector<SparseMatrix> NetValues(Index K, int sets) {
  std::vector<SparseMatrix> values;
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  std::vector<std::pair<Index, Index>> rods;
  for (Index i = 0; i < K; ++i) {
    for (Index j = 0; j + 1 < K; ++j) {
      rods.emplace_back(i * K + j, i * K + j + 1);
      rods.emplace_back(j * K + i, (j + 1) * K + i);
    }
  }
  for (int s = 0; s < sets; ++s) {
    std::vector<Eigen::Vector2d> x;
    for (Index i = 0; i < K; ++i) {
      for (Index j = 0; j < K; ++j) x.emplace_back(i + jitter(rng), j + jitter(rng));
    }
    values.push_back(RodMatrix(x, rods));
  }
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
      SpdSolverOptions options;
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
