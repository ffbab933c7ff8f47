// SPDX-License-Identifier: BSD-3-Clause
// The N-link chain in 3D (docs/problems.md §2.2, variant "chain3d"): the planar chain of chain.h
// with three coordinates per mass, so that the masses are free to leave the x₁-x₂ plane. N point
// masses m joined by massless rods of length l, the first rod-linked to a fixed pivot at the
// origin, gravity g in −x₂. A benchmark for large sparse constraint sets (up to 10⁶ links):
// construction, pattern and every evaluation are O(N); the constraint derivatives are
// HAND-WRITTEN (rod_network.h; C is block-bidiagonal, so C M⁻¹ Cᵀ is tridiagonal).
// x = (p₁ₓ, p₁ᵧ, p₁_z, …, p_Nₓ, p_Nᵧ, p_N_z), y likewise; constraint i is the rod into mass i.
// Defaults N = 10, m = 1, l = 1, g = 9.81; start straight in the x₁-x₂ plane at θ₀ = π/4 from
// the downward vertical, pᵢ(0) = i l (sin θ₀, −cos θ₀, 0), with the out-of-plane velocity of a
// rigid rotation about the pivot, yᵢ(0) = (0, 0, vz0 · i/N) (tip speed vz0; consistent, since
// every rod is perpendicular to x₃). With vz0 = 0 (the default) the motion stays in the plane
// exactly (no force and no rod direction has an x₃ component) and is that of the planar chain;
// with vz0 ≠ 0 it is genuinely 3D. Reference: the energy ½ m |y|² + m g Σ pᵢᵧ is conserved.
#ifndef DLM_COMPARISONS_PROBLEMS_CHAIN3D_H_
#define DLM_COMPARISONS_PROBLEMS_CHAIN3D_H_

#include "problems/problem.h"
#include "problems/rod_network.h"

namespace dlm {

// The 3D chain: rod i runs from mass i − 1 (the pivot for i = 0) to mass i (rod_network.h for
// the model's functions).
class Chain3d final : public RodNetwork<Chain3d, 3> {
 public:
  // links = N ≥ 1 (3N must fit an int), m > 0, l > 0, g finite. Throws Error(kIllInput)
  // otherwise.
  Chain3d(int links, double m, double l, double g);

  int nq() const override { return 3 * links_; }
  int nc() const override { return links_; }

  // Calls rod(i, i − 1, i) for i = 0 … N−1 (mass −1 is the pivot).
  template <typename RodFn>
  void ForEachRod(RodFn&& rod) const {
    for (int i = 0; i < links_; ++i) rod(i, i - 1, i);
  }

  // The straight start pᵢ = i l (sin θ₀, −cos θ₀, 0), 3N entries.
  Vector StraightStart(double theta0) const;
  // The start velocities yᵢ = (0, 0, vz0 · i/N), 3N entries.
  Vector OutOfPlaneVelocity(double vz0) const;

  int links() const { return links_; }

 private:
  int links_;
};

// The registry entry "chain3d".
ProblemSpec Chain3dProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_CHAIN3D_H_
