// SPDX-License-Identifier: BSD-3-Clause
// SUNDIALS flag names and messages.
#include "dlm/internal/sundials_flags.h"

#include <cstdlib>
#include <sstream>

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

}  // namespace internal
}  // namespace dlm
