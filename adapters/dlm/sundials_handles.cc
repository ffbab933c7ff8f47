// SPDX-License-Identifier: BSD-3-Clause
// Creation of SUNDIALS handles.
#include "dlm/internal/sundials_handles.h"

#include "dlm/error.h"
#include "dlm/internal/sundials_compat.h"

namespace dlm {
namespace internal {

ContextHandle MakeContext() {
  SUNContext ctx = nullptr;
  if (sun::CreateContext(&ctx) != 0 || ctx == nullptr) {
    throw Error(ReturnCode::kInternal, "SUNContext_Create failed");
  }
  ContextHandle handle(ctx);
  if (sun::ConfigureOwnedContext(ctx) != 0) {
    throw Error(ReturnCode::kInternal, "SUNLogger_SetWarningFilename(stderr) failed");
  }
  return handle;
}

}  // namespace internal
}  // namespace dlm
