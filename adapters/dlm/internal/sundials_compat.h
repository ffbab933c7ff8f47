// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Internal header (not installed). Every difference between the SUNDIALS versions dlm builds
/// against — 6.4 and 7.1 or later — in one place: the rest of the tree calls these functions and
/// never tests SUNDIALS_VERSION_MAJOR (the public C examples test it themselves, docs/sundials.md
/// "SUNDIALS 7.1.1"). A newer 7.x builds unchanged where its API is 7.1's. The types need nothing:
/// `sunrealtype`, `sunbooleantype` and `sunindextype` exist on both (7.0 removed `realtype` and
/// `booleantype`), and the tree uses those names only.
///
///     sun::erk::SetFixedStep(mem, h);   // ERKStepSetFixedStep on 6.4, ARKodeSetFixedStep on 7.x
///     sun::ark::Evolve(mem, tout, y, &t, ARK_ONE_STEP);   // ARKStepEvolve / ARKodeEvolve
///
/// The ERKStep- and ARKStep-only functions (ERKStepCreate, ERKStepSetTable, ERKStepReInit,
/// ARKStepCreate, ARKStepReInit, ARKStepSetTables, …) are the same on both and called directly.
#ifndef DLM_SUNDIALS_COMPAT_H_
#define DLM_SUNDIALS_COMPAT_H_

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>

#if __has_include(<ida/ida.h>)
#include <ida/ida.h>
#endif

#include <cstdio>
#include <string>

#if SUNDIALS_VERSION_MAJOR < 6 || (SUNDIALS_VERSION_MAJOR == 6 && SUNDIALS_VERSION_MINOR < 4)
#error "dlm needs SUNDIALS 6.4 or later"
#endif
#if SUNDIALS_VERSION_MAJOR == 7 && SUNDIALS_VERSION_MINOR == 0
#error "dlm builds against SUNDIALS 6.4 or 7.1 and later: 7.0 lacks the shared ARKode* functions"
#endif

/// True when the SUNDIALS compiled against is major.minor or later (7.2: ARKodeGetNumRhsEvals).
#define DLM_SUN_AT_LEAST(major, minor) \
  (SUNDIALS_VERSION_MAJOR > (major) || \
   (SUNDIALS_VERSION_MAJOR == (major) && SUNDIALS_VERSION_MINOR >= (minor)))

