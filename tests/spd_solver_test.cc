// SPDX-License-Identifier: BSD-3-Clause
// The conformance suite of the SpdSolver seam (spd_solver.h): one parameterised suite that every
// back end (dense, klu, cholesky, banded, auto) must pass. Test matrices are S = C M⁻¹ Cᵀ of
// rod systems (a chain: tridiagonal; a K×K net: 2K(K−1) rods, the graph of a grid's edges) and
// random SPD matrices on fixed patterns (pentadiagonal, arrow, random sparse with diagonal
// dominance, block diagonal), n from 1 to 2000; the values change many times in one analysed
// pattern and every solve is compared with a dense Eigen LLT of the same S. Rank-deficient and
// indefinite S must be refused with a diagnosis that states the numerical rank; KLU's fallback
// from an ill-conditioned refactorisation to a full factorisation is counted. The allocation
// test lives in spd_solver_no_allocation_test.cc (it cannot run under sanitizers).
#include "dlm/internal/spd_solver.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "dlm/error.h"

namespace dlm {
namespace {

using Index = std::int64_t;
using Triplet = Eigen::Triplet<double, Index>;

constexpr double kTolerance = 1e-10;

SparseMatrix FromTriplets(Index n, const std::vector<Triplet>& triplets) {
  SparseMatrix S(n, n);
  S.setFromTriplets(triplets.begin(), triplets.end());
  S.makeCompressed();
  return S;
}

// ----- Rod systems: S = C M⁻¹ Cᵀ, C_r = w_r (∂|x_b − x_a| / ∂x) for rod r = (a, b, w). -----

struct Rod {
  Index a, b;
  double weight;
};

struct RodSystem {
  std::vector<Eigen::Vector2d> x;  // particle positions
  std::vector<double> mass;
  std::vector<Rod> rods;
};

// S_rs = Σ_p (σ_rp g_r) · (σ_sp g_s) / m_p over the particles p of both rods, with g_r the unit
// direction of rod r times its weight and σ = −1 at a, +1 at b. The pattern holds every pair of
// rods that share a particle, whatever the values.
SparseMatrix RodMatrix(const RodSystem& system) {
  const Index n = static_cast<Index>(system.rods.size());
  std::vector<std::vector<std::pair<Index, Eigen::Vector2d>>> incident(system.x.size());
  for (Index r = 0; r < n; ++r) {
    const Rod& rod = system.rods[r];
    const Eigen::Vector2d g = rod.weight * (system.x[rod.b] - system.x[rod.a]).normalized();
    incident[rod.a].emplace_back(r, -g);
    incident[rod.b].emplace_back(r, g);
  }
  std::vector<Triplet> triplets;
  for (std::size_t p = 0; p < incident.size(); ++p) {
    for (const auto& [r, gr] : incident[p]) {
      for (const auto& [s, gs] : incident[p]) {
        triplets.emplace_back(r, s, gr.dot(gs) / system.mass[p]);
      }
    }
  }
  return FromTriplets(n, triplets);
}

// A chain of n rods: particles 0 … n, rod i from particle i to i + 1 at a random angle.
RodSystem Chain(Index n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI), mass(0.5, 2.0);
  RodSystem system;
  system.x.emplace_back(0.0, 0.0);
  for (Index i = 0; i < n; ++i) {
    const double t = angle(rng);
    system.x.push_back(system.x.back() + Eigen::Vector2d(std::cos(t), std::sin(t)));
    system.rods.push_back({i, i + 1, 1.0});
  }
  for (std::size_t p = 0; p < system.x.size(); ++p) system.mass.push_back(mass(rng));
  return system;
}

// A K×K net: particles on a jittered grid, rods between horizontal and vertical neighbours.
RodSystem Net(Index K, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> jitter(-0.25, 0.25), mass(0.5, 2.0);
  RodSystem system;
  for (Index i = 0; i < K; ++i) {
    for (Index j = 0; j < K; ++j) {
      system.x.emplace_back(i + jitter(rng), j + jitter(rng));
      system.mass.push_back(mass(rng));
    }
  }
  for (Index i = 0; i < K; ++i) {
    for (Index j = 0; j + 1 < K; ++j) {
      system.rods.push_back({i * K + j, i * K + j + 1, 1.0});
      system.rods.push_back({j * K + i, (j + 1) * K + i, 1.0});
    }
  }
  return system;
}

// ----- Random SPD values on fixed patterns. -----

enum class Pattern { kChain, kPentadiagonal, kNet, kArrow, kRandomSparse, kBlockDiagonal };

const char* PatternName(Pattern p) {
  switch (p) {
    case Pattern::kChain:
      return "chain";
    case Pattern::kPentadiagonal:
      return "pentadiagonal";
    case Pattern::kNet:
      return "net";
    case Pattern::kArrow:
      return "arrow";
    case Pattern::kRandomSparse:
      return "random";
    case Pattern::kBlockDiagonal:
      return "block-diagonal";
  }
  return "?";
}

// Off-diagonal pairs (i < j) of a synthetic pattern; depends on (pattern, n) only.
std::vector<std::pair<Index, Index>> Pairs(Pattern pattern, Index n) {
  std::vector<std::pair<Index, Index>> pairs;
  std::mt19937_64 rng(1000 + n);
  if (pattern == Pattern::kPentadiagonal) {
    for (Index i = 0; i < n; ++i) {
      for (Index d = 1; d <= 2 && i + d < n; ++d) pairs.emplace_back(i, i + d);
    }
  } else if (pattern == Pattern::kArrow) {
    for (Index i = 1; i < n; ++i) pairs.emplace_back(0, i);
  } else if (pattern == Pattern::kRandomSparse) {
    std::set<std::pair<Index, Index>> set;
    std::uniform_int_distribution<Index> any(0, n - 1);
    for (Index i = 0; i < n && n > 1; ++i) {
      for (int k = 0; k < 3; ++k) {
        const Index j = any(rng);
        if (j != i) set.emplace(std::min(i, j), std::max(i, j));
      }
    }
    pairs.assign(set.begin(), set.end());
  }
  return pairs;
}

// Blocks (start, size) of the block-diagonal pattern, sizes 1 … 8.
std::vector<std::pair<Index, Index>> Blocks(Index n) {
  std::mt19937_64 rng(2000 + n);
  std::uniform_int_distribution<Index> size(1, 8);
  std::vector<std::pair<Index, Index>> blocks;
  for (Index start = 0; start < n;) {
    const Index b = std::min(size(rng), n - start);
    blocks.emplace_back(start, b);
    start += b;
  }
  return blocks;
}

// Diagonally dominant values on `pairs`, then symmetrically scaled by D = diag(10^U(−1, 1)).
SparseMatrix DominantMatrix(Index n, const std::vector<std::pair<Index, Index>>& pairs,
                            std::mt19937_64& rng) {
  std::uniform_real_distribution<double> off(-1.0, 1.0), margin(0.1, 1.0), exponent(-1.0, 1.0);
  std::vector<double> scale(n), diagonal(n, 0.0), values(pairs.size());
  for (Index i = 0; i < n; ++i) scale[i] = std::pow(10.0, exponent(rng));
  for (std::size_t e = 0; e < pairs.size(); ++e) {
    values[e] = off(rng);
    diagonal[pairs[e].first] += std::abs(values[e]);
    diagonal[pairs[e].second] += std::abs(values[e]);
  }
  std::vector<Triplet> triplets;
  for (std::size_t e = 0; e < pairs.size(); ++e) {
    const auto [i, j] = pairs[e];
    const double v = values[e] * scale[i] * scale[j];
    triplets.emplace_back(i, j, v);
    triplets.emplace_back(j, i, v);
  }
  for (Index i = 0; i < n; ++i) {
    triplets.emplace_back(i, i, (diagonal[i] + margin(rng)) * scale[i] * scale[i]);
  }
  return FromTriplets(n, triplets);
}

// Blocks G Gᵀ + 0.1 I with G uniform in [−1, 1]: SPD, not diagonally dominant.
SparseMatrix BlockDiagonalMatrix(Index n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Triplet> triplets;
  for (const auto& [start, b] : Blocks(n)) {
    Matrix G(b, b);
    for (Index i = 0; i < b; ++i) {
      for (Index j = 0; j < b; ++j) G(i, j) = u(rng);
    }
    const Matrix A = G * G.transpose() + 0.1 * Matrix::Identity(b, b);
    for (Index i = 0; i < b; ++i) {
      for (Index j = 0; j < b; ++j) triplets.emplace_back(start + i, start + j, A(i, j));
    }
  }
  return FromTriplets(n, triplets);
}

// Value set number `change` of `pattern` at size parameter `size` (n, or K for the net).
SparseMatrix MakeSpd(Pattern pattern, Index size, int change) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(pattern) * 1000003u + size * 101u + change);
  switch (pattern) {
    case Pattern::kChain:
      return RodMatrix(Chain(size, rng));
    case Pattern::kNet:
      return RodMatrix(Net(size, rng));
    case Pattern::kBlockDiagonal:
      return BlockDiagonalMatrix(size, rng);
    default:
      return DominantMatrix(size, Pairs(pattern, size), rng);
  }
}

