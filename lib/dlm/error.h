// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// Error codes and the one exception type of dlm. Inside the library a failure is an Error
/// carrying a ReturnCode; at every C callback boundary into SUNDIALS it is turned into SUNDIALS'
/// integer convention (0 ok, > 0 recoverable, < 0 fatal) by one function, ToSundialsReturn, and
/// the message is kept for the caller to read.
/// \code
///   try {
///     auto rhs = dlm::MakeConstrainedRhs(model, options);
///   } catch (const dlm::Error& e) {  // e.what(): what went wrong and what to do
///     std::fprintf(stderr, "%s: %s\n", dlm::ToString(e.code()), e.what());
///   }
/// \endcode
// clang-format on
#ifndef DLM_ERROR_H_
#define DLM_ERROR_H_

#include <stdexcept>
#include <string>

#include "dlm/core_export.h"

namespace dlm {

/// Outcome codes, SUNDIALS style: 0 success, positive recoverable, negative fatal.
enum class ReturnCode : int {
  kSuccess = 0,
  /// The integrator may retry with a smaller step (e.g. a non-finite value in one stage).
  kRecoverable = 1,
  /// An argument or option is out of its domain; nothing was computed.
  kIllInput = -1,
  /// C Z Cᵀ (or the mass matrix) is singular or not positive definite at some time.
  kSingularMatrix = -2,
  /// A model callback produced NaN or Inf.
  kNonFinite = -3,
  /// A user callback threw or returned an error.
  kCallbackFailed = -4,
  /// The SUNDIALS integrator itself reported a failure.
  kIntegratorFailure = -5,
  /// The constraint violations grew beyond their limit: the step is too large for stability.
  kUnstable = -6,
  /// Anything else that should not happen.
  kInternal = -99,
};

/// "success", "ill-input", ... (stable names, used in CSV status columns).
DLM_CORE_EXPORT const char* ToString(ReturnCode code);

/// The exception thrown by dlm for every failure; what() is a full sentence for the user.
class DLM_CORE_EXPORT Error : public std::runtime_error {
 public:
  /// An error with its return code and a message that says what went wrong and what to do.
  Error(ReturnCode code, const std::string& message)
      : std::runtime_error(message), code_(code) {}
  /// The return code of the failure.
  ReturnCode code() const { return code_; }

 private:
  ReturnCode code_;
};

}  // namespace dlm

#endif  // DLM_ERROR_H_
