// SPDX-License-Identifier: BSD-3-Clause
// Mapping of dlm failures to SUNDIALS return values.
#include "dlm/internal/callback_guard.h"

namespace dlm {

void CallbackError::Set(ReturnCode code, const char* message) {
  // The first failure is the cause; later ones (stages evaluated at a state that the first
  // one already made NaN) only repeat it. A fatal failure still replaces a recoverable one,
  // which the integrator may have passed long ago.
  if (failed() && (ToSundialsReturn(code_) < 0 || ToSundialsReturn(code) > 0)) return;
  try {
    code_ = code;
    message_ = message;
  } catch (...) {
    // Out of memory while recording a failure: keep the code, lose the text.
  }
}

int ToSundialsReturn(ReturnCode code) {
  switch (code) {
    case ReturnCode::kSuccess: return 0;
    case ReturnCode::kRecoverable:
    case ReturnCode::kNonFinite: return 1;
    default: return -1;
  }
}

}  // namespace dlm
