// SPDX-License-Identifier: BSD-3-Clause
/* An ordinary SUNDIALS C program — a point mass in free fall integrated with ARKODE ARKStep in
 * explicit mode, adaptive steps (rtol 1e-8), outputs by ARK_NORMAL — that gets the pendulum's
 * rod constraint P = |x|² − 1 = 0 through dlm's C API (the lines marked "dlm").
 *
 * Exits non-zero when max |P| at the 100 output times of [0, 10 s] exceeds 1e-9: ARKStep
 * evaluates every stage inside its attempt with that attempt's h, so each accepted step is
 * exactly the discrete-multiplier step (adapters/dlm/arkstep_plugin.h) and the violation stays
 * at the level of the local error (measured 6e-12 at the step starts of the 4-link chain,
 * tests/c_api_plugins_test.cc); 1e-9 leaves a margin for ARKStep's interpolated outputs. */
#include <arkode/arkode_arkstep.h>
#include <dlm/dlm_c.h> /* dlm */
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <sundials/sundials_context.h>

#include "c_rod_model.h" /* the program's free fall, and the rod for dlm */

/* SUNDIALS 7.1 moved the functions that every ARKODE stepper shares to ARKode* (ARKodeEvolve,
 * ARKodeSetFixedStep, ...) and deprecated the stepper forms this program is written with:
 * on 7.x they are mapped to the new names (docs/sundials.md "SUNDIALS 7.1.1"). */
#if SUNDIALS_VERSION_MAJOR >= 7
#define ARKStepSStolerances ARKodeSStolerances
#define ARKStepSetUserData ARKodeSetUserData
#define ARKStepSetPostprocessStepFn ARKodeSetPostprocessStepFn
#define ARKStepEvolve ARKodeEvolve
#define ARKStepGetNumSteps ARKodeGetNumSteps
#define ARKStepFree ARKodeFree
#endif

int main(void) {
  const sunrealtype level = 1e-9;
  sunrealtype l = 1.0;
  FreeFall user = {9.8, 0};
  SUNContext ctx = NULL;
  N_Vector y = NULL;
  void* arkode_mem = NULL;
  void* dlm_mem = NULL; /* dlm */
  sunrealtype t = 0.0, max_abs_P = 0.0;
  long nst = 0, n_rhs = 0;
  int k, flag, status = 1;
  sunrealtype* s;

  if (SUNContext_Create(DLM_SUN_COMM_NULL, &ctx) != 0) return 1; /* dlm_c.h: NULL before 7 */
  y = N_VNew_Serial(4, ctx);
  s = N_VGetArrayPointer(y);
  s[0] = 1.0, s[1] = 0.0, s[2] = 0.0, s[3] = 0.0; /* horizontal, at rest */

  arkode_mem = ARKStepCreate(FreeFallRhs, NULL, 0.0, y, ctx); /* explicit: no fi */
  ARKStepSetTableNum(arkode_mem, ARKODE_DIRK_NONE, ARKODE_ZONNEVELD_5_3_4);
  ARKStepSStolerances(arkode_mem, 1e-8, 1e-10);
  ARKStepSetUserData(arkode_mem, &user);
  ARKStepSetPostprocessStepFn(arkode_mem, CountSteps);

  /* dlm: the constraint, then the attachment (h = 0: ARKStep's adaptive steps). */
  flag = RodCreate(&l, &dlm_mem); /* DLMCreate and the rod's P, C, Ċ y − ḋ (c_rod_model.h) */
  if (flag == DLM_SUCCESS) {
    flag = DLMAttachARKStep(dlm_mem, arkode_mem, FreeFallRhs, &user, CountSteps, 0.0, y, 0.0);
  }
  if (flag != DLM_SUCCESS) {
    fprintf(stderr, "dlm: %s: %s\n", DLMGetReturnFlagName(flag), DLMGetLastErrorMessage(dlm_mem));
    goto done;
  }

  for (k = 1; k <= 100; ++k) { /* output every 0.1 s */
    flag = ARKStepEvolve(arkode_mem, k * 0.1, y, &t, ARK_NORMAL);
    if (flag < 0) {
      fprintf(stderr, "ARKStepEvolve failed at t = %g (flag %d): %s\n", t, flag,
              DLMGetLastErrorMessage(dlm_mem));
      goto done;
    }
    RodOutput(dlm_mem, k, 100, t, y, &max_abs_P); /* dlm: |P|, |C y| */
  }

  ARKStepGetNumSteps(arkode_mem, &nst);
  DLMGetNumRhsEvals(dlm_mem, &n_rhs); /* dlm */
  printf(
      "ARKStep: %ld steps, %ld constrained evaluations (dlm); the program's post-process "
      "function counted %ld steps\n",
      nst, n_rhs, user.steps);
  printf("max |P| at the outputs 0.1 ... 10 s: %.3e (level %.0e)\n", max_abs_P, level);
  status = (max_abs_P <= level && user.steps == nst && nst >= 100) ? 0 : 1;

done:
  DLMFree(&dlm_mem); /* dlm */
  ARKStepFree(&arkode_mem);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return status;
}
