// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/* The C API of dlm, in the style of SUNDIALS: a memory from DLMCreate holds the model (callbacks
 * and options set with DLMSetXxx) and is attached to the program's own ERKStep
 * (DLMAttachERKStep), explicit ARKStep (DLMAttachARKStep) or CVODE memory (DLMCVodeInit in place
 * of CVodeInit), whose loop then runs unchanged; DLMGetXxx reads statistics, DLMFree frees it.
 * Every function returns DLM_SUCCESS (0) or a negative DLM_* flag, and DLMGetLastErrorMessage
 * says why, in this header's names; no C++ exception leaves it. C99 and C++, plain C types
 * (Fortran: ISO_C_BINDING). The state N_Vector (serial, 2 nq) holds x, then y; dense matrices
 * are COLUMN-MAJOR, A[i + j*r]. docs/c_api.md: every function, each integrator's lifetime and
 * allowed calls, its return codes when dlm fails. In an ERKStep program whose f gives x' = y,
 * y' = M⁻¹ (B + F):
 *
 *     DLMCreate(2, 1, &dlm_mem);                                  // n = 2, m = 1 constraint
 *     DLMSetConstraintFn(dlm_mem, RodP); DLMSetJacobianFn(dlm_mem, RodC);  // P, C (m×n)
 *     DLMSetAccelerationTermFn(dlm_mem, RodCdotY);                // Ċ y − ḋ
 *     DLMAttachERKStep(dlm_mem, arkode_mem, f, &f_data, NULL, t0, y, h);  // then the loop */
// clang-format on
#ifndef DLM_DLM_C_H_
#define DLM_DLM_C_H_

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <sundials/sundials_nvector.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_types.h>

#include "dlm/adapters_export.h"
#include "dlm/version.h" /* stops the build when these SUNDIALS headers are not dlm's version */

/* The communicator argument of SUNContext_Create in a program without MPI, on every SUNDIALS
 * dlm supports: NULL on 6.x, SUN_COMM_NULL on 7.x (an int there without MPI, MPI_Comm with it):
 *     SUNContext_Create(DLM_SUN_COMM_NULL, &ctx); */
#if SUNDIALS_VERSION_MAJOR >= 7
#define DLM_SUN_COMM_NULL SUN_COMM_NULL
#else
#define DLM_SUN_COMM_NULL NULL
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* --- Return flags (the values of dlm::ReturnCode where one exists) ------------------------- */

/* Success. */
#define DLM_SUCCESS 0
/* A callback failed recoverably (returned > 0); the integrator may retry with a smaller step. */
#define DLM_RECOVERABLE 1
/* An argument or option is out of its domain; nothing was changed. */
#define DLM_ILL_INPUT -1
/* C Y Cᵀ (or the mass matrix) is singular or not positive definite at some time. */
#define DLM_SINGULAR_MATRIX -2
/* A callback produced NaN or Inf. */
#define DLM_NON_FINITE -3
/* A callback failed fatally (returned < 0). */
#define DLM_CALLBACK_FAIL -4
/* The integrator refused a call of an attachment or a detachment (ERKStepReInit,
 * ARKStepReInit, CVodeInit, …). */
#define DLM_INTEGRATOR_FAIL -5
/* The dlm memory argument is NULL (message: DLMGetLastErrorMessage(NULL)). */
#define DLM_MEM_NULL -21
/* Anything else that should not happen (out of memory, say). */
#define DLM_INTERNAL -99

/* --- Options ------------------------------------------------------------------------------ */

/* DLMSetFormulation: the discrete multiplier (formulation B, the method, the default); the
 * classical multiplier from P'' = 0 (formulation A; drifts); classical with Baumgarte
 * stabilisation P'' + 2α P' + β² P = 0 (docs/method.md §7.8, gains from DLMSetBaumgarteGains). */
#define DLM_DISCRETE 0
#define DLM_CLASSICAL 1
#define DLM_BAUMGARTE 2

