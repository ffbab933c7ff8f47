// SPDX-License-Identifier: BSD-3-Clause
// The net (docs/problems.md §2.3, variant "net"): a K×K grid of masses m in 3D, spacing l, joined
// by massless rods of length l along the grid lines (the constraint graph has loops), lying flat
// in the horizontal plane x₃ = 0 at rest and held at ONE corner: grid point (0, 0) is fixed at
// the origin and left out of the state, and the rods to it constrain its two neighbours. Gravity
// g in −x₃. A benchmark for large sparse constraint sets whose C M⁻¹ Cᵀ is not banded narrowly
// (bandwidth growing with K): up to K ≈ 224 (10⁵ constraints) and beyond; construction, pattern
// and every evaluation are O(K²). The constraint derivatives are HAND-WRITTEN (rod_network.h:
// P_r = |p_b − p_a|² − l², d = 0, (Ċ y)_r = 2 |y_b − y_a|², M = m I). Point (i, j) ≠ (0, 0) is
// state point s = i·K + j − 1 (x[3s … 3s+2]), at (j l, i l, 0) at rest; the rods along rows come
// first, then those along columns (ForEachRod). Defaults K = 10, m = 1, l = 1, g = 9.81; start
// flat at rest (consistent). Reference: the energy ½ m |y|² + m g Σ p_z is conserved. (Held at
// two corners of one edge, the straight, taut row between them would be rank-deficient.)
#ifndef DLM_COMPARISONS_PROBLEMS_NET_H_
#define DLM_COMPARISONS_PROBLEMS_NET_H_

#include "problems/problem.h"
#include "problems/rod_network.h"

namespace dlm {

// The net: rods along the grid rows, then along its columns (rod_network.h for the model's
// functions).
class Net final : public RodNetwork<Net, 3> {
 public:
  // 2 ≤ K ≤ 10000, m > 0, l > 0, g finite. Throws Error(kIllInput) otherwise.
  Net(int K, double m, double l, double g);

  int nq() const override { return 3 * (K_ * K_ - 1); }
  int nc() const override { return 2 * K_ * (K_ - 1); }

  // Calls rod(r, a, b) for every rod r = 0 … nc−1 in constraint order, with a and b the state
  // points of its two ends (a = −1 for the fixed corner; b is never the corner): first the
  // K(K−1) rods along rows, rod i·(K−1) + j between (i, j) and (i, j+1); then the K(K−1) rods
  // along columns, rod K(K−1) + i·K + j between (i, j) and (i+1, j).
  template <typename RodFn>
  void ForEachRod(RodFn&& rod) const {
    int r = 0;
    for (int i = 0; i < K_; ++i) {
      for (int j = 0; j + 1 < K_; ++j) rod(r++, i * K_ + j - 1, i * K_ + j);
    }
    for (int i = 0; i + 1 < K_; ++i) {
      for (int j = 0; j < K_; ++j) rod(r++, i * K_ + j - 1, (i + 1) * K_ + j - 1);
    }
  }

  // The flat rest positions: point (i, j) at (j l, i l, 0), 3(K² − 1) entries.
  Vector FlatStart() const;

  int K() const { return K_; }

 private:
  int K_;
};

// The registry entry "net".
ProblemSpec NetProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_NET_H_