Matrix RandomRhs(Index n, int seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Matrix B(n, 2);
  for (Index i = 0; i < n; ++i) {
    B(i, 0) = u(rng);
    B(i, 1) = u(rng);
  }
  return B;
}

// The reference S⁻¹ B by a dense Eigen LLT, computed once per (pattern, size, change) and shared
// by every back end's instance of the suite.
const Matrix& Reference(Pattern pattern, Index size, int change, const SparseMatrix& S,
                        const Matrix& B) {
  static std::map<std::tuple<int, Index, int>, Matrix> cache;
  const auto key = std::make_tuple(static_cast<int>(pattern), size, change);
  auto it = cache.find(key);
  if (it == cache.end()) {
    Eigen::LLT<Matrix> llt{Matrix(S)};
    EXPECT_EQ(llt.info(), Eigen::Success) << "the test matrix is not SPD";
    it = cache.emplace(key, llt.solve(B)).first;
  }
  return it->second;
}

double RelativeError(const Eigen::Ref<const Matrix>& x, const Eigen::Ref<const Matrix>& ref) {
  return (x - ref).norm() / ref.norm();
}

// S with the same pattern and NaN values: Analyze must not look at the values.
SparseMatrix WithNanValues(SparseMatrix S) {
  for (Index p = 0; p < S.nonZeros(); ++p) S.valuePtr()[p] = std::nan("");
  return S;
}