/* DLMSetWeighting: X in x' = y + X Cᵀ μ and Y in M y' = B + F + M Y Cᵀ λ (docs/method.md §2). */
#define DLM_WEIGHT_IDENTITY 0
#define DLM_WEIGHT_INVERSE_MASS 1 /* M⁻¹, the default for X and Y */

/* DLMSetLinearSolver: the back end for C Y Cᵀ of a sparse model (dense models: dense). */
#define DLM_LINEAR_SOLVER_AUTO 0 /* chosen from the pattern, the default */
#define DLM_LINEAR_SOLVER_DENSE 1
#define DLM_LINEAR_SOLVER_KLU 2
#define DLM_LINEAR_SOLVER_CHOLESKY 3 /* sparse LDLᵀ */
#define DLM_LINEAR_SOLVER_BANDED 4

/* --- Callbacks (all receive the pointer given to DLMSetUserData) ----------------------------
 * Each returns 0 on success, > 0 for a recoverable failure (the integrator may retry with a
 * smaller step) and < 0 for a fatal one, as SUNDIALS' callbacks do. What the integrator then
 * returns, for each integrator: docs/c_api.md "When dlm fails". */

/* M(x,t), n×n symmetric positive definite, column-major into M (n*n values). */
typedef int (*DLMMassFn)(sunrealtype t, const sunrealtype* x, sunrealtype* M, void* user_data);
/* B(x,y,t) + F(t), the applied forces, into f (n values). */
typedef int (*DLMForcesFn)(sunrealtype t, const sunrealtype* x, const sunrealtype* y,
                           sunrealtype* f, void* user_data);
/* P(x,t) into P (m values). */
typedef int (*DLMConstraintFn)(sunrealtype t, const sunrealtype* x, sunrealtype* P,
                               void* user_data);
/* C = ∂P/∂x (m×n), column-major into C (m*n values: C[i + j*m] = ∂P_i/∂x_j). */
typedef int (*DLMJacobianFn)(sunrealtype t, const sunrealtype* x, sunrealtype* C,
                             void* user_data);
/* d = −∂P/∂t into d (m values), for rheonomic constraints. */
typedef int (*DLMConstraintTimeFn)(sunrealtype t, const sunrealtype* x, sunrealtype* d,
                                   void* user_data);
/* Ċ y − ḋ along x' = y, the part of P'' that does not contain y', into a (m values). */
typedef int (*DLMAccelerationTermFn)(sunrealtype t, const sunrealtype* x,
                                     const sunrealtype* y, sunrealtype* a, void* user_data);
/* The nnz values of C (or of A) in the order of the pattern declared with
 * DLMSetJacobianSparsity (or DLMSetVelocityConstraintSparsity), into values. */
typedef int (*DLMSparseJacobianFn)(sunrealtype t, const sunrealtype* x, sunrealtype* values,
                                   void* user_data);
/* The n/b diagonal b×b blocks of a block-diagonal M (b = 1: the diagonal), each column-major,
 * one after the other, into blocks (n*b values). */
typedef int (*DLMMassBlocksFn)(sunrealtype t, const sunrealtype* x, sunrealtype* blocks,
                               void* user_data);
/* A(x,t) of the velocity-level constraints A y = b, nv×n column-major, into A. */
typedef int (*DLMVelocityMatrixFn)(sunrealtype t, const sunrealtype* x, sunrealtype* A,
                                   void* user_data);
/* A user weighting X or Y (docs/method.md §2): n×n symmetric positive definite, column-major,
 * into W. */
typedef int (*DLMWeightFn)(sunrealtype t, const sunrealtype* x, sunrealtype* W, void* user_data);

/** The outputs of one evaluation pass (DLMSetEvaluateFn): each non-NULL pointer asks for its
 * quantity at (t, x, y), NULL ones are not wanted. Column-major; n = nq, m = nc. */
