// SPDX-License-Identifier: BSD-3-Clause
// The fused tridiagonal chain right-hand side.
#include "drivers/chain_floor.h"

#include "dlm/error.h"

namespace dlm {

ChainFloorRhs::ChainFloorRhs(int links, double m, double l, double g, Formulation formulation)
    : n_(links), m_(m), l_(l), g_(g), discrete_(formulation == Formulation::kDiscrete) {
  if (links < 1 || !(m > 0.0) || !(l > 0.0)) {
    throw Error(ReturnCode::kIllInput, "ChainFloorRhs: links >= 1, m > 0, l > 0");
  }
  if (formulation != Formulation::kDiscrete && formulation != Formulation::kClassical) {
    throw Error(ReturnCode::kIllInput, "ChainFloorRhs: discrete or classical only");
  }
  InitStepStart(n_, n_);
  ex_.assign(n_ + 1, 0.0);
  ey_.assign(n_ + 1, 0.0);  // entry n stays 0: no link beyond the tip
  off_.assign(n_ + 1, 0.0);
  dinv_.assign(n_, 0.0);
  zl_.assign(n_ + 1, 0.0);  // entry n stays 0 (the back substitution reads it)
  zm_.assign(n_ + 1, 0.0);
  lambda_ = Vector::Zero(n_);
  mu_ = Vector::Zero(n_);
  scratch_dot_ = Vector::Zero(4 * n_);
}

void ChainFloorRhs::Violations(double, const double* state, VectorRef P, VectorRef V) {
  const double* x = state;
  const double* y = state + 2 * n_;
  double px = 0.0, py = 0.0, vx = 0.0, vy = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double ex = x[2 * i] - px, ey = x[2 * i + 1] - py;
    const double ux = y[2 * i] - vx, uy = y[2 * i + 1] - vy;
    P[i] = ex * ex + ey * ey - l_ * l_;
    V[i] = 2.0 * (ex * ux + ey * uy);
    px = x[2 * i], py = x[2 * i + 1], vx = y[2 * i], vy = y[2 * i + 1];
  }
}

void ChainFloorRhs::EvaluateForOutput(double t, const double* state) {
  Compute(t, state, scratch_dot_.data(), false);
  for (int i = 0; i < n_; ++i) {
    lambda_[i] = -zl_[i];
    mu_[i] = discrete_ ? -zm_[i] : 0.0;
  }
}

void ChainFloorRhs::Compute(double, const double* state, double* state_dot, bool count) {
  if (count) ++mutable_counters().factorizations;
  const double* x = state;
  const double* y = state + 2 * n_;
  double* x_dot = state_dot;
  double* y_dot = state_dot + 2 * n_;
  const double inv_h = inverse_step();
  const double* Pn = step_start().P.data();
  const double* Vn = step_start().V.data();
  const double s = 4.0 / m_;
  double* ex = ex_.data();
  double* ey = ey_.data();
  double* off = off_.data();
  double* dinv = dinv_.data();
  double* rl = zl_.data();
  double* rm = zm_.data();
  // Forward: link vectors, S, the right-hand sides C M⁻¹B + Ċy + V_n/h and C y + P_n/h, and
  // the elimination of both.
  double px = 0.0, py = 0.0, vx = 0.0, vy = 0.0;
  double prev_ex = 0.0, prev_ey = 0.0, prev_dinv = 0.0, prev_rl = 0.0, prev_rm = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double exi = x[2 * i] - px, eyi = x[2 * i + 1] - py;
    const double ux = y[2 * i] - vx, uy = y[2 * i + 1] - vy;
    px = x[2 * i], py = x[2 * i + 1], vx = y[2 * i], vy = y[2 * i + 1];
    ex[i] = exi, ey[i] = eyi;
    const double e2 = exi * exi + eyi * eyi;
    const double diag = (i > 0 ? 2.0 : 1.0) * s * e2;
    // (C M⁻¹ B)ᵢ = 2 eᵢ·(fᵢ − fᵢ₋₁) with f = (0, −g): nonzero only for the first link.
    double r_l = 2.0 * (ux * ux + uy * uy) + (i == 0 ? -2.0 * g_ * eyi : 0.0);
    double r_m = 0.0;
    if (discrete_) {
      r_l += inv_h * Vn[i];
      r_m = 2.0 * (exi * ux + eyi * uy) + inv_h * Pn[i];
    }
    double d = diag;
    if (i > 0) {
      const double o = -s * (prev_ex * exi + prev_ey * eyi);
      off[i] = o;
      const double c = o * prev_dinv;
      d -= c * o;
      r_l -= c * prev_rl;
      r_m -= c * prev_rm;
    }
    const double di = 1.0 / d;
    dinv[i] = di;
    rl[i] = r_l, rm[i] = r_m;
    prev_ex = exi, prev_ey = eyi, prev_dinv = di, prev_rl = r_l, prev_rm = r_m;
  }
  // Backward: z_i = D_i⁻¹ r_i − c_{i+1} z_{i+1} (c_{i+1} = off_{i+1}/D_i), λ = −z_λ, μ = −z_μ,
  // and block i of M⁻¹ Cᵀ u = (2/m)(eᵢ uᵢ − eᵢ₊₁ uᵢ₊₁).
  off[n_] = 0.0;
  const double t = 2.0 / m_;
  double next_l = 0.0, next_m = 0.0;  // z at i + 1 (0 beyond the tip)
  for (int i = n_ - 1; i >= 0; --i) {
    const double zl = (rl[i] - off[i + 1] * next_l) * dinv[i];
    rl[i] = zl;
    // λ = −z: ẏᵢ = fᵢ + (2/m)(eᵢ λᵢ − eᵢ₊₁ λᵢ₊₁) = fᵢ − (2/m)(eᵢ zᵢ − eᵢ₊₁ zᵢ₊₁)
    y_dot[2 * i] = -t * (ex[i] * zl - ex[i + 1] * next_l);
    y_dot[2 * i + 1] = -g_ - t * (ey[i] * zl - ey[i + 1] * next_l);
    next_l = zl;
    if (discrete_) {
      const double zm = (rm[i] - off[i + 1] * next_m) * dinv[i];
      rm[i] = zm;
      x_dot[2 * i] = y[2 * i] - t * (ex[i] * zm - ex[i + 1] * next_m);
      x_dot[2 * i + 1] = y[2 * i + 1] - t * (ey[i] * zm - ey[i + 1] * next_m);
      next_m = zm;
    } else {
      x_dot[2 * i] = y[2 * i];
      x_dot[2 * i + 1] = y[2 * i + 1];
    }
  }
  // ex_[n], ey_[n] are 0 (never written): the tip has no outer link.
}

}  // namespace dlm
