// SPDX-License-Identifier: BSD-3-Clause
// The part every plugin shares: RHS, hook, the program's RHS as free motion, failures.
#include "dlm/internal/plugin_link.h"

#include <cmath>
#include <sstream>

#include "dlm/constrained_rhs.h"
#include "dlm/error.h"

namespace dlm {

PluginLink::PluginLink(const MechanicalSystem& model, const MultiplierOptions& options)
    : rhs_(MakeConstrainedRhs(model, options)), hook_(rhs_.get()) {}

void RequireMemory(const void* mem, const char* who, const char* what) {
  if (mem == nullptr) {
    throw Error(ReturnCode::kIllInput, std::string(who) + ": " + what + " is NULL");
  }
}

void PluginLink::Connect(const char* who, UserRhsFn f, void* user_data, N_Vector y0) {
  RequireMemory(y0, who, "the state vector y0");
  const double* data = N_VGetArrayPointer(y0);
  const long length = static_cast<long>(N_VGetLength(y0));
  if (data == nullptr || length != rhs_->state_size()) {
    std::ostringstream os;
    os << who << ": the state vector has " << length << " components (or no data array), the "
       << "constraints model expects " << rhs_->state_size() << " (x then y) in a serial vector";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  for (long i = 0; i < length; ++i) {
    if (!std::isfinite(data[i])) {
      std::ostringstream os;
      os << who << ": component " << i << " of the start state y0 is " << data[i];
      throw Error(ReturnCode::kIllInput, os.str());
    }
  }
  user_rhs_ = f;
  user_data_ = user_data;
  if (f == nullptr) {
    // The model's Forces and Mass give the free motion; undo an earlier attachment's f.
    if (y_view_) rhs_->set_free_motion(nullptr);
    return;
  }
  if (!y_view_) {
    y_view_.reset(N_VCloneEmpty(y0));
    ydot_view_.reset(N_VCloneEmpty(y0));
    if (!y_view_ || !ydot_view_) {
      throw Error(ReturnCode::kInternal, std::string(who) + ": N_VCloneEmpty failed");
    }
  }
  rhs_->set_free_motion([this](double t, const double* state, double* state_dot) {
    N_VSetArrayPointer(const_cast<double*>(state), y_view_.get());
    N_VSetArrayPointer(state_dot, ydot_view_.get());
    return user_rhs_(t, y_view_.get(), ydot_view_.get(), user_data_);
  });
}

void PluginLink::ConnectStepper(const char* who, const void* integrator_mem, UserRhsFn f,
                                void* user_data, N_Vector y0, double h) {
  RequireMemory(integrator_mem, who, "arkode_mem");
  if (!(h >= 0.0) || !std::isfinite(h)) {
    std::ostringstream os;
    os << who << ": h = " << h << "; expected the fixed step size (> 0) or 0 for adaptive steps";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  Connect(who, f, user_data, y0);
}

void PluginLink::RequireDetachable(const char* who, const void* integrator_mem) const {
  if (integrator_mem == nullptr) {
    throw Error(ReturnCode::kIllInput, std::string(who) + ": nothing is attached");
  }
  if (user_rhs_ == nullptr) {
    throw Error(ReturnCode::kIllInput,
                std::string(who) + ": the program gave no RHS (f = NULL) to restore");
  }
}

void PluginLink::ClearErrors() { error_.Clear(); }

int PluginLink::Fail(const Error& e) {
  error_.Set(e.code(), e.what());
  return static_cast<int>(e.code());
}

}  // namespace dlm
