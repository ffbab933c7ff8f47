// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// What the plugins (ErkPlugin, ArkStepPlugin, CvodePlugin) share: the model's stepping RHS made
/// by MakeConstrainedRhs (so a sparse model gets the sparse back ends exactly as `dlm run`), the
/// StepHook that serves it, the program's own RHS for the unconstrained motion as the RHS's
/// free-motion function, and the failures of the last attachment or run.
///
/// The program's RHS f(t, y, ydot, user_data) takes N_Vectors; the stepping RHS hands the free
/// motion plain arrays. The link therefore keeps two empty clones of the program's state vector
/// (same ops, no data of their own) and points them at those arrays for each call: nothing is
/// allocated per evaluation, and f sees vectors of the program's own kind.
#ifndef DLM_PLUGIN_LINK_H_
#define DLM_PLUGIN_LINK_H_

#include <sundials/sundials_nvector.h>

#include <memory>
#include <string>

#include "dlm/internal/callback_guard.h"
#include "dlm/mechanical_system.h"
#include "dlm/multiplier_options.h"
#include "dlm/internal/step_hook.h"
#include "dlm/stepped_rhs.h"
#include "dlm/internal/sundials_handles.h"

namespace dlm {

/// A program's RHS for the unconstrained motion: the type of ARKRhsFn and CVRhsFn.
using UserRhsFn = int (*)(double t, N_Vector y, N_Vector ydot, void* user_data);

/// The shared part of a plugin (see the top of this file).
class PluginLink {
 public:
  /// The stepping RHS of `model` (which must outlive the link) with `options`. Throws
  /// Error(kIllInput) for invalid options or a back end the model cannot use.
  PluginLink(const MechanicalSystem& model, const MultiplierOptions& options);
  PluginLink(const PluginLink&) = delete;
  PluginLink& operator=(const PluginLink&) = delete;

  /// Checks the program's state vector y0 (serial data of state_size() entries, finite) and
  /// takes the program's RHS f with its user_data as the free motion (f = nullptr: the model's
  /// Forces and Mass give it). `who` names the caller in messages. Throws Error(kIllInput).
  void Connect(const char* who, UserRhsFn f, void* user_data, N_Vector y0);
  /// Connect for a one-step integrator (ERKStep, ARKStep): also checks that `integrator_mem` is
  /// set and that h (> 0 fixed steps, 0 adaptive) is finite and not negative.
  void ConnectStepper(const char* who, const void* integrator_mem, UserRhsFn f, void* user_data,
                      N_Vector y0, double h);
  /// Throws Error(kIllInput) "who: …" unless a memory is attached (`integrator_mem` set) and
  /// the program gave an RHS to restore.
  void RequireDetachable(const char* who, const void* integrator_mem) const;

  /// The stepping RHS.
  SteppedRhs& rhs() { return *rhs_; }
  /// The stepping RHS (read only).
  const SteppedRhs& rhs() const { return *rhs_; }
  /// The StepHook serving rhs() (ERKStep and ARKStep callbacks).
  StepHook& hook() { return hook_; }
  /// The program's RHS given to Connect (may be null) and its user data.
  UserRhsFn user_rhs() const { return user_rhs_; }
  /// The user data of the program's RHS.
  void* user_data() const { return user_data_; }

  /// The plugin's own failures (attachment, call classification); the hook keeps those of the
  /// evaluations.
  CallbackError& error() { return error_; }
  /// Clears both records (a new attachment).
  void ClearErrors();
  /// The first failure of the last attachment or run: the plugin's own, else the hook's.
  const CallbackError& last_error() const { return error_.failed() ? error_ : hook_.error(); }
  /// Records `e` as the plugin's failure and returns its code as SUNDIALS' int.
  int Fail(const Error& e);

 private:
  std::unique_ptr<SteppedRhs> rhs_;
  StepHook hook_;
  UserRhsFn user_rhs_ = nullptr;
  void* user_data_ = nullptr;
  internal::NVectorHandle y_view_;     ///< empty clone of the program's y, pointed at each state
  internal::NVectorHandle ydot_view_;  ///< empty clone, pointed at each state_dot
  CallbackError error_;
};

/// Throws Error(kIllInput) "who: what" when `mem` is null.
void RequireMemory(const void* mem, const char* who, const char* what);

}  // namespace dlm

#endif  // DLM_PLUGIN_LINK_H_
