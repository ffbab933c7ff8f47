// SPDX-License-Identifier: BSD-3-Clause
// Creation of SUNDIALS handles.
#include "dlm/internal/sundials_handles.h"

#include "dlm/error.h"

namespace dlm {
namespace internal {

ContextHandle MakeContext() {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0 || ctx == nullptr) {
    throw Error(ReturnCode::kInternal, "SUNContext_Create failed");
  }
  return ContextHandle(ctx);
}

}  // namespace internal
}  // namespace dlm