// S with row and column k set to zero (kept in the pattern).
SparseMatrix WithZeroRow(SparseMatrix S, Index k) {
  for (Index j = 0; j < S.outerSize(); ++j) {
    for (SparseMatrix::InnerIterator it(S, j); it; ++it) {
      if (it.row() == k || it.col() == k) it.valueRef() = 0.0;
    }
  }
  return S;
}

std::unique_ptr<SpdSolver> MakeSolver(LinearSolverKind kind) {
  LinearSolverOptions options;
  options.kind = kind;
  return SpdSolver::Create(options);
}

std::string RankText(Index r, Index n) {
  return "rank " + std::to_string(r) + " of " + std::to_string(n);
}

struct Case {
  Pattern pattern;
  Index size;  // n, or K for the net (n = 2K(K − 1))
};

std::vector<Case> Cases() {
  std::vector<Case> cases;
  for (Index n : {1, 2, 3, 10, 100, 1000, 2000}) cases.push_back({Pattern::kChain, n});
  for (Index n : {1, 2, 5, 40, 300, 1500}) cases.push_back({Pattern::kPentadiagonal, n});
  for (Index K : {2, 3, 5, 10, 20, 30}) cases.push_back({Pattern::kNet, K});
  for (Index n : {1, 2, 6, 50, 400, 1000}) cases.push_back({Pattern::kArrow, n});
  for (Index n : {2, 8, 60, 500, 1000}) cases.push_back({Pattern::kRandomSparse, n});
  for (Index n : {1, 7, 50, 400, 1200}) cases.push_back({Pattern::kBlockDiagonal, n});
  return cases;
}

