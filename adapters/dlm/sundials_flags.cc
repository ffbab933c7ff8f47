// SPDX-License-Identifier: BSD-3-Clause
// SUNDIALS flag names and messages.
#include "dlm/internal/sundials_flags.h"

#include <cstdlib>
#include <sstream>

#include "dlm/internal/callback_guard.h"
#include "dlm/error.h"

namespace dlm {
namespace internal {

std::string FlagName(FlagNameFn get_name, int flag) {
  char* name = get_name(flag);
  if (name == nullptr) return "flag " + std::to_string(flag);
  std::string result(name);
  std::free(name);
  return result;
}

void CheckFlag(int flag, const char* call, FlagNameFn get_name) {
  if (flag < 0) {
    std::ostringstream os;
    os << call << " failed: " << FlagName(get_name, flag);
    throw Error(ReturnCode::kInternal, os.str());
  }
}

void KeepSundialsMessage(int error_code, const char*, const char* function, char* msg,
                         void* eh_data) {
  constexpr int kWarning = 99;  // ARK_WARNING, CV_WARNING, IDA_WARNING
  if (error_code == kWarning) return;
  CallbackError ignored;
  GuardCallback(&ignored,
                [&] { *static_cast<std::string*>(eh_data) = std::string(function) + ": " + msg; });
}

}  // namespace internal
}  // namespace dlm
