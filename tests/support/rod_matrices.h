// SPDX-License-Identifier: BSD-3-Clause
// The matrices S = C M⁻¹ Cᵀ of rod systems between unit masses, random in their values, fixed in
// their pattern: the two shapes dlm meets (a chain: tridiagonal S; a net: up to 7 entries a row).
// For exercising the SpdSolver back ends (spd_solver.h) in tests and benchmarks.
#ifndef DLM_TESTS_SUPPORT_ROD_MATRICES_H_
#define DLM_TESTS_SUPPORT_ROD_MATRICES_H_

#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "dlm/internal/spd_solver.h"

namespace dlm {
namespace testing {

// S = C M⁻¹ Cᵀ for rods (a, b) between particles at x with unit masses: S_rs = Σ_p g_rp · g_sp,
// g_rp = ∓ the unit direction of rod r at its ends p = a, b.
inline SparseMatrix RodMatrix(const std::vector<Eigen::Vector2d>& x,
                              const std::vector<std::pair<std::int64_t, std::int64_t>>& rods) {
  using Index = std::int64_t;
  std::vector<std::vector<std::pair<Index, Eigen::Vector2d>>> incident(x.size());
  for (Index r = 0; r < static_cast<Index>(rods.size()); ++r) {
    const Eigen::Vector2d g = (x[rods[r].second] - x[rods[r].first]).normalized();
    incident[rods[r].first].emplace_back(r, -g);
    incident[rods[r].second].emplace_back(r, g);
  }
  std::vector<Eigen::Triplet<double, Index>> triplets;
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

// S of a chain of n rods: particle 0 at the origin, rod i from particle i to i + 1 at a random
// angle (one draw of rng per rod). Tridiagonal.
inline SparseMatrix ChainRodMatrix(std::int64_t n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI);
  std::vector<Eigen::Vector2d> x(1, Eigen::Vector2d::Zero());
  std::vector<std::pair<std::int64_t, std::int64_t>> rods;
  for (std::int64_t i = 0; i < n; ++i) {
    const double t = angle(rng);
    x.push_back(x.back() + Eigen::Vector2d(std::cos(t), std::sin(t)));
    rods.emplace_back(i, i + 1);
  }
  return RodMatrix(x, rods);
}

// S of a K×K net: particles on the integer grid jittered by ±0.25 (two draws of rng each), rods
// between horizontal and vertical neighbours; 2K(K − 1) rows.
inline SparseMatrix NetRodMatrix(std::int64_t K, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  std::vector<Eigen::Vector2d> x;
  for (std::int64_t i = 0; i < K; ++i) {
    for (std::int64_t j = 0; j < K; ++j) x.emplace_back(i + jitter(rng), j + jitter(rng));
  }
  std::vector<std::pair<std::int64_t, std::int64_t>> rods;
  for (std::int64_t i = 0; i < K; ++i) {
    for (std::int64_t j = 0; j + 1 < K; ++j) {
      rods.emplace_back(i * K + j, i * K + j + 1);
      rods.emplace_back(j * K + i, (j + 1) * K + i);
    }
  }
  return RodMatrix(x, rods);
}

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_ROD_MATRICES_H_
