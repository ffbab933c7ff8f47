// SPDX-License-Identifier: BSD-3-Clause
// The ERKStep plugin: the user's free-motion RHS wrapped with the discrete multiplier, served
// by StepHook's callbacks.
#include "dlm/erk_plugin.h"

#include "dlm/internal/plugin_access.h"
#include "dlm/internal/plugin_link.h"
#include "dlm/internal/user_data_registry.h"

#include <nvector/nvector_serial.h>

#include <cmath>
#include <sstream>

namespace dlm {

// The plugin's state, behind the public class (docs/api.md: the installed headers hold
// contracts only).
struct ErkPlugin::State {
  State(const MechanicalSystem& model, const MultiplierOptions& options)
      : link(model, options) {}
  PluginLink link;
  void* arkode_mem = nullptr;
  ARKPostProcessFn user_postprocess = nullptr;
  double fixed_h = 0.0;  ///< > 0: fixed steps
  double last_h = 0.0;   ///< size of the last accepted step (adaptive)
  const void* key = nullptr;  ///< the program's user data, under which the plugin is registered
  bool registered = false;
};

namespace {

// The plugin registered under ERKStep's user data (the program's), or nullptr after recording
// why (the plugin was destroyed, or ERKStepSetUserData replaced the pointer).
ErkPlugin* FindErkPlugin(const char* callback, void* user_data, double t) {
  auto* plugin = static_cast<ErkPlugin*>(
      internal::FindUserData(internal::PluginKind::kErkStep, user_data));
  if (plugin == nullptr) internal::RecordUnknownUserData(callback, user_data, t);
  return plugin;
}

}  // namespace

ErkPlugin::ErkPlugin(const MechanicalSystem& model, const MultiplierOptions& options)
    : state_(std::make_unique<State>(model, options)) {}

ErkPlugin::~ErkPlugin() {
  if (state_->registered) {
    internal::UnregisterUserData(internal::PluginKind::kErkStep, state_->key, this);
  }
}

const std::string& ErkPlugin::last_error() const { return state_->link.last_error().message(); }
ReturnCode ErkPlugin::last_error_code() const { return state_->link.last_error().code(); }
const RhsCounters& ErkPlugin::counters() const { return state_->link.rhs().counters(); }
SteppedRhs& ErkPlugin::rhs() { return state_->link.rhs(); }

int ErkPlugin::Attach(void* arkode_mem, ARKRhsFn user_rhs, void* user_data,
                      ARKPostProcessFn user_postprocess, double t0, N_Vector y0, double h) {
  state_->link.ClearErrors();
  const char* who = "ErkPlugin::Attach";
  try {
    state_->link.ConnectStepper(who, arkode_mem, user_rhs, user_data, y0, h);
    // ERKStep keeps the program's user data (its root functions get it); dlm's callbacks find
    // the plugin by it.
    if (state_->registered && state_->key != user_data) {
      internal::UnregisterUserData(internal::PluginKind::kErkStep, state_->key, this);
      state_->registered = false;
    }
    if (internal::RegisterUserData(internal::PluginKind::kErkStep, user_data, this) != nullptr) {
      throw Error(ReturnCode::kIllInput,
                  std::string(who) +
                      ": user_data is the user data of an ERKStep memory attached to another "
                      "dlm memory; each attached memory needs its own user_data pointer");
    }
    state_->key = user_data;
    state_->registered = true;
  } catch (const Error& e) {
    return state_->link.Fail(e);
  }
  state_->arkode_mem = arkode_mem;
  state_->user_postprocess = user_postprocess;
  state_->fixed_h = h;
  state_->last_h = h;
  if (ERKStepReInit(arkode_mem, &ErkPlugin::Rhs, t0, y0) != ARK_SUCCESS ||
      ERKStepSetUserData(arkode_mem, user_data) != ARK_SUCCESS ||
      ERKStepSetPostprocessStepFn(arkode_mem, &ErkPlugin::PostprocessStep) != ARK_SUCCESS) {
    return state_->link.Fail(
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
  StepHook& hook = state_->link.hook();
  hook.set_allow_retry(h == 0.0);  // adaptive steps can retry a recoverable failure smaller
  try {
    hook.Start(t0, N_VGetArrayPointer(y0), h > 0.0 ? h : 1.0);
    if (h == 0.0) state_->link.rhs().SuspendCompensation();  // no step size before the first step
  } catch (const Error& e) {
    return state_->link.Fail(e);
  }
  return 0;
}

int ErkPlugin::Detach(double t, N_Vector y) {
  state_->link.ClearErrors();
  try {
    state_->link.RequireDetachable("ErkPlugin::Detach", state_->arkode_mem);
  } catch (const Error& e) {
    return state_->link.Fail(e);
  }
  if (ERKStepReInit(state_->arkode_mem, state_->link.user_rhs(), t, y) != ARK_SUCCESS ||
      ERKStepSetUserData(state_->arkode_mem, state_->link.user_data()) != ARK_SUCCESS ||
      ERKStepSetPostprocessStepFn(state_->arkode_mem, state_->user_postprocess) != ARK_SUCCESS) {
    return state_->link.Fail(Error(ReturnCode::kIntegratorFailure,
                            "ErkPlugin::Detach: ERKStep refused the re-initialisation"));
  }
  state_->arkode_mem = nullptr;
  internal::UnregisterUserData(internal::PluginKind::kErkStep, state_->key, this);
  state_->registered = false;
  return 0;
}

int ErkPlugin::Rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  ErkPlugin* plugin = FindErkPlugin("dlm's ERKStep right-hand side", user_data, t);
  if (plugin == nullptr) return -1;
  if (plugin->state_->fixed_h == 0.0) {
    SteppedRhs& rhs = plugin->state_->link.rhs();
    double h = 0.0;
    ERKStepGetCurrentStep(plugin->state_->arkode_mem, &h);
    if (t == rhs.step_start().t) {
      // Stage 0: evaluated before its step size exists.
      if (plugin->state_->last_h > 0.0) {
        rhs.SetStepSize(plugin->state_->last_h);
      } else {
        rhs.SuspendCompensation();
      }
    } else if (h > 0.0) {
      rhs.SetStepSize(h);
    } else {
      rhs.SuspendCompensation();  // an auxiliary call (initial step estimate)
    }
  }
  return StepHook::Rhs(t, y, ydot, &plugin->state_->link.hook());
}

int ErkPlugin::PostprocessStep(double t, N_Vector y, void* user_data) {
  ErkPlugin* plugin = FindErkPlugin("dlm's ERKStep post-process function", user_data, t);
  if (plugin == nullptr) return -1;
  if (plugin->state_->fixed_h == 0.0) {
    // In the post-process function the current step is the one just taken (the next size is
    // chosen after it); ERKStepGetLastStep is not yet updated there.
    double h = 0.0;
    ERKStepGetCurrentStep(plugin->state_->arkode_mem, &h);
    if (h > 0.0) {
      plugin->state_->last_h = h;
      plugin->state_->link.hook().SetStepSize(h);
    }
  }
  const int flag = StepHook::PostprocessStep(t, y, &plugin->state_->link.hook());
  if (flag != 0 || plugin->state_->user_postprocess == nullptr) return flag;
  return plugin->state_->user_postprocess(t, y, plugin->state_->link.user_data());
}

}  // namespace dlm

namespace dlm::internal {
PluginLink& PluginAccess::Link(ErkPlugin& plugin) { return plugin.state_->link; }
}  // namespace dlm::internal
