// SPDX-License-Identifier: BSD-3-Clause
/* The planar pendulum (docs/problems.md §1: m = 1, l = 1, g = 9.8, from x = (1, 0) at rest,
 * t in [0, 10]) integrated by IDA as a user writes it by hand, in the conventions of SUNDIALS'
 * own mechanical example idasSlCrank_dns.c: the multipliers algebraic (IDASetId) and out of the
 * error test (IDASetSuppressAlg), the dense linear solver, IDA's own error weights
 * (IDASStolerances), and here an analytic Jacobian. Only SUNDIALS and libm: no dlm code.
 *
 *   index 2 (default):  x' - y = 0,          m y' - f - 2 x lam = 0,  2 x.y = 0
 *   --ggl:              x' - y - 2 x mu = 0,  (the same),              2 x.y = 0,  |x|^2 - l^2 = 0
 *
 * (f = (0, -m g); GGL is Gear-Gupta-Leimkuhler's stabilised index 2, mu = 0 along the solution,
 * with the absolute tolerance --mu-atol on mu: IDASVtolerances.)
 *
 * Usage: expert_ida_pendulum [--rtol R] [--atol A] [--ggl] [--mu-atol M]  (default 1e-6, rtol,
 * index 2, 1e3). Output: "key value" lines — IDA's counters, `seconds` (steady clock around the
 * IDASolve loop only) and `x_end` (the positions at t = 10, %.17g). The loop stops at the 10
 * output times t = k (IDA_NORMAL: interpolated), t = 10 being IDA's stop time. */
#define _POSIX_C_SOURCE 199309L
#include <ida/ida.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <time.h>

#if SUNDIALS_VERSION_MAJOR >= 7
#define NO_COMMUNICATOR SUN_COMM_NULL
#else
#define NO_COMMUNICATOR NULL
#endif

static const sunrealtype kMass = 1.0, kLength = 1.0, kGravity = 9.8, kEnd = 10.0;
static const int kOutputs = 10;

typedef struct {
  int ggl; /* 1: the GGL form, with mu in u[5] */
} Problem;

/* u = (x1, x2, y1, y2, lam[, mu]). */
static int Residual(sunrealtype t, N_Vector uu, N_Vector up, N_Vector rr, void* user_data) {
  const Problem* p = (const Problem*)user_data;
  const sunrealtype* u = N_VGetArrayPointer(uu);
  const sunrealtype* ud = N_VGetArrayPointer(up);
  sunrealtype* r = N_VGetArrayPointer(rr);
  const sunrealtype lam = u[4], mu = p->ggl ? u[5] : 0.0;
  (void)t;
  r[0] = ud[0] - u[2] - 2.0 * u[0] * mu;
  r[1] = ud[1] - u[3] - 2.0 * u[1] * mu;
  r[2] = kMass * ud[2] - 2.0 * u[0] * lam;
  r[3] = kMass * ud[3] + kMass * kGravity - 2.0 * u[1] * lam;
  r[4] = 2.0 * (u[0] * u[2] + u[1] * u[3]);
  if (p->ggl) r[5] = u[0] * u[0] + u[1] * u[1] - kLength * kLength;
  return 0;
}

/* J = dF/du + cj dF/du', column by column (IDA zeroes J before the call). */
static int Jacobian(sunrealtype t, sunrealtype cj, N_Vector uu, N_Vector up, N_Vector rr,
                    SUNMatrix J, void* user_data, N_Vector t1, N_Vector t2, N_Vector t3) {
  const Problem* p = (const Problem*)user_data;
  const sunrealtype* u = N_VGetArrayPointer(uu);
  const sunrealtype lam = u[4], mu = p->ggl ? u[5] : 0.0;
  sunrealtype* c;
  int i;
  (void)t, (void)up, (void)rr, (void)t1, (void)t2, (void)t3;
  for (i = 0; i < 2; ++i) {
    c = SUNDenseMatrix_Column(J, i); /* x_i */
    c[i] = cj - 2.0 * mu;
    c[2 + i] = -2.0 * lam;
    c[4] = 2.0 * u[2 + i];
    if (p->ggl) c[5] = 2.0 * u[i];
    c = SUNDenseMatrix_Column(J, 2 + i); /* y_i */
    c[i] = -1.0;
    c[2 + i] = kMass * cj;
    c[4] = 2.0 * u[i];
  }
  c = SUNDenseMatrix_Column(J, 4); /* lam */
  c[2] = -2.0 * u[0];
  c[3] = -2.0 * u[1];
  if (p->ggl) {
    c = SUNDenseMatrix_Column(J, 5); /* mu */
    c[0] = -2.0 * u[0];
    c[1] = -2.0 * u[1];
  }
  return 0;
}

static double Seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int Check(int flag, const char* call) {
  if (flag < 0) fprintf(stderr, "expert_ida_pendulum: %s failed with flag %d\n", call, flag);
  return flag < 0;
}