typedef struct {
  sunrealtype* M;   /**< M(x,t), n*n values */
  sunrealtype* f;   /**< B + F, n values */
  sunrealtype* P;   /**< P(x,t), m values */
  sunrealtype* C;   /**< C = ∂P/∂x: C[i + j*ld_C] = ∂P_i/∂x_j */
  int ld_C;         /**< leading dimension of C (>= m) */
  sunrealtype* d;   /**< d = −∂P/∂t, m values */
  sunrealtype* acc; /**< Ċ y − ḋ, m values */
} DLMEvaluation;
/* One pass that writes every output `out` asks for, sharing work (trigonometry, relative
 * positions) between them; must agree with the per-quantity callbacks. */
typedef int (*DLMEvaluateFn)(sunrealtype t, const sunrealtype* x, const sunrealtype* y,
                             const DLMEvaluation* out, void* user_data);

/* --- Creation and destruction --------------------------------------------------------------- */

/* Creates a dlm memory for nq > 0 positions and 0 <= nc <= nq holonomic constraints into
 * *dlm_mem (NULL on failure). Separate memories are independent; one memory is not
 * thread-safe. */
DLM_ADAPTERS_EXPORT int DLMCreate(int nq, int nc, void** dlm_mem);
/* Frees *dlm_mem and sets it to NULL; no-op for NULL. An integrator memory still attached to it
 * must not be evolved afterwards (its RHS and user data are dlm's): free that memory first
 * (ERKStepFree, ARKStepFree, CVodeFree), or give it back with DLMDetachERKStep or
 * DLMDetachARKStep. The order for each integrator: docs/c_api.md "Lifetime". */
DLM_ADAPTERS_EXPORT void DLMFree(void** dlm_mem);

/* --- The model (set before the first attachment; afterwards they return DLM_ILL_INPUT) ------- */

/* The pointer passed to every callback below; NULL by default. May be changed at any time. */
DLM_ADAPTERS_EXPORT int DLMSetUserData(void* dlm_mem, void* user_data);
/* The mass matrix, dense; `constant` != 0 when M depends on neither x nor t: it is then
 * evaluated and factorised once, at the first attachment (with t = 0, x = 0). Without a mass
 * call M = I, a diagonal mass (a sparse model then takes the sparse path). A dense mass makes
 * the model dense; a sparse model declares its mass with DLMSetMassBlocks. Its inverse is the
 * default weight X = Y = M⁻¹. */
DLM_ADAPTERS_EXPORT int DLMSetMassFn(void* dlm_mem, DLMMassFn mass, int constant);
/* B + F; needed only when the attachment gets no free-motion RHS (f == NULL). */
DLM_ADAPTERS_EXPORT int DLMSetForcesFn(void* dlm_mem, DLMForcesFn forces);
/* P(x,t); required when nc > 0. */
DLM_ADAPTERS_EXPORT int DLMSetConstraintFn(void* dlm_mem, DLMConstraintFn P);
/* C(x,t), dense; required when nc > 0 unless DLMSetSparseJacobianFn gives C. */
DLM_ADAPTERS_EXPORT int DLMSetJacobianFn(void* dlm_mem, DLMJacobianFn C);
/* d(x,t) = −P_t; optional: without it d = 0 (scleronomic constraints). */
DLM_ADAPTERS_EXPORT int DLMSetConstraintTimeFn(void* dlm_mem, DLMConstraintTimeFn d);
/* Ċ y − ḋ; required when nc > 0. */
DLM_ADAPTERS_EXPORT int DLMSetAccelerationTermFn(void* dlm_mem, DLMAccelerationTermFn a);
/* The sparsity pattern of C (m×n) in compressed sparse rows: row_ptr has m + 1 entries
 * (row_ptr[0] = 0, non-decreasing, row_ptr[m] = nnz), col_idx nnz column indices in [0, n), no
 * column twice in a row; 0-based. Copied. Bad input: DLM_ILL_INPUT naming the argument. */