namespace dlm::internal::sun {

/// The SUNDIALS major version compiled against (6 or 7). For tests that state a per-version fact.
inline constexpr int kMajorVersion = SUNDIALS_VERSION_MAJOR;

// ---- Contexts ----------------------------------------------------------------------------------

/// SUNContext_Create without a communicator: NULL on 6.4, SUN_COMM_NULL on 7.x (where SUNComm is
/// an integer without MPI and MPI_Comm with it: nothing else is assumed about it).
inline int CreateContext(SUNContext* ctx) {
#if SUNDIALS_VERSION_MAJOR >= 7
  return SUNContext_Create(SUN_COMM_NULL, ctx);
#else
  return SUNContext_Create(nullptr, ctx);
#endif
}

/// Makes a context that dlm created and owns quiet on standard output: SUNDIALS 7 writes its
/// warnings through the context's SUNLogger to stdout by default (that would corrupt
/// `dlm run --csv -`); they go to stderr instead unless SUNLOGGER_WARNING_FILENAME names a file.
/// 6.4 has no logger (its warnings reach the error handlers). Never call it on a user's context.
int ConfigureOwnedContext(SUNContext ctx);

// ---- Error messages ----------------------------------------------------------------------------
// dlm keeps SUNDIALS' last error message ("function: message") of the integrators it creates in
// a std::string for its run summaries, instead of letting SUNDIALS print it. On 6.4 that is each
// package's XSetErrHandlerFn on the memory; on 7.x the handlers belong to the SUNContext
// (SUNContext_PushErrHandler after clearing SUNDIALS' printing one): only on contexts dlm owns —
// the plugins run on the user's context and leave its handlers alone. Warnings are not kept.

/// For an ERKStep or ARKStep memory `mem` created on the dlm-owned context `ctx`.
int KeepArkodeErrors(SUNContext ctx, void* mem, std::string* message);
/// For a CVODE memory `mem` created on the dlm-owned context `ctx`.
int KeepCvodeErrors(SUNContext ctx, void* mem, std::string* message);
/// For an IDA memory `mem` created on the dlm-owned context `ctx` (defined below, inline: IDA is
/// linked by the comparisons only).

// ---- When ARKODE evaluates stage 0 (docs/sundials.md "SUNDIALS 7.1.1") ------------------------

/// True on 7.x: ARKODE evaluates stage 0, f(t_n, y_n), lazily when a step begins — inside the
/// evolve call that takes the step, after the previous step's post-process function and after the
/// program set the step size — and once per step: the retries of a rejected attempt reuse it.
/// 6.4: ERKStep evaluates it at the end of the previous step, ARKStep in every attempt.
inline constexpr bool kLazyStageZero = SUNDIALS_VERSION_MAJOR >= 7;

/// True on 6.4: ARKStep with its default Hermite interpolant calls f once more after each step's
/// post-process function, at (t_{n+1}, y_{n+1}), for the interpolant. 7.x: no such call (the
/// interpolant uses stage 0 of the next step when it is evaluated at all).
inline constexpr bool kArkStepCallsAfterStep = SUNDIALS_VERSION_MAJOR < 7;

/// Whether ERKStep (or explicit ARKStep) copies the last stage of a step into stage 0 of the next
/// for the table B: on 7.x for "stiffly accurate" tables (b = the last row of A, ARKODE's own test
/// with 100 u of tolerance: Bogacki–Shampine, Dormand–Prince, …) even when a post-process-step
/// function is set; never on 6.4 once a post-process-step function is set (dlm always sets one).
bool ReusesLastStage(ARKodeButcherTable B);

// ---- ARKODE's shared functions -----------------------------------------------------------------
// 7.1 moved the functions that every ARKODE stepper shares to ARKode* and deprecated the
// ERKStep*/ARKStep* forms (map taken from the 7.1.1 headers' declarations: the deprecation
// messages there are garbled, e.g. "use ERKStepSetFiARKode instead"). One set per family.
#if SUNDIALS_VERSION_MAJOR >= 7
#define DLM_SUN_SHARED(family, name) ARKode##name
#else
#define DLM_SUN_SHARED(family, name) family##name
#endif

/// The ERKStep family (a memory from ERKStepCreate).
namespace erk {
inline void Free(void** mem) { DLM_SUN_SHARED(ERKStep, Free)(mem); }
inline int Evolve(void* mem, sunrealtype tout, N_Vector y, sunrealtype* t, int task) {
  return DLM_SUN_SHARED(ERKStep, Evolve)(mem, tout, y, t, task);
}
inline int Reset(void* mem, sunrealtype t, N_Vector y) {
  return DLM_SUN_SHARED(ERKStep, Reset)(mem, t, y);
}
inline int SetUserData(void* mem, void* data) {
  return DLM_SUN_SHARED(ERKStep, SetUserData)(mem, data);
}
inline int SetPostprocessStepFn(void* mem, ARKPostProcessFn fn) {
  return DLM_SUN_SHARED(ERKStep, SetPostprocessStepFn)(mem, fn);
}
inline int SetFixedStep(void* mem, sunrealtype h) {
  return DLM_SUN_SHARED(ERKStep, SetFixedStep)(mem, h);
}
inline int SetMaxNumSteps(void* mem, long n) {
  return DLM_SUN_SHARED(ERKStep, SetMaxNumSteps)(mem, n);
}
inline int SetMaxGrowth(void* mem, sunrealtype g) {
  return DLM_SUN_SHARED(ERKStep, SetMaxGrowth)(mem, g);
}
inline int SetMaxFirstGrowth(void* mem, sunrealtype g) {
  return DLM_SUN_SHARED(ERKStep, SetMaxFirstGrowth)(mem, g);
}
inline int SStolerances(void* mem, sunrealtype rtol, sunrealtype atol) {
  return DLM_SUN_SHARED(ERKStep, SStolerances)(mem, rtol, atol);
}
inline int SetStopTime(void* mem, sunrealtype tstop) {
  return DLM_SUN_SHARED(ERKStep, SetStopTime)(mem, tstop);
}
inline int GetNumErrTestFails(void* mem, long* n) {
  return DLM_SUN_SHARED(ERKStep, GetNumErrTestFails)(mem, n);
}
inline int SetInterpolantType(void* mem, int type) {
  return DLM_SUN_SHARED(ERKStep, SetInterpolantType)(mem, type);
}
inline int GetCurrentStep(void* mem, sunrealtype* h) {
  return DLM_SUN_SHARED(ERKStep, GetCurrentStep)(mem, h);
}
inline int GetLastStep(void* mem, sunrealtype* h) {
  return DLM_SUN_SHARED(ERKStep, GetLastStep)(mem, h);
}
inline int GetNumSteps(void* mem, long* n) { return DLM_SUN_SHARED(ERKStep, GetNumSteps)(mem, n); }
inline int GetNumStepAttempts(void* mem, long* n) {
  return DLM_SUN_SHARED(ERKStep, GetNumStepAttempts)(mem, n);
}
/// The evaluations of f (7.2 replaced ERKStepGetNumRhsEvals by ARKodeGetNumRhsEvals).
inline int GetNumRhsEvals(void* mem, long* n) {
#if DLM_SUN_AT_LEAST(7, 2)
  return ARKodeGetNumRhsEvals(mem, 0, n);
#else
  return ERKStepGetNumRhsEvals(mem, n);
#endif
}
/// The name of a return flag, malloc'ed (the caller frees it).
inline char* GetReturnFlagName(long flag) {
  return DLM_SUN_SHARED(ERKStep, GetReturnFlagName)(flag);
}
}  // namespace erk

/// The ARKStep family (a memory from ARKStepCreate).
namespace ark {
inline void Free(void** mem) { DLM_SUN_SHARED(ARKStep, Free)(mem); }
inline int Evolve(void* mem, sunrealtype tout, N_Vector y, sunrealtype* t, int task) {
  return DLM_SUN_SHARED(ARKStep, Evolve)(mem, tout, y, t, task);
}
inline int SetUserData(void* mem, void* data) {
  return DLM_SUN_SHARED(ARKStep, SetUserData)(mem, data);
}
inline int SetPostprocessStepFn(void* mem, ARKPostProcessFn fn) {
  return DLM_SUN_SHARED(ARKStep, SetPostprocessStepFn)(mem, fn);
}
inline int SetFixedStep(void* mem, sunrealtype h) {
  return DLM_SUN_SHARED(ARKStep, SetFixedStep)(mem, h);
}
inline int SetMaxNumSteps(void* mem, long n) {
  return DLM_SUN_SHARED(ARKStep, SetMaxNumSteps)(mem, n);
}
inline int SStolerances(void* mem, sunrealtype rtol, sunrealtype atol) {
  return DLM_SUN_SHARED(ARKStep, SStolerances)(mem, rtol, atol);
}
inline int SetInterpolantType(void* mem, int type) {
  return DLM_SUN_SHARED(ARKStep, SetInterpolantType)(mem, type);
}
inline int SetMassLinearSolver(void* mem, SUNLinearSolver LS, SUNMatrix M,
                               sunbooleantype time_dep) {
  return DLM_SUN_SHARED(ARKStep, SetMassLinearSolver)(mem, LS, M, time_dep);
}
inline int GetCurrentStep(void* mem, sunrealtype* h) {
  return DLM_SUN_SHARED(ARKStep, GetCurrentStep)(mem, h);
}
inline int GetNumSteps(void* mem, long* n) { return DLM_SUN_SHARED(ARKStep, GetNumSteps)(mem, n); }
inline int GetNumStepAttempts(void* mem, long* n) {
  return DLM_SUN_SHARED(ARKStep, GetNumStepAttempts)(mem, n);
}
/// The evaluations of fe and fi (7.2: ARKodeGetNumRhsEvals per partition, 0 = fe, 1 = fi).
inline int GetNumRhsEvals(void* mem, long* nfe, long* nfi) {
#if DLM_SUN_AT_LEAST(7, 2)
  const int flag = ARKodeGetNumRhsEvals(mem, 0, nfe);
  return flag != ARK_SUCCESS ? flag : ARKodeGetNumRhsEvals(mem, 1, nfi);
#else
  return ARKStepGetNumRhsEvals(mem, nfe, nfi);
#endif
}
/// ARKODE's description of the memory (ARKStepPrintMem / ARKodePrintMem).
inline void PrintMem(void* mem, std::FILE* file) { DLM_SUN_SHARED(ARKStep, PrintMem)(mem, file); }
}  // namespace ark

#undef DLM_SUN_SHARED

// ---- Definitions -------------------------------------------------------------------------------

#if SUNDIALS_VERSION_MAJOR >= 7
/// Replaces the context's error handlers by one that keeps the message in *message.
int KeepContextErrors(SUNContext ctx, std::string* message);
#else
/// The 6.4 XErrHandlerFn (ARKODE, CVODE and IDA share its signature and the warning code 99).
void KeepMessage(int error_code, const char* module, const char* function, char* msg, void* data);
#endif
#if __has_include(<ida/ida.h>)
inline int KeepIdaErrors(SUNContext ctx, void* mem, std::string* message) {
#if SUNDIALS_VERSION_MAJOR >= 7
  static_cast<void>(mem);
  return KeepContextErrors(ctx, message);
#else
  static_cast<void>(ctx);
  return IDASetErrHandlerFn(mem, &KeepMessage, message);
#endif
}
#endif

}  // namespace dlm::internal::sun

namespace dlm {
namespace sun = internal::sun;  ///< shorthand inside namespace dlm: sun::erk::Evolve(…)
}  // namespace dlm

#endif  // DLM_SUNDIALS_COMPAT_H_
