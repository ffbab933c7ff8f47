// SPDX-License-Identifier: BSD-3-Clause
// RHS and post-process-step callbacks of the stepping layer.
#include "dlm/internal/step_hook.h"

#include <nvector/nvector_serial.h>

namespace dlm {

void StepHook::Start(double t0, const double* state0, double h) {
  h_ = h;
  error_.Clear();
  rhs_->BeginStep(t0, state0, h);
}

void StepHook::SetStepSize(double h) {
  h_ = h;
  rhs_->SetStepSize(h);
}

int StepHook::Rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* hook = static_cast<StepHook*>(user_data);
  const int flag = GuardCallback(&hook->error_, [&] {
    const double* state = N_VGetArrayPointer(y);
    double* state_dot = N_VGetArrayPointer(ydot);
    hook->rhs_->Evaluate(t, state, state_dot);
    if (hook->observer_ != nullptr) {
      hook->observer_->OnStage(t, state, state_dot, hook->rhs_->step_start());
    }
  });
  return (flag > 0 && !hook->allow_retry_) ? -1 : flag;
}

int StepHook::PostprocessStep(double t, N_Vector y, void* user_data) {
  auto* hook = static_cast<StepHook*>(user_data);
  return GuardCallback(&hook->error_,
                       [&] { hook->rhs_->BeginStep(t, N_VGetArrayPointer(y), hook->h_); });
}

}  // namespace dlm
