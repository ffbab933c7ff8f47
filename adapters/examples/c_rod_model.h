// SPDX-License-Identifier: BSD-3-Clause
/* The pendulum of the C examples: a unit point mass in free fall (the program's own RHS) and
 * the rod constraint P = |x|² − l² = 0 given to dlm. Header-only (static inline functions), C99. */
#ifndef DLM_EXAMPLES_C_ROD_MODEL_H_
#define DLM_EXAMPLES_C_ROD_MODEL_H_

#include <dlm/dlm_c.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <sundials/sundials_types.h>

/* The program's own data: gravity, and the steps its post-process function counted. */
typedef struct {
  sunrealtype g;
  long steps;
} FreeFall;

/* The program's own RHS: free fall ẋ = y, ẏ = (0, −g) (unit mass). */
static inline int FreeFallRhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  const FreeFall* p = (const FreeFall*)user_data;
  const sunrealtype* s = N_VGetArrayPointer(y);
  sunrealtype* d = N_VGetArrayPointer(ydot);
  (void)t;
  d[0] = s[2];
  d[1] = s[3];
  d[2] = 0.0;
  d[3] = -p->g;
  return 0;
}

/* The program's post-process-step function: counts the steps. */
static inline int CountSteps(sunrealtype t, N_Vector y, void* user_data) {
  (void)t;
  (void)y;
  ++((FreeFall*)user_data)->steps;
  return 0;
}

/* dlm: the rod of length l (its address is dlm's user data). P = x₁² + x₂² − l². */
static inline int RodP(sunrealtype t, const sunrealtype* x, sunrealtype* P, void* user_data) {
  const sunrealtype l = *(const sunrealtype*)user_data;
  (void)t;
  P[0] = x[0] * x[0] + x[1] * x[1] - l * l;
  return 0;
}
/* C = ∂P/∂x = (2x₁, 2x₂), 1×2 (column-major is the same as row-major here). */
static inline int RodC(sunrealtype t, const sunrealtype* x, sunrealtype* C, void* user_data) {
  (void)t;
  (void)user_data;
  C[0] = 2.0 * x[0];
  C[1] = 2.0 * x[1];
  return 0;
}
/* Ċ y − ḋ = 2 (y₁² + y₂²). */
static inline int RodCdotY(sunrealtype t, const sunrealtype* x, const sunrealtype* y,
                           sunrealtype* a, void* user_data) {
  (void)t;
  (void)x;
  (void)user_data;
  a[0] = 2.0 * (y[0] * y[0] + y[1] * y[1]);
  return 0;
}

/* dlm: a new dlm memory (*dlm_mem) for the rod of length *l: 2 coordinates, 1 constraint, its
 * P, C and Ċ y − ḋ above, l as dlm's user data. Returns DLM_SUCCESS or the first failing call's
 * flag (DLMGetLastErrorMessage(*dlm_mem) says why). */
static inline int RodCreate(sunrealtype* l, void** dlm_mem) {
  int flag = DLMCreate(2, 1, dlm_mem);
  if (flag == DLM_SUCCESS) flag = DLMSetUserData(*dlm_mem, l);
  if (flag == DLM_SUCCESS) flag = DLMSetConstraintFn(*dlm_mem, RodP);
  if (flag == DLM_SUCCESS) flag = DLMSetJacobianFn(*dlm_mem, RodC);
  if (flag == DLM_SUCCESS) flag = DLMSetAccelerationTermFn(*dlm_mem, RodCdotY);
  return flag;
}

/* dlm: |P| and |C y| at output k (time t, state y), printed for the first two outputs and the
 * last one (k == last); the largest |P| so far is kept in *max_abs_P. */
static inline void RodOutput(void* dlm_mem, int k, int last, sunrealtype t, N_Vector y,
                             sunrealtype* max_abs_P) {
  sunrealtype abs_P = 0.0, abs_V = 0.0;
  DLMComputeViolations(dlm_mem, t, y, &abs_P, &abs_V);
  if (abs_P > *max_abs_P) *max_abs_P = abs_P;
  if (k <= 2 || k == last) printf("t = %4.1f  |P| = %.3e  |C y| = %.3e\n", t, abs_P, abs_V);
}

#endif /* DLM_EXAMPLES_C_ROD_MODEL_H_ */