DLM_ADAPTERS_EXPORT int DLMSetJacobianSparsity(void* dlm_mem, sunindextype nnz, const sunindextype* row_ptr,
                           const sunindextype* col_idx);
/* C's nnz values in that CSR order (instead of, or beside, DLMSetJacobianFn). */
DLM_ADAPTERS_EXPORT int DLMSetSparseJacobianFn(void* dlm_mem, DLMSparseJacobianFn Cvals);
/* A block-diagonal mass: block_size b >= 1 dividing n, the blocks from `blocks`; constant != 0
 * when M depends on neither x nor t (evaluated once, at the first attachment, with t = 0,
 * x = 0). Constant blocks that are diagonal are taken as a diagonal mass (b = 1: what the fused
 * sweeps of a chain-like pattern need). Replaces DLMSetMassFn. With DLMSetJacobianSparsity and
 * DLMSetSparseJacobianFn the model gets the sparse back ends of `dlm run` (docs/c_api.md). */
DLM_ADAPTERS_EXPORT int DLMSetMassBlocks(void* dlm_mem, int block_size, DLMMassBlocksFn blocks, int constant);
/* nv >= 1 velocity-level constraints A(x,t) y = b(x,t): A (nv×n column-major; may be NULL
 * when DLMSetSparseVelocityJacobianFn gives it), b (may be NULL: b = 0), and the acceleration
 * term Ȧ y − ḃ along x' = y (nv values, required). */
DLM_ADAPTERS_EXPORT int DLMSetVelocityConstraintFns(void* dlm_mem, int nv, DLMVelocityMatrixFn A,
                                DLMConstraintTimeFn b, DLMAccelerationTermFn a);
/* The CSR pattern of A (nv×n), as DLMSetJacobianSparsity; after DLMSetVelocityConstraintFns.
 * A sparse model with nv > 0 needs it. */
DLM_ADAPTERS_EXPORT int DLMSetVelocityConstraintSparsity(void* dlm_mem, sunindextype nnz, const sunindextype* row_ptr,
                                     const sunindextype* col_idx);
/* A's nnz values in that CSR order. */
DLM_ADAPTERS_EXPORT int DLMSetSparseVelocityJacobianFn(void* dlm_mem, DLMSparseJacobianFn Avals);

/* Optional: one pass per RHS evaluation instead of one callback per quantity (M, B + F, C, d,
 * Ċy − ḋ). The per-quantity callbacks stay required: they serve step starts and diagnostics. */
DLM_ADAPTERS_EXPORT int DLMSetEvaluateFn(void* dlm_mem, DLMEvaluateFn evaluate);

/* --- Method options (before the first attachment) --------------------------------------------
 * The integration method itself (table, fixed step or tolerances) is the integrator memory's:
 * set it there as usual (ERKStepSetTable, ARKStepSetTables, ERKStepSetFixedStep,
 * ARKStepSStolerances, CVodeSStolerances, …). */

/* DLM_DISCRETE (default), DLM_CLASSICAL or DLM_BAUMGARTE. */
DLM_ADAPTERS_EXPORT int DLMSetFormulation(void* dlm_mem, int formulation);
/* Baumgarte damping alpha >= 0 and stiffness beta >= 0 (DLM_BAUMGARTE only; both 0 by default). */
DLM_ADAPTERS_EXPORT int DLMSetBaumgarteGains(void* dlm_mem, sunrealtype alpha, sunrealtype beta);
/* X and Y: each DLM_WEIGHT_IDENTITY or DLM_WEIGHT_INVERSE_MASS (default). */
DLM_ADAPTERS_EXPORT int DLMSetWeighting(void* dlm_mem, int x_weight, int y_weight);
/* User weightings: X from `X`, Y from `Y` (either may be NULL: that one keeps DLMSetWeighting's
 * choice). n×n matrices: they make the model dense (the sparse back ends take identity or
 * inverse mass). */
