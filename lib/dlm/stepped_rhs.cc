// SPDX-License-Identifier: BSD-3-Clause
// Step-start bookkeeping shared by the formulations.
#include "dlm/stepped_rhs.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "dlm/error.h"
#include "dlm/internal/finite_check.h"

namespace dlm {
namespace {

void CheckStepSize(double t, double h) {
  if (!(h > 0.0) || !std::isfinite(h)) {
    std::ostringstream os;
    os << "the step size at t = " << t << " is " << h << "; it must be positive and finite";
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

}  // namespace

void SteppedRhs::InitStepStart(int num_P, int num_V) {
  start_.P = Vector::Zero(num_P);
  start_.V = Vector::Zero(num_V);
  corrector_P_ = Vector::Zero(num_P);
  corrector_V_ = Vector::Zero(num_V);
}

void SteppedRhs::BeginStep(double t_n, const double* state_n, double h) {
  CheckStepSize(t_n, h);
  start_.t = t_n;
  start_.h = h;
  inverse_h_ = 1.0 / h;
  at_corrector_ = false;
  Violations(t_n, state_n, start_.P, start_.V);
  ++counters_.step_starts;
  if (start_.P.size() > 0) {
    counters_.max_abs_P = std::max(counters_.max_abs_P, start_.P.cwiseAbs().maxCoeff());
  }
  if (start_.V.size() > 0) {
    counters_.max_abs_V = std::max(counters_.max_abs_V, start_.V.cwiseAbs().maxCoeff());
  }
}

void SteppedRhs::SetStepSize(double h) {
  CheckStepSize(start_.t, h);
  start_.h = h;
  inverse_h_ = 1.0 / h;
  at_corrector_ = false;
}

void SteppedRhs::SuspendCompensation() {
  inverse_h_ = 0.0;
  at_corrector_ = false;
}

void SteppedRhs::SetCorrector(double gamma, const double* a) {
  if (!(gamma > 0.0) || !std::isfinite(gamma)) {
    std::ostringstream os;
    os << "the corrector's gamma is " << gamma << "; it must be positive and finite";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  SizeCorrectorStorage();
  std::copy(a, a + state_size(), corrector_a_.data());
  gamma_ = gamma;
  inverse_h_ = 1.0 / gamma;
  at_corrector_ = true;
}

void SteppedRhs::SizeCorrectorStorage() {
  const int n = state_size();
  if (corrector_a_.size() == n) return;  // sized at the first use, reused afterwards
  corrector_a_.resize(n);
  corrector_state_.resize(n);
  corrector_scratch_.resize(num_velocity_residuals());
  corrector_V2_.resize(num_velocity_residuals());
  corrector_Pscratch_.resize(num_position_residuals());
}

void SteppedRhs::RecordState(double t, const double* state) {
  SizeCorrectorStorage();
  Violations(t, state, corrector_Pscratch_, corrector_scratch_);
  ++counters_.step_starts;
  if (corrector_Pscratch_.size() > 0) {
    counters_.max_abs_P = std::max(counters_.max_abs_P, corrector_Pscratch_.cwiseAbs().maxCoeff());
  }
  if (corrector_scratch_.size() > 0) {
    counters_.max_abs_V = std::max(counters_.max_abs_V, corrector_scratch_.cwiseAbs().maxCoeff());
  }
}

void SteppedRhs::ProjectOntoTangent(double t, const double* state, const double* w, double* out) {
  SizeCorrectorStorage();
  const int n = state_size() / 2;
  const int m = num_position_residuals();
  // ρ_μ = C w_x − d + P_eff with P_eff = d; ρ_λ = J w_y + acc(x, w_x) + V_eff with
  // V_eff = −acc(x, w_x): the multipliers then remove exactly the normal components.
  corrector_state_.head(n) = Eigen::Map<const Vector>(state, n);
  corrector_state_.tail(n).setZero();
  Violations(t, corrector_state_.data(), corrector_Pscratch_, corrector_scratch_);
  corrector_P_ = -corrector_scratch_.head(m);  // d
  corrector_state_.tail(n) = Eigen::Map<const Vector>(w, n);
  if (corrector_V_.size() > 0) {
    AccelerationTerms(t, corrector_state_.data(), corrector_V_);
    corrector_V_ = -corrector_V_;
  }
  ComputeProjection(t, corrector_state_.data(), w, out);
}

void SteppedRhs::ComputeProjection(double t, const double* compute_state, const double* w,
                                   double* out) {
  const bool saved_corrector = at_corrector_;
  const double saved_inverse = inverse_h_;
  projection_input_ = w;
  at_corrector_ = true;  // compensation_P()/_V() read corrector_P_/V_
  inverse_h_ = 1.0;
  try {
    Compute(t, compute_state, out, /*count=*/true);
  } catch (...) {
    projection_input_ = nullptr;
    at_corrector_ = saved_corrector;
    inverse_h_ = saved_inverse;
    throw;
  }
  projection_input_ = nullptr;
  at_corrector_ = saved_corrector;
  inverse_h_ = saved_inverse;
}

void SteppedRhs::CorrectorTerms(double t, const double* state, const double* a, double gamma,
                                VectorRef P_eff, VectorRef V_eff) {
  const int n = state_size() / 2;
  const int m = num_position_residuals();
  Eigen::Map<const Vector> x(state, n), a_x(a, n), a_y(a + n, n);
  // At (x, (x − a_x)/γ) the velocity residuals are C (x − a_x)/γ − d (first m rows).
  corrector_state_.head(n) = x;
  corrector_state_.tail(n) = (x - a_x) / gamma;
  Violations(t, corrector_state_.data(), P_eff, corrector_scratch_);
  P_eff -= gamma * corrector_scratch_.head(m);
  // At (x, a_y): J a_y − [d; b].
  corrector_state_.tail(n) = a_y;
  Violations(t, corrector_state_.data(), corrector_Pscratch_, V_eff);
  AccelerationTerms(t, state, corrector_scratch_);
  V_eff -= gamma * corrector_scratch_;
}

void SteppedRhs::AccelerationTerms(double, const double*, VectorRef) {
  throw Error(ReturnCode::kIllInput,
              "this right-hand side has no velocity-level rows to take at a corrector");
}

void SteppedRhs::EvaluateAtCorrector(double t, const double* state, double* state_dot) {
  CorrectorTerms(t, state, corrector_a_.data(), gamma_, corrector_P_, corrector_V_);
  Compute(t, state, state_dot, /*count=*/true);
  if (!corrector_coupling_ || corrector_V_.size() == 0) return;
  // T = ∂V/∂x · w with w = a_x + γ ẋ − x. acc(x, v) = Ċv − ḋ along ẋ = v is quadratic in v,
  // acc = P_xx(v, v) + 2 P_xt v + P_tt, so T = P_xx(w, y) + P_xt w = (acc(x, y + w) −
  // acc(x, y − w))/4 exactly (for velocity-level rows A y − b, the symmetric part of A_x).
  const int n = state_size() / 2;
  Eigen::Map<const Vector> x(state, n), y(state + n, n), x_dot(state_dot, n),
      a_x(corrector_a_.data(), n);
  corrector_state_.head(n) = x;
  corrector_state_.tail(n) = y + (a_x + gamma_ * x_dot - x);
  AccelerationTerms(t, corrector_state_.data(), corrector_V2_);
  corrector_state_.tail(n) = y - (a_x + gamma_ * x_dot - x);
  AccelerationTerms(t, corrector_state_.data(), corrector_scratch_);
  corrector_V_ += 0.25 * (corrector_V2_ - corrector_scratch_);
  Compute(t, state, state_dot, /*count=*/true);
}

DLM_COLD void SteppedRhs::ThrowNonFiniteFreeMotion(double t, const double* state_dot) const {
  int i = 0;
  while (i + 1 < state_size() && std::isfinite(state_dot[i])) ++i;
  std::ostringstream os;
  os << "at t = " << t << ": the free-motion right-hand side (the program's f) returned "
     << state_dot[i] << " in component " << i << "; it must be finite";
  throw Error(ReturnCode::kNonFinite, os.str());
}

void SteppedRhs::EvaluateFreeMotion(double t, const double* state, double* state_dot) const {
  if (projection_input_ != nullptr) {
    std::copy(projection_input_, projection_input_ + state_size(), state_dot);
    return;
  }
  const int flag = free_motion_(t, state, state_dot);
  if (flag == 0) {
    // Named here, before the multipliers spread a non-finite value over every component.
    if (!internal::AllFinite(state_dot, state_size())) ThrowNonFiniteFreeMotion(t, state_dot);
    return;
  }
  std::ostringstream os;
  os << "at t = " << t << ": the free-motion right-hand side returned " << flag;
  throw Error(flag > 0 ? ReturnCode::kRecoverable : ReturnCode::kCallbackFailed, os.str());
}

}  // namespace dlm
