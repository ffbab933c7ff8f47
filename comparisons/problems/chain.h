// SPDX-License-Identifier: BSD-3-Clause
// The N-link planar chain (docs/problems.md §2): N point masses m joined by massless rods of length
// l, the first rod-linked to a fixed pivot at the origin, gravity g in −x₂. A benchmark for
// many constraints with sparse structure; its constraint derivatives are HAND-WRITTEN.
//
//   x = (p₁ₓ, p₁ᵧ, …, p_Nₓ, p_Nᵧ), y likewise;  M = m I_{2N};  B = (0, −m g, …, 0, −m g)
//   Pᵢ = |pᵢ − pᵢ₋₁|² − l²,  p₀ ≡ 0            (constraint i is the rod into mass i)
//   C: row i holds 2(pᵢ − pᵢ₋₁)ᵀ at the columns of pᵢ and −2(pᵢ − pᵢ₋₁)ᵀ at those of pᵢ₋₁
//      (block-bidiagonal, so C M⁻¹ Cᵀ is tridiagonal);  d = 0;  (Ċ y)ᵢ = 2 |yᵢ − yᵢ₋₁|²
//
// Defaults N = 10, m = 1, l = 1, g = 9.81; start straight at θ₀ = π/4 from the downward
// vertical, at rest: pᵢ(0) = i l (sin θ₀, −cos θ₀). References: the energy ½ m |y|² + m g Σ pᵢᵧ
// is conserved, and for small N the same chain in absolute link angles (minimal coordinates).
#ifndef DLM_COMPARISONS_PROBLEMS_CHAIN_H_
#define DLM_COMPARISONS_PROBLEMS_CHAIN_H_

#include "problems/problem.h"
#include "problems/rod_network.h"

namespace dlm {

// The planar chain: rod i runs from mass i − 1 (the pivot for i = 0) to mass i (rod_network.h
// for the model's functions).
class Chain final : public RodNetwork<Chain, 2> {
 public:
  // links = N ≥ 1, m > 0, l > 0, g finite. Throws Error(kIllInput) otherwise.
  Chain(int links, double m, double l, double g);

  int nq() const override { return 2 * links_; }
  int nc() const override { return links_; }

  // Calls rod(i, i − 1, i) for i = 0 … N−1 (mass −1 is the pivot): C is block-bidiagonal, so
  // C M⁻¹ Cᵀ is tridiagonal.
  template <typename RodFn>
  void ForEachRod(RodFn&& rod) const {
    for (int i = 0; i < links_; ++i) rod(i, i - 1, i);
  }

  // The straight start pᵢ = i l (sin θ₀, −cos θ₀), 2N entries.
  Vector StraightStart(double theta0) const;

  int links() const { return links_; }

 private:
  int links_;
};

// The registry entry "chain".
ProblemSpec ChainProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_CHAIN_H_