DLM_ADAPTERS_EXPORT int DLMSetWeightMatrixFns(void* dlm_mem, DLMWeightFn X, DLMWeightFn Y);
/* The back end of a sparse model (a CSR pattern, and no dense DLMSetMassFn or user weighting):
 * DLM_LINEAR_SOLVER_AUTO (default), _DENSE, _KLU, _CHOLESKY, _BANDED. A dense model accepts
 * AUTO and DENSE only (refused at the attachment otherwise). */
DLM_ADAPTERS_EXPORT int DLMSetLinearSolver(void* dlm_mem, int solver);
/* At rank loss of C Z Cᵀ (redundant constraints, a singular configuration): DLM_RANK_ERROR
 * (default: DLM_SINGULAR_MATRIX naming the rank) or DLM_RANK_LEAST_SQUARES (the minimum-norm
 * multipliers; an inconsistent set still fails with DLM_SINGULAR_MATRIX and its residual). */
#define DLM_RANK_ERROR 0
#define DLM_RANK_LEAST_SQUARES 1
DLM_ADAPTERS_EXPORT int DLMSetRankDeficient(void* dlm_mem, int mode);

/* --- Attachment to ARKODE ERKStep ------------------------------------------------------------
 * (Named as on SUNDIALS 6.4; on 7.x the functions ARKODE's steppers share are ARKode*:
 * ARKodeEvolve, ARKodeFree, ARKodeSetUserData, …; ERKStepCreate and ERKStepReInit stay.)
 * Lifetime: ERKStepCreate, its options, DLMAttachERKStep, the ERKStepEvolve loop; then either
 * ERKStepFree before DLMFree, or DLMDetachERKStep (the memory is the program's again), after
 * which the two are freed in any order. While attached, dlm holds ERKStep's RHS, user data and
 * post-process function: do not call ERKStepReInit, ERKStepResize, ERKStepSetUserData or
 * ERKStepSetPostprocessStepFn (attach again for a new start), nor change between fixed and
 * adaptive steps or the fixed h (attach again). A root function receives dlm's pointer as its
 * user data. Getters, tolerances and step limits stay the program's (stop times and outputs
 * between steps: docs/c_api.md). A dlm failure in a step: ERKStepEvolve returns
 * ARK_RHSFUNC_FAIL (a fatal failure, and any failure with fixed steps), ARK_UNREC_RHSFUNC_ERR
 * (a recoverable one or a non-finite value, adaptive steps) or ARK_POSTPROCESS_STEP_FAIL (at a
 * step start); DLMGetLastErrorFlag and DLMGetLastErrorMessage say which, and at which t. */

/* Attaches to `arkode_mem` (from ERKStepCreate, options already set) for the start (t0, y0)
 * with y0 of length 2 nq. `f` is the program's ERKStep RHS for the unconstrained motion, called
 * with `f_data` (its ERKStep user data); f == NULL: dlm computes the free motion from
 * DLMSetForcesFn and the mass. `postprocess` (may be NULL) is the program's post-process-step
 * function, called after dlm's with `f_data`. h > 0: the fixed step size set with
 * ERKStepSetFixedStep; h = 0: ERKStep's adaptive steps (see erk_plugin.h for what that
 * changes). Re-initialises ERKStep at (t0, y0) with ERKStepReInit, keeping its options. Call
 * before the first ERKStepEvolve; may be called again (new start, same model and options). */
DLM_ADAPTERS_EXPORT int DLMAttachERKStep(void* dlm_mem, void* arkode_mem, ARKRhsFn f, void* f_data,
                     ARKPostProcessFn postprocess, sunrealtype t0, N_Vector y0, sunrealtype h);

/* Gives the ERKStep memory back to the program: ERKStepReInit at (t, y) with the program's f,
 * its user data and post-process function. Needs f != NULL at the attachment. */