// Fewer value changes for the large cases: the dense reference costs n³/3 flops each.
int Changes(Index n) { return n <= 200 ? 10 : n <= 800 ? 4 : 2; }

class SpdSolverConformance : public ::testing::TestWithParam<LinearSolverKind> {
 protected:
  std::unique_ptr<SpdSolver> Make() const { return MakeSolver(GetParam()); }
  bool IsDense() const { return GetParam() == LinearSolverKind::kDense; }
};

TEST_P(SpdSolverConformance, NameIsTheKindsName) {
  EXPECT_STREQ(Make()->name(), ToString(GetParam()));
}

// Every pattern and size; many value changes in one analysis; one- and two-column solves
// against the dense reference.
TEST_P(SpdSolverConformance, SolvesEveryPatternAgainstDenseLlt) {
  for (const Case& c : Cases()) {
    const SparseMatrix first = MakeSpd(c.pattern, c.size, 0);
    const Index n = first.rows();
    SCOPED_TRACE(std::string(PatternName(c.pattern)) + ", n = " + std::to_string(n));
    auto solver = Make();
    solver->Analyze(WithNanValues(first));
    const int changes = Changes(n);
    for (int change = 0; change < changes; ++change) {
      const SparseMatrix S = MakeSpd(c.pattern, c.size, change);
      ASSERT_EQ(S.nonZeros(), first.nonZeros()) << "the generator changed the pattern";
      const Matrix B = RandomRhs(n, change);
      const Matrix& X = Reference(c.pattern, c.size, change, S, B);
      ASSERT_TRUE(solver->Factorize(S)) << solver->Diagnose();
      Matrix two = B;
      solver->Solve(two);
      EXPECT_LT(RelativeError(two, X), kTolerance) << "change " << change;
      Matrix one = B.col(1);
      solver->Solve(one);
      EXPECT_LT(RelativeError(one, X.col(1)), kTolerance) << "change " << change;
    }
    EXPECT_EQ(solver->stats().analyses, 1);
    EXPECT_GE(solver->stats().factorizations, changes);
    EXPECT_EQ(solver->stats().solves, 2 * changes);
  }
}

TEST_P(SpdSolverConformance, AnalysesOnlyWhenThePatternChanges) {
  auto solver = Make();
  const SparseMatrix chain = MakeSpd(Pattern::kChain, 30, 0);
  solver->Analyze(chain);
  solver->Analyze(MakeSpd(Pattern::kChain, 30, 1));  // same pattern: no work
  EXPECT_EQ(solver->stats().analyses, 1);
  const SparseMatrix net = MakeSpd(Pattern::kNet, 5, 0);
  solver->Analyze(net);
  EXPECT_EQ(solver->stats().analyses, 2);
  ASSERT_TRUE(solver->Factorize(net)) << solver->Diagnose();
  Matrix B = RandomRhs(net.rows(), 3);
  const Matrix X = Matrix(net).llt().solve(B);
  solver->Solve(B);
  EXPECT_LT(RelativeError(B, X), kTolerance);
  EXPECT_THROW(solver->Factorize(chain), Error);  // not the analysed pattern
}

