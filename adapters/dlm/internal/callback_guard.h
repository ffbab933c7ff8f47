// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The one place where C++ failures meet SUNDIALS' C callback convention. Every callback dlm
/// hands to SUNDIALS runs its body through GuardCallback: no exception crosses into C, the
/// failure becomes 0 (ok), > 0 (recoverable: the integrator may retry with a smaller step) or
/// < 0 (fatal), and its message is kept for the driver to report.
#ifndef DLM_CALLBACK_GUARD_H_
#define DLM_CALLBACK_GUARD_H_

#include <exception>
#include <string>

#include "dlm/error.h"

namespace dlm {

/// The first failure seen in a callback since the last Clear() (a fatal one replaces a
/// recoverable one).
class CallbackError {
 public:
  /// True when a failure was recorded since the last Clear().
  bool failed() const { return code_ != ReturnCode::kSuccess; }
  /// The recorded failure's return code (kSuccess when none).
  ReturnCode code() const { return code_; }
  /// The recorded failure's message (empty when none).
  const std::string& message() const { return message_; }
  /// Records a failure unless one is recorded already (a fatal one replaces a recoverable one);
  /// never throws (without memory, keeps the code).
  void Set(ReturnCode code, const char* message);
  /// Forgets the recorded failure.
  void Clear() {
    code_ = ReturnCode::kSuccess;
    message_.clear();
  }

 private:
  ReturnCode code_ = ReturnCode::kSuccess;
  std::string message_;
};

/// SUNDIALS' integer for a dlm code: kSuccess → 0; kRecoverable and kNonFinite → 1 (the step
/// may be retried smaller); everything else → −1.
int ToSundialsReturn(ReturnCode code);

/// Runs body(); returns 0, or the SUNDIALS code of the failure that it threw, recorded in *error.
template <typename Body>
int GuardCallback(CallbackError* error, Body&& body) noexcept {
  try {
    body();
    return 0;
  } catch (const Error& e) {
    error->Set(e.code(), e.what());
    return ToSundialsReturn(e.code());
  } catch (const std::exception& e) {
    error->Set(ReturnCode::kCallbackFailed, e.what());
    return ToSundialsReturn(ReturnCode::kCallbackFailed);
  } catch (...) {
    error->Set(ReturnCode::kCallbackFailed, "a callback threw an exception of unknown type");
    return ToSundialsReturn(ReturnCode::kCallbackFailed);
  }
}

}  // namespace dlm

#endif  // DLM_CALLBACK_GUARD_H_
