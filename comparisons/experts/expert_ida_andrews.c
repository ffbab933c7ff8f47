// SPDX-License-Identifier: BSD-3-Clause
/* Andrews' squeezing mechanism (IVP Test Set "andrews", docs/problems.md §3; the collection's
 * parameters, consistent start at rest, t in [0, 0.03]) integrated by IDA as a user writes it by
 * hand, in the conventions of SUNDIALS' mechanical example idasSlCrank_dns.c: multipliers
 * algebraic (IDASetId) and out of the error test (IDASetSuppressAlg), the dense linear solver,
 * IDA's own error weights (IDASStolerances); here the residual computes every sine and cosine
 * once and the Jacobian is analytic. Only SUNDIALS and libm: no dlm code.
 *
 *   index 2 (default):  q' - v = 0,          M(q) v' - f(q, v) + G(q)^T lam = 0,  G(q) v = 0
 *   --ggl:              q' - v + G^T mu = 0,  (the same),  G v = 0,  g(q) = 0   (mu: --mu-atol)
 *
 * (the collection's signs, g the six loop constraints, G = dg/dq.) Usage: expert_ida_andrews
 * [--rtol R] [--atol A] [--ggl] [--mu-atol M] (default 1e-6, rtol, index 2, 1e3). Output: "key
 * value" lines — IDA's counters, `seconds` (steady clock around the IDASolve loop only) and
 * `x_end` (the seven angles at t = 0.03, %.17g); 10 outputs t = k 0.003, IDA_NORMAL, 0.03 the
 * stop time. */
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

/* The collection's parameters (SI units). */
static const double m1 = 0.04325, m2 = 0.00365, m3 = 0.02373, m4 = 0.00706, m5 = 0.07050,
                    m6 = 0.00706, m7 = 0.05498;
static const double xa = -0.06934, ya = -0.00227, xb = -0.03635, yb = 0.03273, xc = 0.014,
                    yc = 0.072;
static const double c0 = 4530.0;
static const double I1 = 2.194e-6, I2 = 4.410e-7, I3 = 5.255e-6, I4 = 5.667e-7, I5 = 1.169e-5,
                    I6 = 5.667e-7, I7 = 1.912e-5;
static const double d = 28e-3, da = 115e-4, e = 2e-2, ea = 1421e-5, rr = 7e-3, ra = 92e-5,
                    l0 = 7785e-5;
static const double ss = 35e-3, sa = 1874e-5, sb = 1043e-5, sc = 18e-3, sd = 2e-2, ta = 2308e-5,
                    tb = 916e-5;
static const double u = 4e-2, ua = 1228e-5, ub = 449e-5, zf = 2e-2, zt = 4e-2, fa = 1421e-5,
                    mom = 33e-3;
static const double kEnd = 0.03;
static const int kOutputs = 10;

typedef struct {
  int ggl; /* 1: the GGL form, with mu in u[20..25] */
} Problem;

/* The sines and cosines of one configuration, each computed once. */
typedef struct {
  double sb, cb, sT, cT, sg, cg, sP, cP, sd, cd, sO, cO, se, ce; /* of the seven angles */
  double sbT, cbT, sPd, cPd, sOe, cOe;                           /* of b+T, P+d, O+e */
} Trig;

static Trig MakeTrig(const double* q) {
  Trig t;
  t.sb = sin(q[0]), t.cb = cos(q[0]), t.sT = sin(q[1]), t.cT = cos(q[1]);
  t.sg = sin(q[2]), t.cg = cos(q[2]), t.sP = sin(q[3]), t.cP = cos(q[3]);
  t.sd = sin(q[4]), t.cd = cos(q[4]), t.sO = sin(q[5]), t.cO = cos(q[5]);
  t.se = sin(q[6]), t.ce = cos(q[6]);
  t.sbT = t.sb * t.cT + t.cb * t.sT, t.cbT = t.cb * t.cT - t.sb * t.sT;
  t.sPd = t.sP * t.cd + t.cP * t.sd, t.cPd = t.cP * t.cd - t.sP * t.sd;
  t.sOe = t.sO * t.ce + t.cO * t.se, t.cOe = t.cO * t.ce - t.sO * t.se;
  return t;
}

