// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The compensated right-hand sides of the discrete multipliers (docs/method.md §3), one row at
/// a time, in the one place every back end (dense, sparse, fused sweeps, first order) takes them
/// from:
///
///     ρ_μ,r = (C y)_r − d_r + P_n,r / h          (the position-level system, C X Cᵀ μ = −ρ_μ)
///     ρ_λ,r = (J M⁻¹ f)_r + acc_r + V_n,r / h    (the velocity-level system, J Y Jᵀ λ = −ρ_λ)
///
/// with acc = [Ċy − ḋ; Ȧy − ḃ] and P_n, V_n frozen at the step start (step_start.h). For a
/// first-order system the position-level form applies with C G⁻¹ f in place of C y. h⁻¹ = 0
/// (compensation suspended) leaves the classical right-hand sides. Inline, so that the fused
/// loops that call them per row compile to the same instructions as the formula written out.
#ifndef DLM_COMPENSATED_RHS_H_
#define DLM_COMPENSATED_RHS_H_

namespace dlm {

/// The terms that ρ_μ,r adds to (C y)_r: h⁻¹ P_n,r − d_r, so that ρ_μ,r = (C y)_r +
/// PositionCompensation(d_r, P_n,r, h⁻¹). (A loop that accumulates −(C y)_r subtracts it.)
inline double PositionCompensation(double d_r, double P_n_r, double inverse_h) {
  return inverse_h * P_n_r - d_r;
}

/// The terms that ρ_λ,r adds to (J M⁻¹ f)_r: acc_r + h⁻¹ V_n,r, with acc_r = (Ċy − ḋ)_r (or
/// (Ȧy − ḃ)_r for a velocity-level row); kCompensate = false drops h⁻¹ V_n,r at compile time
/// (the classical multiplier in a fused loop).
template <bool kCompensate = true>
inline double VelocityCompensation(double acc_r, double V_n_r, double inverse_h) {
  return kCompensate ? acc_r + inverse_h * V_n_r : acc_r;
}

/// rho ← rho − d + h⁻¹ P_n over k rows, rho holding C y on entry (the vector form of
/// PositionCompensation; d may be null for d = 0).
inline void AddPositionCompensation(int k, const double* d, const double* P_n, double inverse_h,
                                    double* rho) {
  for (int r = 0; r < k; ++r) {
    rho[r] += PositionCompensation(d ? d[r] : 0.0, P_n[r], inverse_h);
  }
}

/// rho ← rho + acc + h⁻¹ V_n over k rows, rho holding J M⁻¹ f on entry (the vector form of
/// VelocityCompensation).
inline void AddVelocityCompensation(int k, const double* acc, const double* V_n, double inverse_h,
                                    double* rho) {
  for (int r = 0; r < k; ++r) rho[r] += VelocityCompensation(acc[r], V_n[r], inverse_h);
}

}  // namespace dlm

#endif  // DLM_COMPENSATED_RHS_H_