// B may be a block of a larger matrix: a leading dimension other than n.
TEST_P(SpdSolverConformance, SolvesIntoABlockOfALargerMatrix) {
  const SparseMatrix S = MakeSpd(Pattern::kNet, 6, 0);
  const Index n = S.rows();
  auto solver = Make();
  solver->Analyze(S);
  ASSERT_TRUE(solver->Factorize(S));
  const Matrix B = RandomRhs(n, 7);
  const Matrix X = Matrix(S).llt().solve(B);
  Matrix big = Matrix::Constant(n + 5, 4, 3.0);
  big.block(2, 1, n, 2) = B;
  solver->Solve(big.block(2, 1, n, 2));
  EXPECT_LT(RelativeError(big.block(2, 1, n, 2), X), kTolerance);
  EXPECT_EQ(big.col(0), Vector::Constant(n + 5, 3.0));
  EXPECT_EQ(big.col(3), Vector::Constant(n + 5, 3.0));
  EXPECT_EQ(big.block(0, 1, 2, 2), Matrix::Constant(2, 2, 3.0));
}

// A constraint stated twice (rod k again, with weight w): row n of S is w times row k.
SparseMatrix WithDependentRow(RodSystem system, Index k, double weight) {
  system.rods.push_back({system.rods[k].a, system.rods[k].b, weight});
  return RodMatrix(system);
}

TEST_P(SpdSolverConformance, RefusesDependentRowsAndStatesTheRank) {
  struct Deficient {
    const char* what;
    SparseMatrix S;
  };
  std::mt19937_64 rng(42);
  std::vector<Deficient> cases;
  cases.push_back({"chain, rod 10 twice", WithDependentRow(Chain(30, rng), 10, 2.0)});
  cases.push_back({"net, rod 5 twice", WithDependentRow(Net(4, rng), 5, -1.5)});
  cases.push_back({"chain, rod 0 twice", WithDependentRow(Chain(12, rng), 0, 1.0)});
  cases.push_back({"long chain (sparse QR rank)", WithDependentRow(Chain(1500, rng), 700, 3.0)});
  for (const Deficient& c : cases) {
    SCOPED_TRACE(c.what);
    const Index n = c.S.rows();
    auto solver = Make();
    solver->Analyze(c.S);
    EXPECT_FALSE(solver->Factorize(c.S));
    const std::string why = solver->Diagnose();
    EXPECT_NE(why.find(RankText(n - 1, n)), std::string::npos) << why;
    EXPECT_NE(why.find("singular"), std::string::npos) << why;
    Matrix ones = Matrix::Ones(n, 1);
    EXPECT_THROW(solver->Solve(ones), Error);  // nothing to solve with
  }
}

TEST_P(SpdSolverConformance, RefusesAZeroRowAndRecovers) {
  for (const Case& c : {Case{Pattern::kPentadiagonal, 40}, Case{Pattern::kArrow, 30},
                        Case{Pattern::kNet, 5}, Case{Pattern::kChain, 1}}) {
    const SparseMatrix good = MakeSpd(c.pattern, c.size, 0);
    const Index n = good.rows();
    SCOPED_TRACE(std::string(PatternName(c.pattern)) + ", n = " + std::to_string(n));
    auto solver = Make();
    solver->Analyze(good);
    const SparseMatrix bad = WithZeroRow(good, n / 2 == 0 ? 0 : 7 % n);
    EXPECT_FALSE(solver->Factorize(bad));
    const std::string why = solver->Diagnose();
    EXPECT_NE(why.find(RankText(n - 1, n)), std::string::npos) << why;
    // The same analysis serves the next, good values.
    ASSERT_TRUE(solver->Factorize(good)) << solver->Diagnose();
    Matrix B = RandomRhs(n, 1);
    const Matrix X = Matrix(good).llt().solve(B);
    solver->Solve(B);
    EXPECT_LT(RelativeError(B, X), kTolerance);
    EXPECT_EQ(solver->stats().analyses, 1);
  }
}

