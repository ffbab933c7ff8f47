// SPDX-License-Identifier: BSD-3-Clause
/* A CVODE program in the style of SUNDIALS' examples — BDF with Newton and the dense linear
 * solver and the program's own Jacobian of its (unconstrained) free fall, or with the argument
 * "adams" Adams with the fixed-point solver; a loop over tolerances 1e-3 … 1e-10 that
 * re-initialises the memory for each run, a stop time at every output, the statistics getters
 * and the error against a reference at the end — that gets the pendulum's rod constraint
 * P = |x|² − 1 = 0 through dlm's C API (the lines marked "dlm"): DLMCVodeInit in place of
 * CVodeInit, DLMCVodeReInit in place of CVodeReInit, nothing else.
 *
 *     c_cvode_tolerance_loop_example [bdf | adams]
 *
 * The reference is the angle form θ'' = −g cos θ, x = (cos θ, sin θ), integrated by CVODE alone
 * at rtol 1e-12. Exits non-zero when a run fails, or when |P| or |C y| at an output exceeds
 * 100 rtol (BDF ends every step on the constraints to the nonlinear solver's tolerance, Adams
 * stays at the level of its local error: docs/method.md "At an implicit corrector"). */
#include <cvode/cvode.h>
#include <dlm/dlm_c.h> /* dlm */
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <string.h>

#include "c_rod_model.h" /* the program's free fall, and the rod for dlm */

#define T_FINAL 10.0
#define N_OUT 10

/* The program's Jacobian of its free fall x' = y, y' = (0, -g): constant. */
static int FreeFallJac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user_data,
                       N_Vector tmp1, N_Vector tmp2, N_Vector tmp3) {
  (void)t, (void)y, (void)fy, (void)user_data, (void)tmp1, (void)tmp2, (void)tmp3;
  SUNMatZero(J);
  SM_ELEMENT_D(J, 0, 2) = 1.0;
  SM_ELEMENT_D(J, 1, 3) = 1.0;
  return 0;
}

/* The reference: theta' = omega, omega' = -g cos(theta). */
static int AngleRhs(sunrealtype t, N_Vector u, N_Vector udot, void* user_data) {
  const sunrealtype g = ((const FreeFall*)user_data)->g;
  const sunrealtype* s = N_VGetArrayPointer(u);
  sunrealtype* d = N_VGetArrayPointer(udot);
  (void)t;
  d[0] = s[1];
  d[1] = -g * cos(s[0]);
  return 0;
}

static int Reference(SUNContext ctx, FreeFall* user, sunrealtype ref[4]) {
  N_Vector u = N_VNew_Serial(2, ctx);
  void* mem = CVodeCreate(CV_ADAMS, ctx);
  SUNNonlinearSolver NLS = SUNNonlinSol_FixedPoint(u, 0, ctx);
  sunrealtype t = 0.0;
  int flag;
  N_VConst(0.0, u);
  flag = CVodeInit(mem, AngleRhs, 0.0, u);
  if (flag == CV_SUCCESS) flag = CVodeSetNonlinearSolver(mem, NLS);
  if (flag == CV_SUCCESS) flag = CVodeSetUserData(mem, user);
  if (flag == CV_SUCCESS) flag = CVodeSStolerances(mem, 1e-12, 1e-14);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(mem, 1000000);
  if (flag == CV_SUCCESS) flag = CVodeSetStopTime(mem, T_FINAL);
  if (flag == CV_SUCCESS) flag = CVode(mem, T_FINAL, u, &t, CV_NORMAL);
  if (flag >= 0) {
    const sunrealtype th = N_VGetArrayPointer(u)[0], om = N_VGetArrayPointer(u)[1];
    ref[0] = cos(th), ref[1] = sin(th), ref[2] = -om * sin(th), ref[3] = om * cos(th);
  }
  CVodeFree(&mem);
  SUNNonlinSolFree(NLS);
  N_VDestroy(u);
  return flag < 0 ? 1 : 0;
}