/* G = dg/dq (6 x 7, row-major into G[r][k]). */
static void ConstraintJacobian(const Trig* t, double G[6][7]) {
  const double gx_b = -rr * t->sb + d * t->sbT, gx_T = d * t->sbT;
  const double gy_b = rr * t->cb - d * t->cbT, gy_T = -d * t->cbT;
  int r, k;
  for (r = 0; r < 6; ++r)
    for (k = 0; k < 7; ++k) G[r][k] = 0.0;
  for (r = 0; r < 6; r += 2) {
    G[r][0] = gx_b, G[r][1] = gx_T;
    G[r + 1][0] = gy_b, G[r + 1][1] = gy_T;
  }
  G[0][2] = -ss * t->cg;
  G[1][2] = -ss * t->sg;
  G[2][3] = -e * t->cPd, G[2][4] = -e * t->cPd + zt * t->sd;
  G[3][3] = -e * t->sPd, G[3][4] = -e * t->sPd - zt * t->cd;
  G[4][5] = zf * t->sOe, G[4][6] = zf * t->sOe - u * t->ce;
  G[5][5] = -zf * t->cOe, G[5][6] = -zf * t->cOe - u * t->se;
}

/* The spring on body 3: f3 = F S with F = -c0 (L - l0)/L and S = dL/dgamma L; dS/dgamma too. */
static void Spring(const Trig* t, double* F, double* S, double* dF, double* dS) {
  const double xd = sd * t->cg + sc * t->sg + xb, yd = sd * t->sg - sc * t->cg + yb;
  const double xd1 = -sd * t->sg + sc * t->cg, yd1 = sd * t->cg + sc * t->sg; /* d/dgamma */
  const double dx = xd - xc, dy = yd - yc;
  const double L = sqrt(dx * dx + dy * dy);
  *F = -c0 * (L - l0) / L;
  *S = dx * xd1 + dy * yd1;
  *dS = xd1 * xd1 + yd1 * yd1 - dx * (xd - xb) - dy * (yd - yb);
  *dF = -c0 * l0 * (*S) / (L * L * L);
}

/* u = (q[7], v[7], lam[6] [, mu[6]]). */
static int Residual(sunrealtype tres, N_Vector uu, N_Vector up, N_Vector rr_vec, void* data) {
  const Problem* p = (const Problem*)data;
  const double* q = N_VGetArrayPointer(uu);
  const double* v = q + 7;
  const double* lam = q + 14;
  const double* mu = q + 20;
  const double* qd = N_VGetArrayPointer(up);
  const double* a = qd + 7;
  double* res = N_VGetArrayPointer(rr_vec);
  const Trig t = MakeTrig(q);
  const double eea = e - ea, zffa = zf - fa;
  double G[6][7], M00, M01, M11, M22, M33, M34, M44, M55, M56, M66, f[7], F, S, dF, dS;
  int r, k;
  (void)tres;
  ConstraintJacobian(&t, G);
  M00 = m1 * ra * ra + m2 * (rr * rr - 2.0 * da * rr * t.cT + da * da) + I1 + I2;
  M01 = m2 * (da * da - da * rr * t.cT) + I2;
  M11 = m2 * da * da + I2;
  M22 = m3 * (sa * sa + sb * sb) + I3;
  M33 = m4 * eea * eea + I4;
  M34 = m4 * (eea * eea + zt * eea * t.sP) + I4;
  M44 = m4 * (zt * zt + 2.0 * zt * eea * t.sP + eea * eea) + m5 * (ta * ta + tb * tb) + I4 + I5;
  M55 = m6 * zffa * zffa + I6;
  M56 = m6 * (zffa * zffa - u * zffa * t.sO) + I6;
  M66 = m6 * (zffa * zffa - 2.0 * u * zffa * t.sO + u * u) + m7 * (ua * ua + ub * ub) + I6 + I7;
  Spring(&t, &F, &S, &dF, &dS);
  f[0] = mom - m2 * da * rr * v[1] * (v[1] + 2.0 * v[0]) * t.sT;
  f[1] = m2 * da * rr * v[0] * v[0] * t.sT;
  f[2] = F * S;
  f[3] = m4 * zt * eea * v[4] * v[4] * t.cP;
  f[4] = -m4 * zt * eea * v[3] * (v[3] + 2.0 * v[4]) * t.cP;
  f[5] = -m6 * u * zffa * v[6] * v[6] * t.cO;
  f[6] = m6 * u * zffa * v[5] * (v[5] + 2.0 * v[6]) * t.cO;
  res[7] = M00 * a[0] + M01 * a[1] - f[0];
  res[8] = M01 * a[0] + M11 * a[1] - f[1];
  res[9] = M22 * a[2] - f[2];
  res[10] = M33 * a[3] + M34 * a[4] - f[3];
  res[11] = M34 * a[3] + M44 * a[4] - f[4];
  res[12] = M55 * a[5] + M56 * a[6] - f[5];
  res[13] = M56 * a[5] + M66 * a[6] - f[6];
  for (k = 0; k < 7; ++k) {
    double lam_term = 0.0, mu_term = 0.0;
    for (r = 0; r < 6; ++r) {
      lam_term += G[r][k] * lam[r];
      if (p->ggl) mu_term += G[r][k] * mu[r];
    }
    res[k] = qd[k] - v[k] + mu_term;
    res[7 + k] += lam_term;
  }
  for (r = 0; r < 6; ++r) {
    double Gv = 0.0;
    for (k = 0; k < 7; ++k) Gv += G[r][k] * v[k];
    res[14 + r] = Gv;
  }
  if (p->ggl) {
    const double gx = rr * t.cb - d * t.cbT, gy = rr * t.sb - d * t.sbT;
    res[20] = gx - ss * t.sg - xb;
    res[21] = gy + ss * t.cg - yb;
    res[22] = gx - e * t.sPd - zt * t.cd - xa;
    res[23] = gy + e * t.cPd - zt * t.sd - ya;
    res[24] = gx - zf * t.cOe - u * t.se - xa;
    res[25] = gy - zf * t.sOe + u * t.ce - ya;
  }
  return 0;
}

