// SPDX-License-Identifier: BSD-3-Clause
// The ARKStep plugin (explicit mode): StepHook's callbacks with h from ARKStepGetCurrentStep,
// and the interpolant's extra call reused as the next stage 0 in fixed-step runs.
#include "dlm/arkstep_plugin.h"

#include "dlm/internal/plugin_access.h"
#include "dlm/internal/plugin_link.h"
#include "dlm/internal/user_data_registry.h"

#include <arkode/arkode_arkstep.h>
#include <nvector/nvector_serial.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>

namespace dlm {

// The plugin's state, behind the public class (docs/api.md: the installed headers hold
// contracts only).
struct ArkStepPlugin::State {
  State(const MechanicalSystem& model, const MultiplierOptions& options)
      : link(model, options) {}

  PluginLink link;
  void* arkode_mem = nullptr;
  ARKPostProcessFn user_postprocess = nullptr;
  double fixed_h = 0.0;
  StageObserver* observer = nullptr;
  bool after_step = false;  ///< the next call is the extra one
  // The extra call after a step (fixed steps): its state and result, for stage 0.
  bool cached = false;
  double cached_t = 0.0;
  Vector cached_y, cached_f;
  long reused = 0;
  const void* key = nullptr;  ///< the program's user data, under which the plugin is registered
  bool registered = false;
};

namespace {

// The plugin registered under ARKStep's user data (the program's), or nullptr after recording
// why (the plugin was destroyed, or ARKStepSetUserData replaced the pointer).
ArkStepPlugin* FindArkStepPlugin(const char* callback, void* user_data, double t) {
  auto* plugin = static_cast<ArkStepPlugin*>(
      internal::FindUserData(internal::PluginKind::kArkStep, user_data));
  if (plugin == nullptr) internal::RecordUnknownUserData(callback, user_data, t);
  return plugin;
}

}  // namespace

ArkStepPlugin::ArkStepPlugin(const MechanicalSystem& model, const MultiplierOptions& options)
    : state_(std::make_unique<State>(model, options)) {}

ArkStepPlugin::~ArkStepPlugin() {
  if (state_->registered) {
    internal::UnregisterUserData(internal::PluginKind::kArkStep, state_->key, this);
  }
}

const std::string& ArkStepPlugin::last_error() const { return state_->link.last_error().message(); }
ReturnCode ArkStepPlugin::last_error_code() const { return state_->link.last_error().code(); }
const RhsCounters& ArkStepPlugin::counters() const { return state_->link.rhs().counters(); }
SteppedRhs& ArkStepPlugin::rhs() { return state_->link.rhs(); }
long ArkStepPlugin::reused_evaluations() const { return state_->reused; }


void ArkStepPlugin::RequireExplicit(void* arkode_mem) {
  // ARKStep has no getter for its implicit part or its mass solver (the mass getters print an
  // error when there is none); ARKStepPrintMem writes "user_implicit = 1" for an implicit part
  // and "msolve_type = -1" when no mass solver is attached.
  bool implicit = false, mass = false;
  if (std::FILE* file = std::tmpfile()) {
    ARKStepPrintMem(arkode_mem, file);
    std::rewind(file);
    char line[256];
    while (std::fgets(line, sizeof line, file) != nullptr) {
      if (std::strstr(line, "user_implicit = 1") != nullptr) implicit = true;
      if (std::strstr(line, "msolve_type = ") != nullptr &&
          std::strstr(line, "msolve_type = -1") == nullptr) {
        mass = true;
      }
    }
    std::fclose(file);
  }
  if (implicit) {
    throw Error(ReturnCode::kIllInput,
                "ArkStepPlugin::Attach: this ARKStep memory has an implicit part fi (ImEx or "
                "implicit); the plugin takes explicit set-ups only, ARKStepCreate(fe, NULL, …): "
                "dlm's multipliers need every stage explicit");
  }
  if (mass) {
    throw Error(ReturnCode::kIllInput,
                "ArkStepPlugin::Attach: this ARKStep memory has a mass matrix solver "
                "(ARKStepSetMassLinearSolver); the model's mass M is dlm's, give fe = M⁻¹(B + F) "
                "without an ARKStep mass matrix");
  }
}

int ArkStepPlugin::Attach(void* arkode_mem, ARKRhsFn fe, void* user_data,
                          ARKPostProcessFn user_postprocess, double t0, N_Vector y0, double h) {
  state_->link.ClearErrors();
  const char* who = "ArkStepPlugin::Attach";
  try {
    RequireMemory(arkode_mem, who, "arkode_mem");
    RequireExplicit(arkode_mem);
    state_->link.ConnectStepper(who, arkode_mem, fe, user_data, y0, h);
    // ARKStep keeps the program's user data (its root functions get it); dlm's callbacks find
    // the plugin by it.
    if (state_->registered && state_->key != user_data) {
      internal::UnregisterUserData(internal::PluginKind::kArkStep, state_->key, this);
      state_->registered = false;
    }
    if (internal::RegisterUserData(internal::PluginKind::kArkStep, user_data, this) != nullptr) {
      throw Error(ReturnCode::kIllInput,
                  std::string(who) +
                      ": user_data is the user data of an ARKStep memory attached to another "
                      "dlm memory; each attached memory needs its own user_data pointer");
    }
    state_->key = user_data;
    state_->registered = true;
    if (ARKStepReInit(arkode_mem, &ArkStepPlugin::Rhs, nullptr, t0, y0) != ARK_SUCCESS ||
        ARKStepSetUserData(arkode_mem, user_data) != ARK_SUCCESS ||
        ARKStepSetPostprocessStepFn(arkode_mem, &ArkStepPlugin::PostprocessStep) != ARK_SUCCESS) {
      throw Error(ReturnCode::kIntegratorFailure,
                  std::string(who) + ": ARKStep refused the set-up");
    }
    state_->arkode_mem = arkode_mem;
    state_->user_postprocess = user_postprocess;
    state_->fixed_h = h;
    const int n = state_->link.rhs().state_size();
    state_->cached_y = Vector::Zero(n);
    state_->cached_f = Vector::Zero(n);
    state_->cached = state_->after_step = false;
    state_->reused = 0;
    StepHook& hook = state_->link.hook();
    hook.set_allow_retry(h == 0.0);
    hook.Start(t0, N_VGetArrayPointer(y0), h > 0.0 ? h : 1.0);
    if (h == 0.0) state_->link.rhs().SuspendCompensation();
  } catch (const Error& e) {
    return state_->link.Fail(e);
  }
  return 0;
}

int ArkStepPlugin::Detach(double t, N_Vector y) {
  state_->link.ClearErrors();
  try {
    state_->link.RequireDetachable("ArkStepPlugin::Detach", state_->arkode_mem);
  } catch (const Error& e) {
    return state_->link.Fail(e);
  }
  if (ARKStepReInit(state_->arkode_mem, state_->link.user_rhs(), nullptr, t, y) != ARK_SUCCESS ||
      ARKStepSetUserData(state_->arkode_mem, state_->link.user_data()) != ARK_SUCCESS ||
      ARKStepSetPostprocessStepFn(state_->arkode_mem, state_->user_postprocess) != ARK_SUCCESS) {
    return state_->link.Fail(Error(ReturnCode::kIntegratorFailure,
                            "ArkStepPlugin::Detach: ARKStep refused the re-initialisation"));
  }
  state_->arkode_mem = nullptr;
  internal::UnregisterUserData(internal::PluginKind::kArkStep, state_->key, this);
  state_->registered = false;
  return 0;
}

int ArkStepPlugin::Rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  ArkStepPlugin* plugin = FindArkStepPlugin("dlm's ARKStep right-hand side", user_data, t);
  if (plugin == nullptr) return -1;
  SteppedRhs& rhs = plugin->state_->link.rhs();
  double* state = N_VGetArrayPointer(y);
  double* state_dot = N_VGetArrayPointer(ydot);
  const long n = rhs.state_size();
  if (plugin->state_->fixed_h > 0.0) {
    const bool extra = plugin->state_->after_step;
    plugin->state_->after_step = false;
    if (!extra && plugin->state_->cached && t == plugin->state_->cached_t &&
        std::memcmp(state, plugin->state_->cached_y.data(), sizeof(double) * n) == 0) {
      // Stage 0 with the inputs of the extra call: same step start, same h, same result.
      plugin->state_->cached = false;
      std::memcpy(state_dot, plugin->state_->cached_f.data(), sizeof(double) * n);
      ++plugin->state_->reused;
      if (plugin->state_->observer != nullptr) {
        plugin->state_->observer->OnStage(t, state, state_dot, rhs.step_start());
      }
      return 0;
    }
    plugin->state_->cached = false;
    const int flag = StepHook::Rhs(t, y, ydot, &plugin->state_->link.hook());
    if (extra && flag == 0) {
      std::memcpy(plugin->state_->cached_y.data(), state, sizeof(double) * n);
      std::memcpy(plugin->state_->cached_f.data(), state_dot, sizeof(double) * n);
      plugin->state_->cached_t = t;
      plugin->state_->cached = true;
    }
    return flag;
  }
  double h = 0.0;
  ARKStepGetCurrentStep(plugin->state_->arkode_mem, &h);
  if (h > 0.0) {
    rhs.SetStepSize(h);  // the attempt's h, stage 0 included (ARKStep 6.4.1)
  } else {
    rhs.SuspendCompensation();  // the first call and the initial step estimate
  }
  return StepHook::Rhs(t, y, ydot, &plugin->state_->link.hook());
}

int ArkStepPlugin::PostprocessStep(double t, N_Vector y, void* user_data) {
  ArkStepPlugin* plugin = FindArkStepPlugin("dlm's ARKStep post-process function", user_data, t);
  if (plugin == nullptr) return -1;
  const int flag = StepHook::PostprocessStep(t, y, &plugin->state_->link.hook());
  plugin->state_->after_step = true;
  if (flag != 0 || plugin->state_->user_postprocess == nullptr) return flag;
  return plugin->state_->user_postprocess(t, y, plugin->state_->link.user_data());
}

}  // namespace dlm

namespace dlm::internal {
PluginLink& PluginAccess::Link(ArkStepPlugin& plugin) { return plugin.state_->link; }
void PluginAccess::SetObserver(ArkStepPlugin& plugin, StageObserver* observer) {
  plugin.state_->observer = observer;
  plugin.state_->link.hook().set_observer(observer);
}
}  // namespace dlm::internal
