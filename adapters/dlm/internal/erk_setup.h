// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The ERKStep set-up that dlm's ERK drivers share: a SUNDIALS context, the serial state vector
/// holding the start values, the method's Butcher table, and an ERKStep memory in fixed-step
/// mode whose RHS and post-process-step function both receive the driver's user data. Setting
/// the post-process-step function is not optional: in SUNDIALS 6.4.1 it is what makes stage 0
/// of every step a fresh evaluation at (t_n, y_n) (docs/sundials.md "Bug #311", step_hook.h).
#ifndef DLM_ERK_SETUP_H_
#define DLM_ERK_SETUP_H_

#include <arkode/arkode_erkstep.h>

#include <memory>
#include <string>

#include "dlm/internal/callback_guard.h"
#include "dlm/mechanical_system.h"
#include "dlm/run_summary.h"
#include "dlm/internal/sundials_handles.h"

namespace dlm {
namespace internal {

/// One ERKStep integrator and everything it uses. The members are destroyed in reverse order,
/// so the ERKStep memory goes before the vector and the context it refers to.
struct ErkStepMemory {
  ContextHandle ctx;
  NVectorHandle y;           ///< the state that ERKStepEvolve advances; the start values at first
  ButcherTableHandle table;  ///< the method's table (ERKStep works on its own copy)
  /// ERKStep's last error message, kept by sun::KeepArkodeErrors instead of printed on stderr (the
  /// drivers report failures in their run summary); on the heap so that moves keep its address.
  std::unique_ptr<std::string> sundials_message;
  ErkStepHandle mem;
  /// SUNDIALS 7 would take stage 0 of each step from the last stage of the one before (a
  /// stiffly accurate table, sun::ReusesLastStage), with that step's compensation terms: the
  /// drivers then RestartStageZero after each accepted step.
  bool reuses_last_stage = false;
};

/// Makes stage 0 of the next step a fresh evaluation at (t, erk.y) when erk.reuses_last_stage
/// (ERKStepReset/ARKodeReset, which keeps ERKStep's counters); nothing otherwise. Throws
/// Error(kInternal) when SUNDIALS refuses.
void RestartStageZero(ErkStepMemory& erk, double t);

/// ERKStep for the method `method` (a name of MethodNames()) from (t0, state0) in fixed-step mode
/// with step size h > 0, with `rhs` as the RHS function, `postprocess` as the post-process-step
/// function and `user_data` passed to both. Throws Error(kIllInput) for an unknown method and
/// Error(kInternal) when SUNDIALS refuses a call.
ErkStepMemory CreateFixedStepErk(const std::string& method, ARKRhsFn rhs,
                                 ARKPostProcessFn postprocess, void* user_data, double t0,
                                 ConstVectorRef state0, double h);

/// ARKODE's name of the return flag `flag`, e.g. "ARK_ERR_FAILURE".
std::string ArkFlagName(int flag);

/// Throws Error(kInternal) naming the SUNDIALS call `call` and the flag when flag != ARK_SUCCESS.
void CheckArk(int flag, const char* call);

/// Records in *summary that ERKStepEvolve returned `flag` < 0 on the step `what` (e.g. "step 3
/// from t = 0.02"): status and message of the callback's `error` when it failed, otherwise
/// kIntegratorFailure and ARKODE's name of the flag; the message reads "<what> failed: <why>".
void ReportFailedStep(const std::string& what, const CallbackError& error, int flag,
                      RunSummary* summary);

}  // namespace internal
}  // namespace dlm

#endif  // DLM_ERK_SETUP_H_
