// SPDX-License-Identifier: BSD-3-Clause
// Step-start bookkeeping shared by the formulations.
#include "dlm/stepped_rhs.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dlm/error.h"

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
}

void SteppedRhs::BeginStep(double t_n, const double* state_n, double h) {
  CheckStepSize(t_n, h);
  start_.t = t_n;
  start_.h = h;
  inverse_h_ = 1.0 / h;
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
}

void SteppedRhs::SuspendCompensation() { inverse_h_ = 0.0; }

void SteppedRhs::EvaluateFreeMotion(double t, const double* state, double* state_dot) const {
  const int flag = free_motion_(t, state, state_dot);
  if (flag == 0) return;
  std::ostringstream os;
  os << "at t = " << t << ": the free-motion right-hand side returned " << flag;
  throw Error(flag > 0 ? ReturnCode::kRecoverable : ReturnCode::kCallbackFailed, os.str());
}

}  // namespace dlm
