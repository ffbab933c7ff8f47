// SPDX-License-Identifier: BSD-3-Clause
// The ERKStep plugin: the user's free-motion RHS wrapped with the discrete multiplier, served
// by StepHook's callbacks.
#include "dlm/erk_plugin.h"

#include "dlm/internal/plugin_access.h"
#include "dlm/internal/plugin_link.h"
#include "dlm/internal/sundials_compat.h"

#include <nvector/nvector_serial.h>

#include <cmath>
#include <cstring>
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
  /// Fixed steps with a table whose last stage SUNDIALS 7 copies into the next stage 0
  /// (sun::ReusesLastStage): that stage is evaluated as the next step's stage 0 (see Rhs).
  bool last_stage_starts_next = false;
  int stages = 0;
  int stage = 0;                ///< index of the next stage of the current step
  bool next_started = false;    ///< the last stage began the next step at next_state
  Vector next_state;            ///< its state (y_{n+1}, bitwise for ARKODE's tables)
};

ErkPlugin::ErkPlugin(const MechanicalSystem& model, const MultiplierOptions& options)
    : state_(std::make_unique<State>(model, options)) {}

ErkPlugin::~ErkPlugin() = default;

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
  } catch (const Error& e) {
    return state_->link.Fail(e);
  }
  state_->arkode_mem = arkode_mem;
  state_->user_postprocess = user_postprocess;
  state_->fixed_h = h;
  if (ERKStepReInit(arkode_mem, &ErkPlugin::Rhs, t0, y0) != ARK_SUCCESS ||
      sun::erk::SetUserData(arkode_mem, this) != ARK_SUCCESS ||
      sun::erk::SetPostprocessStepFn(arkode_mem, &ErkPlugin::PostprocessStep) != ARK_SUCCESS) {
    return state_->link.Fail(
        Error(ReturnCode::kIntegratorFailure, "ErkPlugin::Attach: ERKStep refused the set-up"));
  }
  if (h == 0.0) {
    ARKodeButcherTable table = nullptr;
    ERKStepGetCurrentButcherTable(arkode_mem, &table);
    if (table != nullptr && table->b[0] > 0.0) {
      const double growth = 1.0 + 0.5 / table->b[0];
      sun::erk::SetMaxGrowth(arkode_mem, growth);
      sun::erk::SetMaxFirstGrowth(arkode_mem, growth);
    }
  }
  ARKodeButcherTable current = nullptr;
  ERKStepGetCurrentButcherTable(arkode_mem, &current);
  state_->last_stage_starts_next = h > 0.0 && sun::ReusesLastStage(current);
  state_->stages = current != nullptr ? current->stages : 0;
  state_->stage = 0;
  state_->next_started = false;
  state_->next_state = Vector::Zero(state_->link.rhs().state_size());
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
      sun::erk::SetUserData(state_->arkode_mem, state_->link.user_data()) != ARK_SUCCESS ||
      sun::erk::SetPostprocessStepFn(state_->arkode_mem, state_->user_postprocess) != ARK_SUCCESS) {
    return state_->link.Fail(Error(ReturnCode::kIntegratorFailure,
                            "ErkPlugin::Detach: ERKStep refused the re-initialisation"));
  }
  state_->arkode_mem = nullptr;
  return 0;
}

int ErkPlugin::Rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* plugin = static_cast<ErkPlugin*>(user_data);
  State& s = *plugin->state_;
  if (s.last_stage_starts_next && t >= s.link.rhs().step_start().t && s.stage++ == s.stages - 1) {
    // The last stage of a stiffly accurate table is at (t_n + h, y_{n+1}) and has weight
    // b_{s-1} = 0 in y_{n+1}; SUNDIALS 7 copies it into stage 0 of the next step. So it is
    // evaluated as that stage 0, with the next step's start (fixed steps: the same h), exactly
    // what 6.4 evaluated afresh (docs/sundials.md "SUNDIALS 7.1.1").
    const int flag = StepHook::PostprocessStep(t, y, &s.link.hook());
    if (flag != 0) return flag;
    s.next_state = Eigen::Map<const Vector>(N_VGetArrayPointer(y), s.next_state.size());
    s.next_started = true;
  }
  if (s.fixed_h == 0.0) {
    SteppedRhs& rhs = plugin->state_->link.rhs();
    double h = 0.0;
    sun::erk::GetCurrentStep(plugin->state_->arkode_mem, &h);
    // The getter's h serves every call. At stage 0 it is the attempt's h on SUNDIALS 7 (stage 0
    // is evaluated when the attempt begins; a retry reuses the rejected attempt's) and the
    // previous step's on 6.4 (evaluated at the end of that step, before the next size exists).
    // 0 before the first step and in the initial step estimate: compensation suspended.
    if (h > 0.0) {
      rhs.SetStepSize(h);
    } else {
      rhs.SuspendCompensation();
    }
  }
  return StepHook::Rhs(t, y, ydot, &plugin->state_->link.hook());
}

int ErkPlugin::PostprocessStep(double t, N_Vector y, void* user_data) {
  auto* plugin = static_cast<ErkPlugin*>(user_data);
  if (plugin->state_->fixed_h == 0.0) {
    // In the post-process function the current step is the one just taken (the next size is
    // chosen after it); ERKStepGetLastStep is not yet updated there.
    double h = 0.0;
    sun::erk::GetCurrentStep(plugin->state_->arkode_mem, &h);
    if (h > 0.0) {
      plugin->state_->link.hook().SetStepSize(h);
    }
  }
  State& s = *plugin->state_;
  const bool started = s.next_started && t == s.link.rhs().step_start().t &&
                       std::memcmp(N_VGetArrayPointer(y), s.next_state.data(),
                                   sizeof(double) * s.next_state.size()) == 0;
  s.next_started = false;
  s.stage = 1;  // stage 0 of the next step: the copy (when last_stage_starts_next)
  const int flag = started ? 0 : StepHook::PostprocessStep(t, y, &s.link.hook());
  if (flag != 0 || plugin->state_->user_postprocess == nullptr) return flag;
  return plugin->state_->user_postprocess(t, y, plugin->state_->link.user_data());
}

}  // namespace dlm

namespace dlm::internal {
PluginLink& PluginAccess::Link(ErkPlugin& plugin) { return plugin.state_->link; }
}  // namespace dlm::internal
