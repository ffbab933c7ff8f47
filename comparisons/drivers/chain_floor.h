// SPDX-License-Identifier: BSD-3-Clause
// The lower bound of `dlm bench scaling` for the planar chain (problems/chain.h): the same
// right-hand side as SparseMechanicalRhs with X = Y = M⁻¹ (discrete or classical multiplier),
// hand-fused for the chain. S = C M⁻¹ Cᵀ is tridiagonal,
//
//   S_ii = (4/m) |eᵢ|² (2 for i > 0, 1 for i = 0),   S_{i−1,i} = −(4/m) eᵢ₋₁·eᵢ,
//
// with the link vectors eᵢ = pᵢ − pᵢ₋₁, and it is formed, factorised (Thomas elimination, i.e.
// L D Lᵀ as LAPACK dpttrf, without pivoting: S is SPD) and solved for both right-hand sides
// (μ and λ) in ONE forward pass over the links; the back substitution and the products
// ẋ = y + M⁻¹ Cᵀ μ, ẏ = M⁻¹ B + M⁻¹ Cᵀ λ are a second, backward pass. No pattern, no plan, no
// generic back end, no finiteness check: nothing but the arithmetic the chain needs.
#ifndef DLM_COMPARISONS_DRIVERS_CHAIN_FLOOR_H_
#define DLM_COMPARISONS_DRIVERS_CHAIN_FLOOR_H_

#include <vector>

#include "dlm/formulation.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

class ChainFloorRhs : public SteppedRhs {
 public:
  // The chain of problems/chain.h: links ≥ 1, m > 0, l > 0; kDiscrete or kClassical (throws
  // Error(kIllInput) otherwise).
  ChainFloorRhs(int links, double m, double l, double g, Formulation formulation);

  int state_size() const override { return 4 * n_; }
  int num_position_residuals() const override { return n_; }
  int num_velocity_residuals() const override { return n_; }
  int num_lambda() const override { return n_; }

  void Violations(double t, const double* state, VectorRef P, VectorRef V) override;
  void EvaluateForOutput(double t, const double* state) override;
  const Vector& lambda() const override { return lambda_; }
  const Vector& mu() const override { return mu_; }

 private:
  void Compute(double t, const double* state, double* state_dot, bool count) override;

  const int n_;
  const double m_, l_, g_;
  const bool discrete_;
  std::vector<double> ex_, ey_, off_, dinv_;  // link vectors, S's off-diagonal, 1/D of L D Lᵀ
  std::vector<double> zl_, zm_;               // −λ, −μ of the last evaluation (n + 1: 0 at n)
  Vector lambda_, mu_;                        // λ, μ (set by EvaluateForOutput)
  Vector scratch_dot_;
};

}  // namespace dlm

#endif  // DLM_COMPARISONS_DRIVERS_CHAIN_FLOOR_H_
