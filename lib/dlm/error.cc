// SPDX-License-Identifier: BSD-3-Clause
// Names of the return codes.
#include "dlm/error.h"

namespace dlm {

const char* ToString(ReturnCode code) {
  switch (code) {
    case ReturnCode::kSuccess: return "success";
    case ReturnCode::kRecoverable: return "recoverable";
    case ReturnCode::kIllInput: return "ill-input";
    case ReturnCode::kSingularMatrix: return "singular-matrix";
    case ReturnCode::kNonFinite: return "non-finite";
    case ReturnCode::kCallbackFailed: return "callback-failed";
    case ReturnCode::kIntegratorFailure: return "integrator-failure";
    case ReturnCode::kUnstable: return "unstable";
    case ReturnCode::kInternal: return "internal";
  }
  return "unknown";
}

}  // namespace dlm
