// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Return flags and error messages of the SUNDIALS packages, one implementation for all of them:
/// each package's XGetReturnFlagName returns a malloc'ed string the caller must free, set-up
/// calls are checked the same way. (The error handlers that keep a package's last message are
/// version-dependent: sundials_compat.h.)
#ifndef DLM_SUNDIALS_FLAGS_H_
#define DLM_SUNDIALS_FLAGS_H_

#include <string>

namespace dlm {
namespace internal {

/// A package's flag-name function: ERKStepGetReturnFlagName, CVodeGetReturnFlagName, …
using FlagNameFn = char* (*)(long int flag);

/// The name of `flag` ("CV_CONV_FAILURE", …), or "flag N" when the package has none.
std::string FlagName(FlagNameFn get_name, int flag);
/// Throws Error(kInternal) "CALL failed: NAME" when flag < 0.
void CheckFlag(int flag, const char* call, FlagNameFn get_name);

}  // namespace internal
}  // namespace dlm

#endif  // DLM_SUNDIALS_FLAGS_H_