/* H(w) = d(G^T w)/dq = sum_r w_r d^2 g_r/dq^2 (symmetric 7 x 7), added into J's rows row0 .. */
static void AddConstraintHessian(const Trig* t, const double* w, SUNMatrix J, int row0) {
  const double wx = w[0] + w[2] + w[4], wy = w[1] + w[3] + w[5]; /* rows with gx, gy */
  const double bb = wx * (-rr * t->cb + d * t->cbT) + wy * (-rr * t->sb + d * t->sbT);
  const double bT = wx * d * t->cbT + wy * d * t->sbT;
  const double gg = w[0] * ss * t->sg - w[1] * ss * t->cg;
  const double PP = w[2] * e * t->sPd - w[3] * e * t->cPd;
  const double dd = PP + w[2] * zt * t->cd + w[3] * zt * t->sd;
  const double OO = w[4] * zf * t->cOe + w[5] * zf * t->sOe;
  const double ee = OO + w[4] * u * t->se - w[5] * u * t->ce;
  SM_ELEMENT_D(J, row0 + 0, 0) += bb;
  SM_ELEMENT_D(J, row0 + 0, 1) += bT;
  SM_ELEMENT_D(J, row0 + 1, 0) += bT;
  SM_ELEMENT_D(J, row0 + 1, 1) += bT;
  SM_ELEMENT_D(J, row0 + 2, 2) += gg;
  SM_ELEMENT_D(J, row0 + 3, 3) += PP;
  SM_ELEMENT_D(J, row0 + 3, 4) += PP;
  SM_ELEMENT_D(J, row0 + 4, 3) += PP;
  SM_ELEMENT_D(J, row0 + 4, 4) += dd;
  SM_ELEMENT_D(J, row0 + 5, 5) += OO;
  SM_ELEMENT_D(J, row0 + 5, 6) += OO;
  SM_ELEMENT_D(J, row0 + 6, 5) += OO;
  SM_ELEMENT_D(J, row0 + 6, 6) += ee;
}