TEST_P(SpdSolverConformance, RefusesIndefiniteMatrices) {
  // A negative diagonal entry.
  SparseMatrix S = MakeSpd(Pattern::kPentadiagonal, 50, 0);
  S.coeffRef(20, 20) = -S.coeff(20, 20);
  // An indefinite 2×2 block with positive diagonal: [[1, 2], [2, 1]].
  std::vector<Triplet> triplets;
  for (Index b = 0; b < 10; ++b) {
    const double off = b == 6 ? 2.0 : 0.5;
    triplets.emplace_back(2 * b, 2 * b, 1.0);
    triplets.emplace_back(2 * b + 1, 2 * b + 1, 1.0);
    triplets.emplace_back(2 * b, 2 * b + 1, off);
    triplets.emplace_back(2 * b + 1, 2 * b, off);
  }
  for (const SparseMatrix& A : {S, FromTriplets(20, triplets)}) {
    auto solver = Make();
    solver->Analyze(A);
    EXPECT_FALSE(solver->Factorize(A));
    const std::string why = solver->Diagnose();
    EXPECT_NE(why.find("not positive definite"), std::string::npos) << why;
    EXPECT_NE(why.find(RankText(A.rows(), A.rows())), std::string::npos) << why;
  }
}

// 2×2 blocks [[2, 0.5], [0.5, 2]] except block 3, which is `block`.
SparseMatrix TwoByTwoBlocks(const Eigen::Matrix2d& block) {
  std::vector<Triplet> triplets;
  for (Index b = 0; b < 10; ++b) {
    Eigen::Matrix2d A;
    A << 2.0, 0.5, 0.5, 2.0;
    if (b == 3) A = block;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) triplets.emplace_back(2 * b + i, 2 * b + j, A(i, j));
    }
  }
  return FromTriplets(20, triplets);
}

// Value changes that make the kept pivot sequence useless: a tiny pivot (rcond ≈ 1e-15), then a
// zero diagonal that needs an off-diagonal pivot. Every back end refuses both and accepts the
// good values in between; KLU redoes a full factorisation exactly when it must.
TEST_P(SpdSolverConformance, IllConditionedRefactorisation) {
  Eigen::Matrix2d good, tiny, zero_diagonal;
  good << 2.0, 0.5, 0.5, 2.0;
  tiny << 1.0, 1.0, 1.0, 1.0 + 1e-15;
  zero_diagonal << 0.0, 1.0, 1.0, 0.0;
  struct Step {
    Eigen::Matrix2d block;
    bool accepted;
    long klu_full_factorizations;  // after this step; Analyze does the first
  };
  const std::vector<Step> steps = {{good, true, 1},           {tiny, false, 2}, {good, true, 2},
                                   {zero_diagonal, false, 3}, {good, true, 4},  {good, true, 4}};
  auto solver = Make();
  solver->Analyze(TwoByTwoBlocks(good));
  for (std::size_t i = 0; i < steps.size(); ++i) {
    SCOPED_TRACE("step " + std::to_string(i));
    const SparseMatrix S = TwoByTwoBlocks(steps[i].block);
    EXPECT_EQ(solver->Factorize(S), steps[i].accepted) << solver->Diagnose();
    if (steps[i].accepted) {
      Matrix B = RandomRhs(20, 5);
      const Matrix X = Matrix(S).llt().solve(B);
      solver->Solve(B);
      EXPECT_LT(RelativeError(B, X), kTolerance);
    } else {
      const std::string why = solver->Diagnose();
      EXPECT_NE(why.find(steps[i].block == tiny ? RankText(19, 20) : "not positive definite"),
                std::string::npos)
          << why;
    }
    if (GetParam() == LinearSolverKind::kKlu) {
      EXPECT_EQ(solver->stats().full_factorizations, steps[i].klu_full_factorizations);
    }
  }
  EXPECT_EQ(solver->stats().analyses, 1);
}