DLM_ADAPTERS_EXPORT int DLMDetachERKStep(void* dlm_mem, sunrealtype t, N_Vector y);

/* --- Attachment to ARKODE ARKStep (explicit mode) --------------------------------------------
 * As ERKStep, with the ARKStep names: ARKStepFree before DLMFree, or DLMDetachARKStep first; no
 * ARKStepReInit, ARKStepResize, ARKStepSetUserData or ARKStepSetPostprocessStepFn while
 * attached, nor an implicit part or a mass matrix solver (ARKStepSetImplicit, ARKStepSetImEx,
 * ARKStepSetMassLinearSolver). The same return codes as ERKStepEvolve's (ARKStepEvolve). */

/* As DLMAttachERKStep for a memory from ARKStepCreate(fe, NULL, …): ARKStepReInit with dlm's
 * fe and no fi. Refused (DLM_ILL_INPUT): an implicit part fi (ImEx) or a mass matrix solver.
 * Fixed steps (h > 0) are one-step exact, adaptive ones (h = 0) on SUNDIALS 6.4 (on 7.x at first
 * attempts only: see arkstep_plugin.h). */
DLM_ADAPTERS_EXPORT int DLMAttachARKStep(void* dlm_mem, void* arkode_mem, ARKRhsFn fe, void* user_data,
                     ARKPostProcessFn postprocess, sunrealtype t0, N_Vector y0, sunrealtype h);
/* ARKStepReInit(mem, fe, NULL, t, y), the program's user data and post-process function. */
DLM_ADAPTERS_EXPORT int DLMDetachARKStep(void* dlm_mem, sunrealtype t, N_Vector y);

/* --- CVODE (BDF or Adams, Newton or fixed point) -------------------------------------------- */

/* IN PLACE OF CVodeInit(cvode_mem, f, t0, y0): cvode_mem from CVodeCreate(CV_BDF or CV_ADAMS,
 * ctx), not initialised yet; f the program's RHS of the UNCONSTRAINED motion (called with
 * user_data), or NULL. Calls CVodeInit with dlm's RHS and CVodeSetUserData(cvode_mem,
 * user_data): the program's Jacobian, root and other functions get user_data as without dlm,
 * and dlm finds its memory by that pointer (each attached CVODE memory needs its own; a second
 * one with the same pointer is refused; with NULL, CVODE gets a pointer of dlm's). An
 * inconsistent start is first pulled onto the constraints (CVODE then starts a little after
 * t0). Everything else is the program's, set after this call as usual: tolerances,
 * CVodeSetLinearSolver (dense, band, KLU, SPGMR, …) with its own Jacobian of the unconstrained
 * f or CVODE's difference quotients, a nonlinear solver, root functions. BDF: the constraints are imposed at CVODE's corrector, so every step ends on
 * them to the nonlinear solver's tolerance; dlm sets CVodeSetNlsRhsFn and CVodeSetProjFn (it
 * projects only the error estimate). Adams: at the step start, CVodeSetMaxOrd(5); bounded,
 * not one-step exact. Interpolated outputs (CV_NORMAL without CVodeSetStopTime, CVodeGetDky)
 * are off the constraints by about the tolerance. Not to be called after it: CVodeInit,
 * CVodeSetUserData, CVodeReInit with inconsistent values (DLMCVodeReInit instead),
 * CVodeSetNlsRhsFn, CVodeSetProjFn. When CVODE returns a failure, DLMGetLastErrorMessage says
 * why (CVODE's flag is CV_RHSFUNC_FAIL, CV_FIRST_RHSFUNC_ERR, CV_CONV_FAILURE, CV_PROJFUNC_FAIL
 * or CV_REPTD_RHSFUNC_ERR). Destroy order: CVodeFree, then DLMFree; after DLMFree, CVode fails
 * (CV_RHSFUNC_FAIL) and DLMGetLastErrorMessage(NULL) says why. cvode_plugin.h, docs/method.md
 * §7.12, docs/c_api.md. */
