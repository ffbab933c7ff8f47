// SPDX-License-Identifier: BSD-3-Clause
// The ERKStep plugin: the user's free-motion RHS wrapped with the discrete multiplier, served
// by StepHook's callbacks.
#include "dlm/erk_plugin.h"

#include <nvector/nvector_serial.h>

#include <cmath>
#include <sstream>

namespace dlm {

ErkPlugin::ErkPlugin(const MechanicalSystem& model, const MultiplierOptions& options)
    : link_(model, options) {}

int ErkPlugin::Attach(void* arkode_mem, ARKRhsFn user_rhs, void* user_data,
                      ARKPostProcessFn user_postprocess, double t0, N_Vector y0, double h) {
  link_.ClearErrors();
  const char* who = "ErkPlugin::Attach";
  try {
    link_.ConnectStepper(who, arkode_mem, user_rhs, user_data, y0, h);
  } catch (const Error& e) {
    return link_.Fail(e);
  }
  arkode_mem_ = arkode_mem;
  user_postprocess_ = user_postprocess;
  fixed_h_ = h;
  last_h_ = h;
  if (ERKStepReInit(arkode_mem, &ErkPlugin::Rhs, t0, y0) != ARK_SUCCESS ||
      ERKStepSetUserData(arkode_mem, this) != ARK_SUCCESS ||
      ERKStepSetPostprocessStepFn(arkode_mem, &ErkPlugin::PostprocessStep) != ARK_SUCCESS) {
    return link_.Fail(
        Error(ReturnCode::kIntegratorFailure, "ErkPlugin::Attach: ERKStep refused the set-up"));
  }
  if (h == 0.0) {
    ARKodeButcherTable table = nullptr;
    ERKStepGetCurrentButcherTable(arkode_mem, &table);
    if (table != nullptr && table->b[0] > 0.0) {
      const double growth = 1.0 + 0.5 / table->b[0];
      ERKStepSetMaxGrowth(arkode_mem, growth);
      ERKStepSetMaxFirstGrowth(arkode_mem, growth);
    }
  }
  StepHook& hook = link_.hook();
  hook.set_allow_retry(h == 0.0);  // adaptive steps can retry a recoverable failure smaller
  try {
    hook.Start(t0, N_VGetArrayPointer(y0), h > 0.0 ? h : 1.0);
    if (h == 0.0) link_.rhs().SuspendCompensation();  // no step size before the first step
  } catch (const Error& e) {
    return link_.Fail(e);
  }
  return 0;
}

int ErkPlugin::Detach(double t, N_Vector y) {
  link_.ClearErrors();
  try {
    link_.RequireDetachable("ErkPlugin::Detach", arkode_mem_);
  } catch (const Error& e) {
    return link_.Fail(e);
  }
  if (ERKStepReInit(arkode_mem_, link_.user_rhs(), t, y) != ARK_SUCCESS ||
      ERKStepSetUserData(arkode_mem_, link_.user_data()) != ARK_SUCCESS ||
      ERKStepSetPostprocessStepFn(arkode_mem_, user_postprocess_) != ARK_SUCCESS) {
    return link_.Fail(Error(ReturnCode::kIntegratorFailure,
                            "ErkPlugin::Detach: ERKStep refused the re-initialisation"));
  }
  arkode_mem_ = nullptr;
  return 0;
}

int ErkPlugin::Rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* plugin = static_cast<ErkPlugin*>(user_data);
  if (plugin->fixed_h_ == 0.0) {
    SteppedRhs& rhs = plugin->link_.rhs();
    double h = 0.0;
    ERKStepGetCurrentStep(plugin->arkode_mem_, &h);
    if (t == rhs.step_start().t) {
      // Stage 0: evaluated before its step size exists.
      if (plugin->last_h_ > 0.0) {
        rhs.SetStepSize(plugin->last_h_);
      } else {
        rhs.SuspendCompensation();
      }
    } else if (h > 0.0) {
      rhs.SetStepSize(h);
    } else {
      rhs.SuspendCompensation();  // an auxiliary call (initial step estimate)
    }
  }
  return StepHook::Rhs(t, y, ydot, &plugin->link_.hook());
}

int ErkPlugin::PostprocessStep(double t, N_Vector y, void* user_data) {
  auto* plugin = static_cast<ErkPlugin*>(user_data);
  if (plugin->fixed_h_ == 0.0) {
    // In the post-process function the current step is the one just taken (the next size is
    // chosen after it); ERKStepGetLastStep is not yet updated there.
    double h = 0.0;
    ERKStepGetCurrentStep(plugin->arkode_mem_, &h);
    if (h > 0.0) {
      plugin->last_h_ = h;
      plugin->link_.hook().SetStepSize(h);
    }
  }
  const int flag = StepHook::PostprocessStep(t, y, &plugin->link_.hook());
  if (flag != 0 || plugin->user_postprocess_ == nullptr) return flag;
  return plugin->user_postprocess_(t, y, plugin->link_.user_data());
}

}  // namespace dlm
