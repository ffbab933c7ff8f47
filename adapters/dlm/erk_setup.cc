// SPDX-License-Identifier: BSD-3-Clause
// Creation of the ERKStep memory shared by the ERK drivers.
#include "dlm/internal/erk_setup.h"

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include "dlm/internal/butcher_tables.h"
#include "dlm/error.h"
#include "dlm/internal/serial_vector_ops.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/internal/sundials_flags.h"

namespace dlm {
namespace internal {

std::string ArkFlagName(int flag) { return FlagName(&sun::erk::GetReturnFlagName, flag); }

void ReportFailedStep(const std::string& what, const CallbackError& error, int flag,
                      RunSummary* summary) {
  summary->status = error.failed() ? error.code() : ReturnCode::kIntegratorFailure;
  summary->message =
      what + " failed: " +
      (error.failed() ? error.message() : "ERKStepEvolve returned " + ArkFlagName(flag));
}

void CheckArk(int flag, const char* call) {
  if (flag != ARK_SUCCESS) {
    std::ostringstream os;
    os << call << " failed: " << ArkFlagName(flag);
    throw Error(ReturnCode::kInternal, os.str());
  }
}

ErkStepMemory CreateFixedStepErk(const std::string& method, ARKRhsFn rhs,
                                 ARKPostProcessFn postprocess, void* user_data, double t0,
                                 ConstVectorRef state0, double h) {
  ErkStepMemory erk;
  erk.table = MakeButcherTable(method);
  erk.ctx = MakeContext();
  erk.y.reset(N_VNew_Serial(state0.size(), erk.ctx.get()));
  if (!erk.y) throw Error(ReturnCode::kInternal, "N_VNew_Serial failed");
  std::copy(state0.data(), state0.data() + state0.size(), N_VGetArrayPointer(erk.y.get()));
  UseEigenSerialOps(erk.y.get());  // before ERKStepCreate: its work vectors are clones of y

  erk.mem.reset(ERKStepCreate(rhs, t0, erk.y.get(), erk.ctx.get()));
  if (!erk.mem) throw Error(ReturnCode::kInternal, "ERKStepCreate failed");
  erk.sundials_message = std::make_unique<std::string>();
  CheckArk(sun::KeepArkodeErrors(erk.ctx.get(), erk.mem.get(), erk.sundials_message.get()),
           "the error handler");
  CheckArk(ERKStepSetTable(erk.mem.get(), erk.table.get()), "ERKStepSetTable");
  CheckArk(sun::erk::SetUserData(erk.mem.get(), user_data), "ERKStepSetUserData");
  CheckArk(sun::erk::SetFixedStep(erk.mem.get(), h), "ERKStepSetFixedStep");
  CheckArk(sun::erk::SetPostprocessStepFn(erk.mem.get(), postprocess), "ERKStepSetPostprocessStepFn");
  erk.reuses_last_stage = sun::ReusesLastStage(erk.table.get());
  return erk;
}

void RestartStageZero(ErkStepMemory& erk, double t) {
  if (erk.reuses_last_stage) CheckArk(sun::erk::Reset(erk.mem.get(), t, erk.y.get()), "ERKStepReset");
}

}  // namespace internal
}  // namespace dlm
