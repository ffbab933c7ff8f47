// SPDX-License-Identifier: BSD-3-Clause
/* An ordinary SUNDIALS C program — 200 point masses in free fall integrated with ARKODE ERKStep
 * in fixed steps — that gets the hanging chain's 200 rod constraints through dlm's C API as a
 * SPARSE model (the lines marked "dlm"): the CSR pattern of C (DLMSetJacobianSparsity), its
 * values (DLMSetSparseJacobianFn) and the diagonal mass (DLMSetMassBlocks). dlm then solves
 * C M⁻¹ Cᵀ with a sparse back end (here, a path graph: the fused tridiagonal sweeps), never
 * forming an n×n or m×n matrix, exactly as `dlm run` would.
 *
 * Exits non-zero when the back end is the dense one, or when max |P| over the step starts of
 * [0, 1 s] exceeds 1e-9 (an order-4 method with h = 1e-3 from a consistent start: the violation
 * of one step is O(h⁵) and does not accumulate, docs/method.md §4). */
#include <arkode/arkode_erkstep.h>
#include <dlm/dlm_c.h> /* dlm */
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_context.h>

#include "c_chain_model.h" /* the program's free fall, and the chain's constraints for dlm */

/* SUNDIALS 7.1 moved the functions that every ARKODE stepper shares to ARKode* (ARKodeEvolve,
 * ARKodeSetFixedStep, ...) and deprecated the stepper forms this program is written with:
 * on 7.x they are mapped to the new names (docs/sundials.md "SUNDIALS 7.1.1"). */
#if SUNDIALS_VERSION_MAJOR >= 7
#define ERKStepSetFixedStep ARKodeSetFixedStep
#define ERKStepSetMaxNumSteps ARKodeSetMaxNumSteps
#define ERKStepSetUserData ARKodeSetUserData
#define ERKStepEvolve ARKodeEvolve
#define ERKStepGetNumSteps ARKodeGetNumSteps
#define ERKStepFree ARKodeFree
#endif

int main(void) {
  const sunrealtype h = 1e-3, level = 1e-9;
  ChainModel chain = {200, 9.81};
  const int n = 2 * chain.links;
  SUNContext ctx = NULL;
  N_Vector y = NULL;
  void* arkode_mem = NULL;
  void* dlm_mem = NULL;         /* dlm */
  sunindextype* row_ptr = NULL; /* dlm */
  sunindextype* col_idx = NULL; /* dlm */
  sunrealtype t = 0.0, max_P = 0.0, max_V = 0.0;
  long nst = 0, n_rhs = 0;
  int flag, status = 1;
  const char* solver = "";

  if (SUNContext_Create(DLM_SUN_COMM_NULL, &ctx) != 0) return 1; /* dlm_c.h: NULL before 7 */
  y = N_VNew_Serial(2 * n, ctx);
  ChainStart(chain.links, N_VGetArrayPointer(y)); /* straight along +x, at rest */
  arkode_mem = ERKStepCreate(ChainFreeFall, 0.0, y, ctx);
  ERKStepSetTableNum(arkode_mem, ARKODE_ZONNEVELD_5_3_4);
  ERKStepSetFixedStep(arkode_mem, h);
  ERKStepSetMaxNumSteps(arkode_mem, 10000);
  ERKStepSetUserData(arkode_mem, &chain);

  /* dlm: the sparse model, then the attachment with the program's own RHS. */
  row_ptr = (sunindextype*)malloc(sizeof(sunindextype) * (size_t)(chain.links + 1));
  col_idx = (sunindextype*)malloc(sizeof(sunindextype) * (size_t)ChainNnz(chain.links));
  if (row_ptr == NULL || col_idx == NULL) goto done;
  ChainPattern(chain.links, row_ptr, col_idx);
  flag = DLMCreate(n, chain.links, &dlm_mem);
  if (flag == DLM_SUCCESS) flag = DLMSetUserData(dlm_mem, &chain);
  if (flag == DLM_SUCCESS) flag = DLMSetConstraintFn(dlm_mem, ChainP);
  if (flag == DLM_SUCCESS) {
    flag = DLMSetJacobianSparsity(dlm_mem, ChainNnz(chain.links), row_ptr, col_idx);
  }
  if (flag == DLM_SUCCESS) flag = DLMSetSparseJacobianFn(dlm_mem, ChainCvals);
  if (flag == DLM_SUCCESS) flag = DLMSetAccelerationTermFn(dlm_mem, ChainCdotY);
  if (flag == DLM_SUCCESS) flag = DLMSetMassBlocks(dlm_mem, 1, ChainMassBlocks, 1);
  if (flag == DLM_SUCCESS)
    flag = DLMAttachERKStep(dlm_mem, arkode_mem, ChainFreeFall, &chain, NULL, 0.0, y, h);
  if (flag != DLM_SUCCESS) {
    fprintf(stderr, "dlm: %s: %s\n", DLMGetReturnFlagName(flag), DLMGetLastErrorMessage(dlm_mem));
    goto done;
  }
  solver = DLMGetLinearSolverName(dlm_mem); /* dlm */

  flag = ERKStepEvolve(arkode_mem, 1.0, y, &t, ARK_NORMAL);
  if (flag < 0) {
    fprintf(stderr, "ERKStepEvolve failed at t = %g (flag %d): %s\n", t, flag,
            DLMGetLastErrorMessage(dlm_mem));
    goto done;
  }
  ERKStepGetNumSteps(arkode_mem, &nst);
  DLMGetNumRhsEvals(dlm_mem, &n_rhs);           /* dlm */
  DLMGetMaxViolations(dlm_mem, &max_P, &max_V); /* dlm */
  printf("%d links, %d constraints: %ld ERKStep steps to t = %g, %ld constrained evaluations\n",
         chain.links, chain.links, nst, t, n_rhs);
  printf("dlm's back end: %s\n", solver);
  printf("max over step starts |P| = %.3e, |C y| = %.3e (level %.0e)\n", max_P, max_V, level);
  status = (strncmp(solver, "dense", 5) != 0 && max_P <= level && nst == 1000) ? 0 : 1;

done:
  DLMFree(&dlm_mem); /* dlm */
  free(row_ptr);
  free(col_idx);
  ERKStepFree(&arkode_mem);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return status;
}
