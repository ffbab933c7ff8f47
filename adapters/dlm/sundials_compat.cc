// SPDX-License-Identifier: BSD-3-Clause
// The version-dependent definitions of sundials_compat.h: error messages and the logger of the
// contexts dlm owns.
#include "dlm/internal/sundials_compat.h"

#include <cmath>
#include <cstdlib>

#include "dlm/internal/callback_guard.h"

namespace dlm::internal::sun {

bool ReusesLastStage(ARKodeButcherTable B) {
  if (!kLazyStageZero || B == nullptr) return false;
  // ARKodeButcherTable_IsStifflyAccurate (arkode_butcher.c of 7.1.1), written out: not every
  // supported version declares it.
  const int s = B->stages;
  for (int i = 0; i < s; ++i) {
    if (std::abs(B->b[i] - B->A[s - 1][i]) > 100 * SUN_UNIT_ROUNDOFF) return false;
  }
  return true;
}

#if SUNDIALS_VERSION_MAJOR >= 7

namespace {

// SUNErrHandlerFn: keeps "function: message" (SUNDIALS' text of the code when it gives none).
void KeepError(int, const char* function, const char*, const char* msg, SUNErrCode code, void* data,
               SUNContext) {
  CallbackError ignored;
  GuardCallback(&ignored, [&] {
    *static_cast<std::string*>(data) = std::string(function != nullptr ? function : "SUNDIALS") +
                                       ": " + (msg != nullptr ? msg : SUNGetErrMsg(code));
  });
}

}  // namespace

int ConfigureOwnedContext(SUNContext ctx) {
  if (std::getenv("SUNLOGGER_WARNING_FILENAME") != nullptr) return 0;
  SUNLogger logger = nullptr;
  if (SUNContext_GetLogger(ctx, &logger) != SUN_SUCCESS || logger == nullptr) return -1;
  return SUNLogger_SetWarningFilename(logger, "stderr") == SUN_SUCCESS ? 0 : -1;
}

int KeepContextErrors(SUNContext ctx, std::string* message) {
  if (SUNContext_ClearErrHandlers(ctx) != SUN_SUCCESS) return -1;
  return SUNContext_PushErrHandler(ctx, &KeepError, message) == SUN_SUCCESS ? 0 : -1;
}

int KeepArkodeErrors(SUNContext ctx, void*, std::string* message) {
  return KeepContextErrors(ctx, message);
}

int KeepCvodeErrors(SUNContext ctx, void*, std::string* message) {
  return KeepContextErrors(ctx, message);
}

#else  // SUNDIALS 6.4

int ConfigureOwnedContext(SUNContext) { return 0; }

void KeepMessage(int error_code, const char*, const char* function, char* msg, void* data) {
  constexpr int kWarning = 99;  // ARK_WARNING, CV_WARNING, IDA_WARNING
  if (error_code == kWarning) return;
  CallbackError ignored;
  GuardCallback(&ignored,
                [&] { *static_cast<std::string*>(data) = std::string(function) + ": " + msg; });
}

int KeepArkodeErrors(SUNContext, void* mem, std::string* message) {
  // ERKStep and ARKStep memories share ARKODE's common part, where the handler lives.
  return ERKStepSetErrHandlerFn(mem, &KeepMessage, message);
}

int KeepCvodeErrors(SUNContext, void* mem, std::string* message) {
  return CVodeSetErrHandlerFn(mem, &KeepMessage, message);
}

#endif

}  // namespace dlm::internal::sun