DLM_ADAPTERS_EXPORT int DLMCVodeInit(void* dlm_mem, void* cvode_mem, CVRhsFn f, void* user_data, sunrealtype t0,
                 N_Vector y0);
/* IN PLACE OF CVodeReInit(cvode_mem, t0, y0), for the memory of DLMCVodeInit: a new start,
 * consistent or not (an inconsistent one is pulled onto the constraints first); the counts
 * restart. (A plain CVodeReInit with consistent values works too; with inconsistent ones CVODE
 * stops at its first call and DLMGetLastErrorMessage says to use this call.) */
DLM_ADAPTERS_EXPORT int DLMCVodeReInit(void* dlm_mem, void* cvode_mem, sunrealtype t0, N_Vector y0);
/* CVODE cannot take its RHS back: from now on dlm's RHS calls the program's f unchanged (the
 * dlm memory must outlive the CVODE memory). Needs f != NULL at DLMCVodeInit. */
DLM_ADAPTERS_EXPORT int DLMDetachCVode(void* dlm_mem);

/* --- Statistics (after an attachment; counted since the attachment) ------------------------- */

/* Evaluations of the constrained RHS. */
DLM_ADAPTERS_EXPORT int DLMGetNumRhsEvals(void* dlm_mem, long int* nfevals);
/* Matrix factorisations (of M when not constant, and of C Y Cᵀ) in those evaluations. */
DLM_ADAPTERS_EXPORT int DLMGetNumFactorizations(void* dlm_mem, long int* nfactorizations);
/* Step starts seen (the start and every accepted step). */
DLM_ADAPTERS_EXPORT int DLMGetNumStepStarts(void* dlm_mem, long int* nstarts);
/* max over step starts of ‖P(x_n,t_n)‖∞ and of ‖C y_n − d‖∞ (either pointer may be NULL). */
DLM_ADAPTERS_EXPORT int DLMGetMaxViolations(void* dlm_mem, sunrealtype* max_abs_P, sunrealtype* max_abs_V);
/* ‖P(x,t)‖∞ and ‖C y − d‖∞ at (t, y), a state of length 2 nq (either output may be NULL). */
DLM_ADAPTERS_EXPORT int DLMComputeViolations(void* dlm_mem, sunrealtype t, N_Vector y, sunrealtype* abs_P,
                         sunrealtype* abs_V);

/* The back end that solves C Y Cᵀ and why it was chosen (as `dlm run --stats` prints it);
 * "" before an attachment. Valid until the next attachment. */
DLM_ADAPTERS_EXPORT const char* DLMGetLinearSolverName(void* dlm_mem);

/* --- Errors ---------------------------------------------------------------------------------- */

/* The flag of the last failure on this memory (DLM_SUCCESS when none): a failure inside the
 * integration since the last attachment (a callback, a singular matrix) if there was one,
 * otherwise the last failed call of this API. */
DLM_ADAPTERS_EXPORT int DLMGetLastErrorFlag(void* dlm_mem, int* flag);
/* The message of that failure ("" when none): which input, what was expected, at which t.
 * DLMGetLastErrorMessage(NULL) gives the message of the last call on this thread that failed
 * with DLM_MEM_NULL or that DLMCreate refused. Valid until the next call on the memory. */
DLM_ADAPTERS_EXPORT const char* DLMGetLastErrorMessage(void* dlm_mem);
/* "DLM_SUCCESS", "DLM_ILL_INPUT", … for a flag; "DLM_UNKNOWN_FLAG" otherwise. Static storage. */
DLM_ADAPTERS_EXPORT const char* DLMGetReturnFlagName(int flag);

#ifdef __cplusplus
}
#endif

#endif /* DLM_DLM_C_H_ */
