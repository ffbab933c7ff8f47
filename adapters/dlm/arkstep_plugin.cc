// SPDX-License-Identifier: BSD-3-Clause
// The ARKStep plugin (explicit mode): StepHook's callbacks with h from ARKStepGetCurrentStep,
// and the interpolant's extra call reused as the next stage 0 in fixed-step runs.
#include "dlm/arkstep_plugin.h"

#include <arkode/arkode_arkstep.h>
#include <nvector/nvector_serial.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>

namespace dlm {

ArkStepPlugin::ArkStepPlugin(const MechanicalSystem& model, const MultiplierOptions& options)
    : link_(model, options) {}

void ArkStepPlugin::set_observer(StageObserver* observer) {
  observer_ = observer;
  link_.hook().set_observer(observer);
}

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
  link_.ClearErrors();
  const char* who = "ArkStepPlugin::Attach";
  try {
    RequireMemory(arkode_mem, who, "arkode_mem");
    RequireExplicit(arkode_mem);
    link_.ConnectStepper(who, arkode_mem, fe, user_data, y0, h);
    if (ARKStepReInit(arkode_mem, &ArkStepPlugin::Rhs, nullptr, t0, y0) != ARK_SUCCESS ||
        ARKStepSetUserData(arkode_mem, this) != ARK_SUCCESS ||
        ARKStepSetPostprocessStepFn(arkode_mem, &ArkStepPlugin::PostprocessStep) != ARK_SUCCESS) {
      throw Error(ReturnCode::kIntegratorFailure,
                  std::string(who) + ": ARKStep refused the set-up");
    }
    arkode_mem_ = arkode_mem;
    user_postprocess_ = user_postprocess;
    fixed_h_ = h;
    const int n = link_.rhs().state_size();
    cached_y_ = Vector::Zero(n);
    cached_f_ = Vector::Zero(n);
    cached_ = after_step_ = false;
    reused_ = 0;
    StepHook& hook = link_.hook();
    hook.set_allow_retry(h == 0.0);
    hook.Start(t0, N_VGetArrayPointer(y0), h > 0.0 ? h : 1.0);
    if (h == 0.0) link_.rhs().SuspendCompensation();
  } catch (const Error& e) {
    return link_.Fail(e);
  }
  return 0;
}

int ArkStepPlugin::Detach(double t, N_Vector y) {
  link_.ClearErrors();
  try {
    link_.RequireDetachable("ArkStepPlugin::Detach", arkode_mem_);
  } catch (const Error& e) {
    return link_.Fail(e);
  }
  if (ARKStepReInit(arkode_mem_, link_.user_rhs(), nullptr, t, y) != ARK_SUCCESS ||
      ARKStepSetUserData(arkode_mem_, link_.user_data()) != ARK_SUCCESS ||
      ARKStepSetPostprocessStepFn(arkode_mem_, user_postprocess_) != ARK_SUCCESS) {
    return link_.Fail(Error(ReturnCode::kIntegratorFailure,
                            "ArkStepPlugin::Detach: ARKStep refused the re-initialisation"));
  }
  arkode_mem_ = nullptr;
  return 0;
}

int ArkStepPlugin::Rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* plugin = static_cast<ArkStepPlugin*>(user_data);
  SteppedRhs& rhs = plugin->link_.rhs();
  double* state = N_VGetArrayPointer(y);
  double* state_dot = N_VGetArrayPointer(ydot);
  const long n = rhs.state_size();
  if (plugin->fixed_h_ > 0.0) {
    const bool extra = plugin->after_step_;
    plugin->after_step_ = false;
    if (!extra && plugin->cached_ && t == plugin->cached_t_ &&
        std::memcmp(state, plugin->cached_y_.data(), sizeof(double) * n) == 0) {
      // Stage 0 with the inputs of the extra call: same step start, same h, same result.
      plugin->cached_ = false;
      std::memcpy(state_dot, plugin->cached_f_.data(), sizeof(double) * n);
      ++plugin->reused_;
      if (plugin->observer_ != nullptr) {
        plugin->observer_->OnStage(t, state, state_dot, rhs.step_start());
      }
      return 0;
    }
    plugin->cached_ = false;
    const int flag = StepHook::Rhs(t, y, ydot, &plugin->link_.hook());
    if (extra && flag == 0) {
      std::memcpy(plugin->cached_y_.data(), state, sizeof(double) * n);
      std::memcpy(plugin->cached_f_.data(), state_dot, sizeof(double) * n);
      plugin->cached_t_ = t;
      plugin->cached_ = true;
    }
    return flag;
  }
  double h = 0.0;
  ARKStepGetCurrentStep(plugin->arkode_mem_, &h);
  if (h > 0.0) {
    rhs.SetStepSize(h);  // the attempt's h, stage 0 included (ARKStep 6.4.1)
  } else {
    rhs.SuspendCompensation();  // the first call and the initial step estimate
  }
  return StepHook::Rhs(t, y, ydot, &plugin->link_.hook());
}

int ArkStepPlugin::PostprocessStep(double t, N_Vector y, void* user_data) {
  auto* plugin = static_cast<ArkStepPlugin*>(user_data);
  const int flag = StepHook::PostprocessStep(t, y, &plugin->link_.hook());
  plugin->after_step_ = true;
  if (flag != 0 || plugin->user_postprocess_ == nullptr) return flag;
  return plugin->user_postprocess_(t, y, plugin->link_.user_data());
}

}  // namespace dlm