int main(int argc, char** argv) {
  const int adams = argc > 1 && strcmp(argv[1], "adams") == 0;
  sunrealtype l = 1.0;
  FreeFall user = {9.81, 0};
  SUNContext ctx = NULL;
  N_Vector y = NULL;
  SUNMatrix A = NULL;
  SUNLinearSolver LS = NULL;
  SUNNonlinearSolver NLS = NULL;
  void* cvode_mem = NULL;
  void* dlm_mem = NULL; /* dlm */
  sunrealtype ref[4], rtol, t;
  int status = 0, run, k, flag;

  if (SUNContext_Create(DLM_SUN_COMM_NULL, &ctx) != 0) return 1;
  if (Reference(ctx, &user, ref) != 0) return 1;
  y = N_VNew_Serial(4, ctx);
  if (adams) {
    NLS = SUNNonlinSol_FixedPoint(y, 0, ctx);
  } else {
    A = SUNDenseMatrix(4, 4, ctx);
    LS = SUNLinSol_Dense(y, A, ctx);
  }
  cvode_mem = CVodeCreate(adams ? CV_ADAMS : CV_BDF, ctx);
  flag = RodCreate(&l, &dlm_mem); /* dlm: DLMCreate and the rod's P, C, Ċ y − ḋ */
  if (flag != DLM_SUCCESS) {
    fprintf(stderr, "dlm: %s\n", DLMGetLastErrorMessage(dlm_mem));
    return 1;
  }

  printf(adams ? "CVODE Adams + fixed point with dlm\n"
               : "CVODE BDF + Newton (dense, the program's Jacobian of its free fall) with dlm\n");
  printf("   rtol    steps  rhs   setups  jacs  netf  ncf |  max|P|   max|Cy|  | x error   "
         "y error\n");
  for (run = 0, rtol = 1e-3; run < 8; ++run, rtol /= 10.0) {
    sunrealtype* s = N_VGetArrayPointer(y);
    sunrealtype max_P = 0.0, max_V = 0.0, dx = 0.0, dy = 0.0;
    long nst = 0, nfe = 0, nsetups = 0, nje = 0, netf = 0, ncfn = 0;
    s[0] = 1.0, s[1] = 0.0, s[2] = 0.0, s[3] = 0.0; /* horizontal, at rest */
    t = 0.0;
    if (run == 0) {
      /* dlm: instead of CVodeInit(cvode_mem, FreeFallRhs, 0.0, y) */
      flag = DLMCVodeInit(dlm_mem, cvode_mem, FreeFallRhs, &user, 0.0, y);
      if (flag == DLM_SUCCESS && adams) {
        CVodeSetNonlinearSolver(cvode_mem, NLS);
      } else if (flag == DLM_SUCCESS) {
        CVodeSetLinearSolver(cvode_mem, LS, A);
        CVodeSetJacFn(cvode_mem, FreeFallJac);
      }
      CVodeSetMaxNumSteps(cvode_mem, 100000);
    } else {
      flag = DLMCVodeReInit(dlm_mem, cvode_mem, 0.0, y); /* dlm: instead of CVodeReInit */
    }
    if (flag != DLM_SUCCESS) {
      fprintf(stderr, "dlm: %s\n", DLMGetLastErrorMessage(dlm_mem));
      status = 1;
      break;
    }
    CVodeSStolerances(cvode_mem, rtol, rtol);
    for (k = 1; k <= N_OUT; ++k) {
      const sunrealtype tout = T_FINAL * k / N_OUT;
      sunrealtype abs_P = 0.0, abs_V = 0.0;
      CVodeSetStopTime(cvode_mem, tout);
      flag = CVode(cvode_mem, tout, y, &t, CV_NORMAL);
      if (flag < 0) {
        fprintf(stderr, "rtol %.0e: CVode failed at t = %g (flag %d): %s\n", rtol, t, flag,
                DLMGetLastErrorMessage(dlm_mem));
        status = 1;
        break;
      }
      DLMComputeViolations(dlm_mem, t, y, &abs_P, &abs_V); /* dlm */
      if (abs_P > max_P) max_P = abs_P;
      if (abs_V > max_V) max_V = abs_V;
    }
    if (flag < 0) continue;
    CVodeGetNumSteps(cvode_mem, &nst);
    CVodeGetNumRhsEvals(cvode_mem, &nfe);
    if (!adams) {
      CVodeGetNumLinSolvSetups(cvode_mem, &nsetups);
      CVodeGetNumJacEvals(cvode_mem, &nje);
    }
    CVodeGetNumErrTestFails(cvode_mem, &netf);
    CVodeGetNumNonlinSolvConvFails(cvode_mem, &ncfn);
    dx = fmax(fabs(s[0] - ref[0]), fabs(s[1] - ref[1]));
    dy = fmax(fabs(s[2] - ref[2]), fabs(s[3] - ref[3]));
    printf("  %.0e  %6ld %6ld %5ld %5ld %5ld %4ld | %.2e  %.2e | %.2e  %.2e\n", rtol, nst, nfe,
           nsetups, nje, netf, ncfn, max_P, max_V, dx, dy);
    if (max_P > 100.0 * rtol || max_V > 100.0 * rtol) status = 1;
  }

  CVodeFree(&cvode_mem);
  DLMFree(&dlm_mem); /* dlm: after CVodeFree */
  if (NLS != NULL) SUNNonlinSolFree(NLS);
  if (LS != NULL) SUNLinSolFree(LS);
  if (A != NULL) SUNMatDestroy(A);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return status;
}
