// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Internal header (not installed). Owning handles for the SUNDIALS objects dlm creates: a context, a serial N_Vector, an ERKStep
/// or CVODE memory (and, through MemoryHandle, any integrator memory freed by a `Free(void**)`
/// function such as IDAFree), a Butcher table, a matrix and a linear or nonlinear solver, each
/// freed by its SUNDIALS destructor. The one definition of these deleters in the project.
#ifndef DLM_SUNDIALS_HANDLES_H_
#define DLM_SUNDIALS_HANDLES_H_

#include <memory>

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>

#include "dlm/internal/butcher_tables.h"  // ButcherTableHandle (public: MakeButcherTable returns it)
#include "dlm/internal/sundials_compat.h"

namespace dlm {
namespace internal {

struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct NVectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
/// Frees an integrator memory with its package's `Free(void**)` (ERKStepFree, CVodeFree, …).
template <void (*Free)(void**)>
struct MemoryDeleter {
  void operator()(void* mem) const { Free(&mem); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix A) const { SUNMatDestroy(A); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver LS) const { SUNLinSolFree(LS); }
};
struct NonlinearSolverDeleter {
  void operator()(SUNNonlinearSolver nls) const { SUNNonlinSolFree(nls); }
};

using ContextHandle = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using NVectorHandle = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter>;
/// An integrator memory freed by `Free` (e.g. MemoryHandle<IDAFree> where IDA is linked).
template <void (*Free)(void**)>
using MemoryHandle = std::unique_ptr<void, MemoryDeleter<Free>>;
using ErkStepHandle = MemoryHandle<sun::erk::Free>;
using CvodeHandle = MemoryHandle<CVodeFree>;
using MatrixHandle = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverHandle =
    std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using NonlinearSolverHandle =
    std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinearSolverDeleter>;

/// A new SUNDIALS context owned by dlm, quiet on standard output (sun::ConfigureOwnedContext);
/// throws Error(kInternal) when SUNDIALS refuses.
ContextHandle MakeContext();

}  // namespace internal
}  // namespace dlm

#endif  // DLM_SUNDIALS_HANDLES_H_
