// The ERKStep plugin: the user's free-motion RHS wrapped with the discrete multiplier.
#include "dlm/erk_plugin.h"

#include <nvector/nvector_serial.h>

#include <sstream>

namespace dlm {

ErkPlugin::ErkPlugin(const MechanicalSystem& constraints, const MultiplierOptions& options)
    : rhs_(constraints, options) {}

int ErkPlugin::Attach(void* arkode_mem, ARKRhsFn user_rhs, void* user_data,
                      ARKPostProcessFn user_postprocess, double t0, N_Vector y0, double h) {
  error_.Clear();
  auto fail = [&](ReturnCode code, const std::string& message) {
    error_.Set(code, message.c_str());
    return static_cast<int>(code);
  };
  if (arkode_mem == nullptr || y0 == nullptr) {
    return fail(ReturnCode::kIllInput, "ErkPlugin::Attach: arkode_mem and y0 must be set");
  }
  if (N_VGetLength(y0) != rhs_.state_size()) {
    std::ostringstream os;
    os << "ErkPlugin::Attach: the state vector has " << N_VGetLength(y0)
       << " components, the constraints model expects " << rhs_.state_size() << " (x then y)";
    return fail(ReturnCode::kIllInput, os.str());
  }
  if (!(h >= 0.0)) return fail(ReturnCode::kIllInput, "ErkPlugin::Attach: h must be >= 0");
  arkode_mem_ = arkode_mem;
  user_rhs_ = user_rhs;
  user_data_ = user_data;
  user_postprocess_ = user_postprocess;
  fixed_h_ = h;
  last_h_ = h;
  if (user_rhs != nullptr) {
    rhs_.set_free_motion([this](double t, const double*, double*) {
      return user_rhs_(t, y_, ydot_, user_data_);
    });
  } else {
    rhs_.set_free_motion(nullptr);  // the model's Forces and Mass give the free motion
  }
  if (ERKStepReInit(arkode_mem, &ErkPlugin::Rhs, t0, y0) != ARK_SUCCESS ||
      ERKStepSetUserData(arkode_mem, this) != ARK_SUCCESS ||
      ERKStepSetPostprocessStepFn(arkode_mem, &ErkPlugin::PostprocessStep) != ARK_SUCCESS) {
    return fail(ReturnCode::kIntegratorFailure, "ErkPlugin::Attach: ERKStep refused the set-up");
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
  const int flag = GuardCallback(&error_, [&] {
    if (h > 0.0) {
      rhs_.BeginStep(t0, N_VGetArrayPointer(y0), h);
    } else {
      rhs_.BeginStep(t0, N_VGetArrayPointer(y0), 1.0);
      rhs_.SuspendCompensation();  // no step size exists before the first step
    }
  });
  return flag == 0 ? 0 : static_cast<int>(error_.code());
}

int ErkPlugin::Rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* plugin = static_cast<ErkPlugin*>(user_data);
  return GuardCallback(&plugin->error_, [&] {
    if (plugin->fixed_h_ == 0.0) {
      double h = 0.0;
      ERKStepGetCurrentStep(plugin->arkode_mem_, &h);
      if (t == plugin->rhs_.step_start().t) {
        // Stage 0: evaluated before its step size exists.
        if (plugin->last_h_ > 0.0) {
          plugin->rhs_.SetStepSize(plugin->last_h_);
        } else {
          plugin->rhs_.SuspendCompensation();
        }
      } else if (h > 0.0) {
        plugin->rhs_.SetStepSize(h);
      } else {
        plugin->rhs_.SuspendCompensation();  // an auxiliary call (initial step estimate)
      }
    }
    plugin->y_ = y;
    plugin->ydot_ = ydot;
    plugin->rhs_.Evaluate(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  });
}

int ErkPlugin::PostprocessStep(double t, N_Vector y, void* user_data) {
  auto* plugin = static_cast<ErkPlugin*>(user_data);
  const int flag = GuardCallback(&plugin->error_, [&] {
    double h = plugin->fixed_h_;
    if (h == 0.0) {
      // In the post-process function the current step is the one just taken (the next size is
      // chosen after it); ERKStepGetLastStep is not yet updated there.
      ERKStepGetCurrentStep(plugin->arkode_mem_, &h);
      plugin->last_h_ = h;
    }
    plugin->rhs_.BeginStep(t, N_VGetArrayPointer(y), h);
  });
  if (flag != 0 || plugin->user_postprocess_ == nullptr) return flag;
  return plugin->user_postprocess_(t, y, plugin->user_data_);
}

}  // namespace dlm