/* J = dF/du + cj dF/du' (IDA zeroes J before the call). */
static int Jacobian(sunrealtype tres, sunrealtype cj, N_Vector uu, N_Vector up, N_Vector res,
                    SUNMatrix J, void* data, N_Vector t1, N_Vector t2, N_Vector t3) {
  const Problem* p = (const Problem*)data;
  const double* q = N_VGetArrayPointer(uu);
  const double* v = q + 7;
  const double* a = N_VGetArrayPointer(up) + 7;
  const Trig t = MakeTrig(q);
  const double eea = e - ea, zffa = zf - fa, k2 = m2 * da * rr, k4 = m4 * zt * eea,
               k6 = m6 * u * zffa;
  double G[6][7], F, S, dF, dS;
  int r, k;
  (void)tres, (void)res, (void)t1, (void)t2, (void)t3;
  ConstraintJacobian(&t, G);
  Spring(&t, &F, &S, &dF, &dS);
  for (k = 0; k < 7; ++k) {
    SM_ELEMENT_D(J, k, k) = cj;       /* q' */
    SM_ELEMENT_D(J, k, 7 + k) = -1.0; /* -v */
    for (r = 0; r < 6; ++r) {
      SM_ELEMENT_D(J, 7 + k, 14 + r) = G[r][k];         /* G^T lam */
      if (p->ggl) SM_ELEMENT_D(J, k, 20 + r) = G[r][k]; /* G^T mu */
      SM_ELEMENT_D(J, 14 + r, 7 + k) = G[r][k];         /* G v, d/dv */
      if (p->ggl) SM_ELEMENT_D(J, 20 + r, k) = G[r][k]; /* g, d/dq */
    }
  }
  /* cj M (the mass rows), d(M a)/dq - df/dq and -df/dv. */
  SM_ELEMENT_D(J, 7, 7) =
      cj * (m1 * ra * ra + m2 * (rr * rr - 2.0 * da * rr * t.cT + da * da) + I1 + I2);
  SM_ELEMENT_D(J, 7, 8) = SM_ELEMENT_D(J, 8, 7) = cj * (m2 * (da * da - da * rr * t.cT) + I2);
  SM_ELEMENT_D(J, 8, 8) = cj * (m2 * da * da + I2);
  SM_ELEMENT_D(J, 9, 9) = cj * (m3 * (sa * sa + sb * sb) + I3);
  SM_ELEMENT_D(J, 10, 10) = cj * (m4 * eea * eea + I4);
  SM_ELEMENT_D(J, 10, 11) = SM_ELEMENT_D(J, 11, 10) =
      cj * (m4 * (eea * eea + zt * eea * t.sP) + I4);
  SM_ELEMENT_D(J, 11, 11) = cj * (m4 * (zt * zt + 2.0 * zt * eea * t.sP + eea * eea) +
                                  m5 * (ta * ta + tb * tb) + I4 + I5);
  SM_ELEMENT_D(J, 12, 12) = cj * (m6 * zffa * zffa + I6);
  SM_ELEMENT_D(J, 12, 13) = SM_ELEMENT_D(J, 13, 12) =
      cj * (m6 * (zffa * zffa - u * zffa * t.sO) + I6);
  SM_ELEMENT_D(J, 13, 13) = cj * (m6 * (zffa * zffa - 2.0 * u * zffa * t.sO + u * u) +
                                  m7 * (ua * ua + ub * ub) + I6 + I7);
  /* Theta: M00, M01 and f0, f1. */
  SM_ELEMENT_D(J, 7, 1) = k2 * t.sT * (2.0 * a[0] + a[1]) + k2 * v[1] * (v[1] + 2.0 * v[0]) * t.cT;
  SM_ELEMENT_D(J, 8, 1) = k2 * t.sT * a[0] - k2 * v[0] * v[0] * t.cT;
  SM_ELEMENT_D(J, 7, 7) += 2.0 * k2 * v[1] * t.sT;
  SM_ELEMENT_D(J, 7, 8) += k2 * (2.0 * v[1] + 2.0 * v[0]) * t.sT;
  SM_ELEMENT_D(J, 8, 7) -= 2.0 * k2 * v[0] * t.sT;
  /* gamma: the spring. */
  SM_ELEMENT_D(J, 9, 2) = -(dF * S + F * dS);
  /* Phi: M34, M44 and f3, f4. */
  SM_ELEMENT_D(J, 10, 3) = k4 * t.cP * a[4] + k4 * v[4] * v[4] * t.sP;
  SM_ELEMENT_D(J, 11, 3) = k4 * t.cP * (a[3] + 2.0 * a[4]) - k4 * v[3] * (v[3] + 2.0 * v[4]) * t.sP;
  SM_ELEMENT_D(J, 10, 11) -= 2.0 * k4 * v[4] * t.cP;
  SM_ELEMENT_D(J, 11, 10) += k4 * (2.0 * v[3] + 2.0 * v[4]) * t.cP;
  SM_ELEMENT_D(J, 11, 11) += 2.0 * k4 * v[3] * t.cP;
  /* Omega: M56, M66 and f5, f6. */
  SM_ELEMENT_D(J, 12, 5) = -k6 * t.cO * a[6] - k6 * v[6] * v[6] * t.sO;
  SM_ELEMENT_D(J, 13, 5) =
      -k6 * t.cO * (a[5] + 2.0 * a[6]) + k6 * v[5] * (v[5] + 2.0 * v[6]) * t.sO;
  SM_ELEMENT_D(J, 12, 13) += 2.0 * k6 * v[6] * t.cO;
  SM_ELEMENT_D(J, 13, 12) -= k6 * (2.0 * v[5] + 2.0 * v[6]) * t.cO;
  SM_ELEMENT_D(J, 13, 13) -= 2.0 * k6 * v[5] * t.cO;
  /* d(G^T lam)/dq, d(G^T mu)/dq and d(G v)/dq. */
  AddConstraintHessian(&t, q + 14, J, 7);
  if (p->ggl) AddConstraintHessian(&t, q + 20, J, 0);
  {
    const double wbT = v[0] + v[1];
    const double gx_b = -rr * t.cb * v[0] + d * t.cbT * wbT, gx_T = d * t.cbT * wbT;
    const double gy_b = -rr * t.sb * v[0] + d * t.sbT * wbT, gy_T = d * t.sbT * wbT;
    const double wPd = v[3] + v[4], wOe = v[5] + v[6];
    for (r = 0; r < 6; r += 2) {
      SM_ELEMENT_D(J, 14 + r, 0) = gx_b, SM_ELEMENT_D(J, 14 + r, 1) = gx_T;
      SM_ELEMENT_D(J, 15 + r, 0) = gy_b, SM_ELEMENT_D(J, 15 + r, 1) = gy_T;
    }
    SM_ELEMENT_D(J, 14, 2) = ss * t.sg * v[2];
    SM_ELEMENT_D(J, 15, 2) = -ss * t.cg * v[2];
    SM_ELEMENT_D(J, 16, 3) = e * t.sPd * wPd;
    SM_ELEMENT_D(J, 16, 4) = e * t.sPd * wPd + zt * t.cd * v[4];
    SM_ELEMENT_D(J, 17, 3) = -e * t.cPd * wPd;
    SM_ELEMENT_D(J, 17, 4) = -e * t.cPd * wPd + zt * t.sd * v[4];
    SM_ELEMENT_D(J, 18, 5) = zf * t.cOe * wOe;
    SM_ELEMENT_D(J, 18, 6) = zf * t.cOe * wOe + u * t.se * v[6];
    SM_ELEMENT_D(J, 19, 5) = zf * t.sOe * wOe;
    SM_ELEMENT_D(J, 19, 6) = zf * t.sOe * wOe - u * t.ce * v[6];
  }
  return 0;
}

