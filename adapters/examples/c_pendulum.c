// SPDX-License-Identifier: BSD-3-Clause
/* An ordinary SUNDIALS C program — a point mass in free fall integrated with ARKODE ERKStep —
 * that gets the pendulum's rod constraint P = |x|² − l² = 0 through dlm's C API (the lines
 * marked "dlm"). It starts OFF the constraint (radius 1.1 instead of 1, and an outward velocity),
 * which the discrete multiplier pulls back within the first steps (docs/method.md §4, promise 3).
 *
 * Exits non-zero when max |P| at the output times from t = 0.1 s (ten steps) to 10 s exceeds
 * 1e-8: that is the level the same method holds from a CONSISTENT start (the C++ example
 * erk_plugin_pendulum.cc checks it): an order-4 method with h = 0.01 leaves O(h⁵) per step and
 * the violation does not accumulate (promise 1), so once the start's violation of 0.21 has been
 * removed the run must be as good as one that never had it. */
#include <arkode/arkode_erkstep.h>
#include <dlm/dlm_c.h> /* dlm */
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <sundials/sundials_context.h>

#include "c_rod_model.h" /* the program's free fall, and the rod for dlm */

/* SUNDIALS 7.1 moved the functions that every ARKODE stepper shares to ARKode* (ARKodeEvolve,
 * ARKodeSetFixedStep, ...) and deprecated the stepper forms this program is written with:
 * on 7.x they are mapped to the new names (docs/sundials.md "SUNDIALS 7.1.1"). */
#if SUNDIALS_VERSION_MAJOR >= 7
#define ERKStepSetFixedStep ARKodeSetFixedStep
#define ERKStepSetUserData ARKodeSetUserData
#define ERKStepSetPostprocessStepFn ARKodeSetPostprocessStepFn
#define ERKStepEvolve ARKodeEvolve
#define ERKStepGetNumSteps ARKodeGetNumSteps
#define ERKStepFree ARKodeFree
#endif

int main(void) {
  const sunrealtype h = 0.01, level = 1e-8;
  sunrealtype l = 1.0;
  FreeFall user = {9.8, 0};
  SUNContext ctx = NULL;
  N_Vector y = NULL;
  void* arkode_mem = NULL;
  void* dlm_mem = NULL; /* dlm */
  sunrealtype t = 0.0, P_start = 0.0, max_abs_P = 0.0;
  sunrealtype max_P_starts = 0.0, max_V_starts = 0.0;
  long nst = 0, n_rhs = 0, n_fact = 0;
  int k, flag, status = 1;
  sunrealtype* s;

  if (SUNContext_Create(DLM_SUN_COMM_NULL, &ctx) != 0) return 1; /* dlm_c.h: NULL before 7 */
  y = N_VNew_Serial(4, ctx);
  s = N_VGetArrayPointer(y);
  s[0] = 1.1, s[1] = 0.0, s[2] = 0.1, s[3] = 0.0; /* off the circle, moving outwards */

  arkode_mem = ERKStepCreate(FreeFallRhs, 0.0, y, ctx);
  ERKStepSetTableNum(arkode_mem, ARKODE_ZONNEVELD_5_3_4);
  ERKStepSetFixedStep(arkode_mem, h);
  ERKStepSetUserData(arkode_mem, &user);
  ERKStepSetPostprocessStepFn(arkode_mem, CountSteps);

  /* dlm: the constraint, then the attachment (ERKStep keeps its options). */
  flag = RodCreate(&l, &dlm_mem); /* DLMCreate and the rod's P, C, Ċ y − ḋ (c_rod_model.h) */
  if (flag == DLM_SUCCESS)
    flag = DLMSetWeighting(dlm_mem, DLM_WEIGHT_IDENTITY, DLM_WEIGHT_INVERSE_MASS);
  if (flag == DLM_SUCCESS) flag = DLMComputeViolations(dlm_mem, 0.0, y, &P_start, NULL);
  if (flag == DLM_SUCCESS) {
    flag = DLMAttachERKStep(dlm_mem, arkode_mem, FreeFallRhs, &user, CountSteps, 0.0, y, h);
  }
  if (flag != DLM_SUCCESS) {
    fprintf(stderr, "dlm: %s: %s\n", DLMGetReturnFlagName(flag), DLMGetLastErrorMessage(dlm_mem));
    goto done;
  }

  for (k = 1; k <= 100; ++k) { /* output every 0.1 s */
    flag = ERKStepEvolve(arkode_mem, k * 0.1, y, &t, ARK_NORMAL);
    if (flag < 0) {
      fprintf(stderr, "ERKStepEvolve failed at t = %g (flag %d): %s\n", t, flag,
              DLMGetLastErrorMessage(dlm_mem));
      goto done;
    }
    RodOutput(dlm_mem, k, 100, t, y, &max_abs_P); /* dlm: |P|, |C y| */
  }

  ERKStepGetNumSteps(arkode_mem, &nst);
  DLMGetNumRhsEvals(dlm_mem, &n_rhs);                         /* dlm */
  DLMGetNumFactorizations(dlm_mem, &n_fact);                  /* dlm */
  DLMGetMaxViolations(dlm_mem, &max_P_starts, &max_V_starts); /* dlm */
  printf(
      "ERKStep: %ld steps; the program's post-process function counted %ld steps\n", nst,
      user.steps);
  printf(
      "dlm: %ld constrained RHS evaluations, %ld factorisations; max over step starts "
      "|P| = %.3e (the start), |C y - d| = %.3e\n",
      n_rhs, n_fact, max_P_starts, max_V_starts);
  printf("|P| at t = 0: %.3e; max |P| at the outputs 0.1 ... 10 s: %.3e (level %.0e)\n", P_start,
         max_abs_P, level);
  status = (max_abs_P <= level && user.steps == nst && nst >= 1000) ? 0 : 1;

done:
  DLMFree(&dlm_mem); /* dlm */
  ERKStepFree(&arkode_mem);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return status;
}
