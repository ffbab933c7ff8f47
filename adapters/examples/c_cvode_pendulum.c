// SPDX-License-Identifier: BSD-3-Clause
/* An ordinary SUNDIALS C program — a point mass in free fall integrated with CVODE's Adams
 * method and the fixed-point corrector, outputs by CV_NORMAL — that gets the pendulum's rod
 * constraint P = |x|² − 1 = 0 through dlm's C API (the lines marked "dlm"): DLMCVodeInit is
 * called IN PLACE OF CVodeInit, everything else is the program's own.
 *
 * Exits non-zero when max |P| at the 100 output times of [0, 10 s] exceeds 1e-7 at rtol 1e-8:
 * CVODE Adams through the plugin is not one-step exact (adapters/dlm/cvode_plugin.h), the
 * violation stays at the level of the local error instead (measured 4e-9 at the step starts,
 * tests/plugins_test.cc), so 1e-7 leaves a margin for CVODE's interpolated outputs. */
#include <cvode/cvode.h>
#include <dlm/dlm_c.h> /* dlm */
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "c_rod_model.h" /* the program's free fall, and the rod for dlm */

int main(void) {
  const sunrealtype level = 1e-7;
  sunrealtype l = 1.0;
  FreeFall user = {9.8, 0};
  SUNContext ctx = NULL;
  N_Vector y = NULL;
  SUNNonlinearSolver nls = NULL;
  void* cvode_mem = NULL;
  void* dlm_mem = NULL; /* dlm */
  sunrealtype t = 0.0, max_abs_P = 0.0;
  long nst = 0, nfe = 0, n_rhs = 0;
  int k, flag, status = 1;
  sunrealtype* s;

  if (SUNContext_Create(DLM_SUN_COMM_NULL, &ctx) != 0) return 1; /* NULL before SUNDIALS 7 */
  y = N_VNew_Serial(4, ctx);
  s = N_VGetArrayPointer(y);
  s[0] = 1.0, s[1] = 0.0, s[2] = 0.0, s[3] = 0.0; /* horizontal, at rest */
  cvode_mem = CVodeCreate(CV_ADAMS, ctx);

  /* dlm: the constraint, then DLMCVodeInit instead of CVodeInit(cvode_mem, FreeFallRhs, 0, y). */
  flag = RodCreate(&l, &dlm_mem); /* DLMCreate and the rod's P, C, Ċ y − ḋ (c_rod_model.h) */
  if (flag == DLM_SUCCESS) flag = DLMCVodeInit(dlm_mem, cvode_mem, FreeFallRhs, &user, 0.0, y);
  if (flag != DLM_SUCCESS) {
    fprintf(stderr, "dlm: %s: %s\n", DLMGetReturnFlagName(flag), DLMGetLastErrorMessage(dlm_mem));
    goto done;
  }

  /* The program's own options, after the initialisation as usual. */
  CVodeSStolerances(cvode_mem, 1e-8, 1e-10);
  nls = SUNNonlinSol_FixedPoint(y, 0, ctx);
  CVodeSetNonlinearSolver(cvode_mem, nls);
  CVodeSetMaxNumSteps(cvode_mem, 100000);

  for (k = 1; k <= 100; ++k) { /* output every 0.1 s */
    flag = CVode(cvode_mem, k * 0.1, y, &t, CV_NORMAL);
    if (flag < 0) {
      fprintf(stderr, "CVode failed at t = %g (flag %d): %s\n", t, flag,
              DLMGetLastErrorMessage(dlm_mem));
      goto done;
    }
    RodOutput(dlm_mem, k, 100, t, y, &max_abs_P); /* dlm: |P|, |C y| */
  }

  CVodeGetNumSteps(cvode_mem, &nst);
  CVodeGetNumRhsEvals(cvode_mem, &nfe);
  DLMGetNumRhsEvals(dlm_mem, &n_rhs); /* dlm */
  printf("CVODE Adams: %ld steps, %ld RHS evaluations (dlm: %ld constrained)\n", nst, nfe, n_rhs);
  printf("max |P| at the outputs 0.1 ... 10 s: %.3e (level %.0e)\n", max_abs_P, level);
  status = (max_abs_P <= level && nst >= 100) ? 0 : 1;

done:
  CVodeFree(&cvode_mem);
  DLMFree(&dlm_mem); /* dlm: after CVodeFree */
  SUNNonlinSolFree(nls);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return status;
}