// With a threshold above every refactorisation's rcond, KLU falls back every time, and the full
// factorisations are counted; every other back end ignores the option.
TEST_P(SpdSolverConformance, RcondThresholdForcesFullFactorisations) {
  LinearSolverOptions options;
  options.kind = GetParam();
  options.klu_rcond_threshold = 0.999;
  auto solver = SpdSolver::Create(options);
  solver->Analyze(MakeSpd(Pattern::kChain, 50, 0));
  for (int change = 0; change < 5; ++change) {
    const SparseMatrix S = MakeSpd(Pattern::kChain, 50, change);
    ASSERT_TRUE(solver->Factorize(S)) << solver->Diagnose();
    Matrix B = RandomRhs(50, change);
    const Matrix X = Matrix(S).llt().solve(B);
    solver->Solve(B);
    EXPECT_LT(RelativeError(B, X), kTolerance);
  }
  if (GetParam() == LinearSolverKind::kKlu) {
    EXPECT_EQ(solver->stats().full_factorizations, 1 + 5);
    EXPECT_EQ(solver->stats().factorizations, 1 + 2 * 5);  // refactor, then the full one
  }
}

TEST_P(SpdSolverConformance, CountsWhatItDoes) {
  const SparseMatrix S = MakeSpd(Pattern::kNet, 4, 0);
  auto solver = Make();
  EXPECT_EQ(solver->stats().analyses, 0);
  solver->Analyze(S);
  const SpdSolverStats after_analysis = solver->stats();
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(solver->Factorize(S));
  Matrix B = RandomRhs(S.rows(), 0);
  for (int i = 0; i < 4; ++i) solver->Solve(B);
  EXPECT_EQ(solver->stats().analyses, 1);
  EXPECT_EQ(solver->stats().factorizations - after_analysis.factorizations, 3);
  EXPECT_EQ(solver->stats().solves, 4);
  EXPECT_EQ(solver->stats().full_factorizations, after_analysis.full_factorizations);
}

TEST_P(SpdSolverConformance, RejectsMisuse) {
  auto solver = Make();
  const SparseMatrix S = MakeSpd(Pattern::kChain, 10, 0);
  EXPECT_THROW(solver->Factorize(S), Error);  // before Analyze
  SparseMatrix rectangular(4, 3);
  rectangular.insert(0, 0) = 1.0;
  rectangular.makeCompressed();
  try {
    solver->Analyze(rectangular);
    ADD_FAILURE() << "a rectangular S was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ReturnCode::kIllInput);
  }
  std::vector<Triplet> lower_only = {{0, 0, 2.0}, {1, 1, 2.0}, {1, 0, 1.0}};
  EXPECT_THROW(solver->Analyze(FromTriplets(2, lower_only)), Error);
  solver->Analyze(S);
  Matrix ten = Matrix::Ones(10, 1), nine = Matrix::Ones(9, 1);
  EXPECT_THROW(solver->Solve(ten), Error);  // before Factorize
  ASSERT_TRUE(solver->Factorize(S));
  EXPECT_THROW(solver->Solve(nine), Error);
  EXPECT_THROW(solver->Factorize(MakeSpd(Pattern::kChain, 11, 0)), Error);
}

// The dense back end stores n² doubles and refuses S above DenseLimit(), naming the sparse back
// ends; every other back end takes such an S in its stride.
TEST_P(SpdSolverConformance, DenseLimit) {
  const Index n = SpdSolver::DenseLimit() + 1;
  const SparseMatrix S = MakeSpd(Pattern::kChain, n, 0);
  auto solver = Make();
  if (IsDense()) {
    try {
      solver->Analyze(S);
      ADD_FAILURE() << "the dense back end accepted n = " << n;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ReturnCode::kIllInput);
      const std::string what = e.what();
      for (const char* name : {"cholesky", "klu", "banded"}) {
        EXPECT_NE(what.find(name), std::string::npos) << what;
      }
    }
    return;
  }
  solver->Analyze(S);
  ASSERT_TRUE(solver->Factorize(S)) << solver->Diagnose();
  Matrix B = RandomRhs(n, 2);
  const Matrix B0 = B;
  solver->Solve(B);
  const SparseMatrix& Sref = S;
  EXPECT_LT((Sref * B - B0).norm() / B0.norm(), 1e-12);
}

TEST_P(SpdSolverConformance, EmptyMatrix) {
  SparseMatrix S(0, 0);
  S.makeCompressed();
  auto solver = Make();
  solver->Analyze(S);
  EXPECT_TRUE(solver->Factorize(S));
  Matrix B(0, 2);
  solver->Solve(B);
}