static double Seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int Check(int flag, const char* call) {
  if (flag < 0) fprintf(stderr, "expert_ida_andrews: %s failed with flag %d\n", call, flag);
  return flag < 0;
}

int main(int argc, char** argv) {
  /* The collection's consistent start: q0, q'' (0) and lam (0) (its signs). */
  static const double q0[7] = {
      -0.0617138900142764496358948458001, 0.0,
      0.455279819163070380255912382449,   0.222668390165885884674473185609,
      0.487364979543842550225598953530,   -0.222668390165885884674473185609,
      1.23054744454982119249735015568};
  static const double a0[7] = {
      14222.4439199541138705911625887, -10666.8329399655854029433719415, 0.0, 0.0, 0.0, 0.0, 0.0};
  static const double lam0[6] = {
      98.5668703962410896057654982170, -6.12268834425566265503114393122, 0.0, 0.0, 0.0, 0.0};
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
  sunrealtype* uv;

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
    fprintf(stderr, "expert_ida_andrews: tolerances must be positive\n");
    return 2;
  }
  n = problem.ggl ? 26 : 20;

  if (SUNContext_Create(NO_COMMUNICATOR, &ctx) != 0) return 1;
  uu = N_VNew_Serial(n, ctx);
  up = N_VClone(uu);
  id = N_VClone(uu);
  atols = N_VClone(uu);
  N_VConst(0.0, uu);
  N_VConst(0.0, up);
  uv = N_VGetArrayPointer(uu);
  for (k = 0; k < 7; ++k) uv[k] = q0[k], N_VGetArrayPointer(up)[7 + k] = a0[k];
  for (k = 0; k < 6; ++k) uv[14 + k] = lam0[k];
  N_VConst(1.0, id);
  N_VConst(atol, atols);
  for (i = 14; i < n; ++i) N_VGetArrayPointer(id)[i] = 0.0; /* lam, mu: algebraic */
  for (i = 20; i < n; ++i) N_VGetArrayPointer(atols)[i] = mu_atol;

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
  printf("problem andrews\nformulation %s\nrtol %.17g\natol %.17g\n",
         problem.ggl ? "ggl" : "index2", rtol, atol);
  if (problem.ggl) printf("mu_atol %.17g\n", mu_atol);
  printf("status %s\nt %.17g\nsteps %ld\nresiduals %ld\njacobians %ld\nnewton_iterations %ld\n",
         failed ? "failed" : "ok", t, steps, residuals, jacobians, newton);
  printf("error_test_failures %ld\nconvergence_failures %ld\nlinear_setups %ld\n", error_fails,
         conv_fails, setups);
  printf("seconds %.9g\nx_end", seconds);
  for (k = 0; k < 7; ++k) printf(" %.17g", uv[k]);
  printf("\n");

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