int main(int argc, char** argv) {
  Problem problem = {0};
  sunrealtype rtol = 1e-6, atol = -1.0, mu_atol = 1e3, t = 0.0, start, seconds;
  SUNContext ctx = NULL;
  N_Vector uu, up, id, atols;
  SUNMatrix A;
  SUNLinearSolver LS;
  void* mem;
  long steps = 0, residuals = 0, jacobians = 0, newton = 0, error_fails = 0, conv_fails = 0,
       setups = 0;
  int i, k, n, failed = 0;
  sunrealtype* u;
  sunrealtype* ud;

  for (i = 1; i < argc; ++i) {
    if (!strcmp(argv[i], "--ggl")) {
      problem.ggl = 1;
    } else if (i + 1 < argc && !strcmp(argv[i], "--rtol")) {
      rtol = atof(argv[++i]);
    } else if (i + 1 < argc && !strcmp(argv[i], "--atol")) {
      atol = atof(argv[++i]);
    } else if (i + 1 < argc && !strcmp(argv[i], "--mu-atol")) {
      mu_atol = atof(argv[++i]);
    } else {
      fprintf(stderr, "usage: %s [--rtol R] [--atol A] [--ggl] [--mu-atol M]\n", argv[0]);
      return 2;
    }
  }
  if (atol < 0.0) atol = rtol;
  if (!(rtol > 0.0) || !(atol > 0.0) || !(mu_atol > 0.0)) {
    fprintf(stderr, "expert_ida_pendulum: tolerances must be positive\n");
    return 2;
  }
  n = problem.ggl ? 6 : 5;

  if (SUNContext_Create(NO_COMMUNICATOR, &ctx) != 0) return 1;
  uu = N_VNew_Serial(n, ctx);
  up = N_VClone(uu);
  id = N_VClone(uu);
  atols = N_VClone(uu);
  /* Consistent start at rest: x = (l, 0), y = 0, lam = (m g x2 - m |y|^2) / (2 l^2) = 0,
   * y' = (f + 2 x lam) / m = (0, -g), mu = 0. */
  N_VConst(0.0, uu);
  N_VConst(0.0, up);
  u = N_VGetArrayPointer(uu);
  ud = N_VGetArrayPointer(up);
  u[0] = kLength;
  ud[3] = -kGravity;
  N_VConst(1.0, id);
  N_VConst(atol, atols);
  for (i = 4; i < n; ++i) N_VGetArrayPointer(id)[i] = 0.0; /* lam, mu: algebraic */
  if (problem.ggl) N_VGetArrayPointer(atols)[5] = mu_atol;

  mem = IDACreate(ctx);
  failed = Check(IDAInit(mem, Residual, 0.0, uu, up), "IDAInit");
  if (!failed && problem.ggl) {
    failed = Check(IDASVtolerances(mem, rtol, atols), "IDASVtolerances");
  } else if (!failed) {
    failed = Check(IDASStolerances(mem, rtol, atol), "IDASStolerances");
  }
  if (!failed) failed = Check(IDASetUserData(mem, &problem), "IDASetUserData");
  if (!failed) failed = Check(IDASetId(mem, id), "IDASetId");
  if (!failed) failed = Check(IDASetSuppressAlg(mem, SUNTRUE), "IDASetSuppressAlg");
  if (!failed) failed = Check(IDASetMaxNumSteps(mem, 500000), "IDASetMaxNumSteps");
  if (!failed) failed = Check(IDASetStopTime(mem, kEnd), "IDASetStopTime");
  A = SUNDenseMatrix(n, n, ctx);
  LS = SUNLinSol_Dense(uu, A, ctx);
  if (!failed) failed = Check(IDASetLinearSolver(mem, LS, A), "IDASetLinearSolver");
  if (!failed) failed = Check(IDASetJacFn(mem, Jacobian), "IDASetJacFn");

  start = Seconds();
  for (k = 1; k <= kOutputs && !failed; ++k) {
    failed = Check(IDASolve(mem, k * kEnd / kOutputs, &t, uu, up, IDA_NORMAL), "IDASolve");
  }
  seconds = Seconds() - start;

  IDAGetNumSteps(mem, &steps);
  IDAGetNumResEvals(mem, &residuals);
  IDAGetNumJacEvals(mem, &jacobians);
  IDAGetNumNonlinSolvIters(mem, &newton);
  IDAGetNumErrTestFails(mem, &error_fails);
  IDAGetNumNonlinSolvConvFails(mem, &conv_fails);
  IDAGetNumLinSolvSetups(mem, &setups);
  printf("problem pendulum\nformulation %s\nrtol %.17g\natol %.17g\n",
         problem.ggl ? "ggl" : "index2", rtol, atol);
  if (problem.ggl) printf("mu_atol %.17g\n", mu_atol);
  printf("status %s\nt %.17g\nsteps %ld\nresiduals %ld\njacobians %ld\nnewton_iterations %ld\n",
         failed ? "failed" : "ok", t, steps, residuals, jacobians, newton);
  printf("error_test_failures %ld\nconvergence_failures %ld\nlinear_setups %ld\n", error_fails,
         conv_fails, setups);
  printf("seconds %.9g\nx_end %.17g %.17g\n", seconds, u[0], u[1]);

  IDAFree(&mem);
  SUNLinSolFree(LS);
  SUNMatDestroy(A);
  N_VDestroy(uu);
  N_VDestroy(up);
  N_VDestroy(id);
  N_VDestroy(atols);
  SUNContext_Free(&ctx);
  return failed ? 1 : 0;
}