INSTANTIATE_TEST_SUITE_P(AllBackEnds, SpdSolverConformance,
                         ::testing::Values(LinearSolverKind::kDense, LinearSolverKind::kKlu,
                                           LinearSolverKind::kCholesky, LinearSolverKind::kBanded,
                                           LinearSolverKind::kAuto),
                         [](const ::testing::TestParamInfo<LinearSolverKind>& param) {
                           return std::string(ToString(param.param));
                         });

// ----- The seam itself. -----

TEST(LinearSolverOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(LinearSolverOptions().IsValid(&why)) << why;
}

TEST(LinearSolverOptions, InvalidOptionsAreRefusedByCreate) {
  LinearSolverOptions options;
  options.relative_pivot = -1.0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("relative_pivot"), std::string::npos) << why;
  EXPECT_THROW(SpdSolver::Create(options), Error);
  options = LinearSolverOptions();
  options.klu_rcond_threshold = std::nan("");
  EXPECT_FALSE(options.IsValid(&why));
  options = LinearSolverOptions();
  options.kind = static_cast<LinearSolverKind>(17);
  EXPECT_FALSE(options.IsValid(&why));
}

TEST(SpdSolverNames, RoundTripAndAvailability) {
  const std::vector<std::string> names = LinearSolverNames();
  EXPECT_EQ(names, (std::vector<std::string>{"dense", "klu", "cholesky", "banded", "auto"}));
  for (const std::string& name : names) {
    LinearSolverKind kind;
    ASSERT_TRUE(FromString(name, &kind)) << name;
    EXPECT_EQ(ToString(kind), name);
    EXPECT_TRUE(SpdSolver::IsAvailable(kind)) << name;
    EXPECT_STREQ(MakeSolver(kind)->name(), name.c_str());
  }
  LinearSolverKind kind = LinearSolverKind::kDense;
  EXPECT_FALSE(FromString("umfpack", &kind));
  EXPECT_EQ(kind, LinearSolverKind::kDense);
}

// Choose's rule on the shapes it was fitted to (see the cost model in spd_solver.cc).
TEST(SpdSolverChoose, PicksByStructure) {
  std::string why;
  std::vector<Triplet> full;
  for (Index i = 0; i < 64; ++i) {
    for (Index j = 0; j < 64; ++j) full.emplace_back(i, j, i == j ? 64.0 : 0.5);
  }
  EXPECT_EQ(SpdSolver::Choose(FromTriplets(64, full), &why), LinearSolverKind::kDense) << why;
  for (Index n : {10, 1000, 100000}) {
    EXPECT_EQ(SpdSolver::Choose(MakeSpd(Pattern::kChain, n, 0), &why), LinearSolverKind::kBanded)
        << why;
  }
  for (Index K : {5, 30}) {
    EXPECT_EQ(SpdSolver::Choose(MakeSpd(Pattern::kNet, K, 0), &why), LinearSolverKind::kCholesky)
        << why;
  }
  EXPECT_EQ(SpdSolver::Choose(MakeSpd(Pattern::kArrow, 1000, 0), &why), LinearSolverKind::kCholesky)
      << why;
  EXPECT_NE(why.find("RCM bandwidth"), std::string::npos) << why;
}

TEST(SpdSolverChoose, AutoSaysWhatItChoseWhenItRefuses) {
  std::mt19937_64 rng(3);
  const SparseMatrix S = WithDependentRow(Chain(40, rng), 3, 1.0);
  auto solver = MakeSolver(LinearSolverKind::kAuto);
  solver->Analyze(S);
  EXPECT_FALSE(solver->Factorize(S));
  const std::string why = solver->Diagnose();
  EXPECT_NE(why.find("auto chose"), std::string::npos) << why;
  EXPECT_NE(why.find(RankText(40, 41)), std::string::npos) << why;
}

}  // namespace
}  // namespace dlm
