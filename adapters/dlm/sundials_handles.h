/// \file
/// Owning handles for the SUNDIALS objects dlm creates: a context, a serial N_Vector, an ERKStep
/// memory and a Butcher table, each freed by its SUNDIALS destructor.
#ifndef DLM_SUNDIALS_HANDLES_H_
#define DLM_SUNDIALS_HANDLES_H_

#include <memory>

#include <arkode/arkode_butcher.h>
#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

namespace dlm {
namespace internal {

struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct NVectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct ErkStepDeleter {
  void operator()(void* mem) const { ERKStepFree(&mem); }
};
struct ButcherTableDeleter {
  void operator()(ARKodeButcherTable table) const { ARKodeButcherTable_Free(table); }
};

using ContextHandle = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using NVectorHandle = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter>;
using ErkStepHandle = std::unique_ptr<void, ErkStepDeleter>;
using ButcherTableHandle =
    std::unique_ptr<std::remove_pointer_t<ARKodeButcherTable>, ButcherTableDeleter>;

/// A new SUNDIALS context; throws Error(kInternal) when SUNDIALS refuses.
ContextHandle MakeContext();

}  // namespace internal
}  // namespace dlm

#endif  // DLM_SUNDIALS_HANDLES_H_
