// SPDX-License-Identifier: BSD-3-Clause
/* A hanging chain for the C examples and tests: `links` unit point masses joined by massless
 * rods of length 1, the first hanging from the origin, gravity g in −y. Positions
 * x = (p0x, p0y, p1x, p1y, …), n = 2·links, m = links distance constraints
 *
 *     P_0 = |p_0|² − 1,   P_i = |p_i − p_{i−1}|² − 1   (i ≥ 1),
 *
 * with C in compressed sparse rows: row 0 has the two columns of p_0, row i the four of p_{i−1}
 * and p_i (nnz = 4·links − 2). The mass is the identity (diagonal blocks of size 1). The
 * program's own RHS ChainFreeFall is the unconstrained motion x' = y, y' = (0, −g, 0, −g, …).
 * Header-only (static inline functions), valid C99 and C++. */
#ifndef DLM_EXAMPLES_C_CHAIN_MODEL_H_
#define DLM_EXAMPLES_C_CHAIN_MODEL_H_

#include <nvector/nvector_serial.h>
#include <sundials/sundials_types.h>

typedef struct {
  int links;
  sunrealtype g;
} ChainModel;

/* Number of nonzeros of C. */
static inline sunindextype ChainNnz(int links) { return (sunindextype)(4 * links - 2); }

/* The CSR pattern of C into row_ptr (links + 1) and col_idx (ChainNnz). */
static inline void ChainPattern(int links, sunindextype* row_ptr, sunindextype* col_idx) {
  sunindextype p = 0;
  int i, k;
  row_ptr[0] = 0;
  for (i = 0; i < links; ++i) {
    for (k = (i == 0 ? 2 : 0); k < 4; ++k) col_idx[p++] = (sunindextype)(2 * (i - 1) + k);
    row_ptr[i + 1] = p;
  }
}

/* Coordinate k (0: x, 1: y) of p_i − p_{i−1} (p_{−1} = 0). */
static inline sunrealtype ChainDiff(const sunrealtype* x, int i, int k) {
  return x[2 * i + k] - (i > 0 ? x[2 * (i - 1) + k] : 0.0);
}

static inline int ChainP(sunrealtype t, const sunrealtype* x, sunrealtype* P, void* user_data) {
  const ChainModel* chain = (const ChainModel*)user_data;
  int i;
  (void)t;
  for (i = 0; i < chain->links; ++i) {
    const sunrealtype dx = ChainDiff(x, i, 0), dy = ChainDiff(x, i, 1);
    P[i] = dx * dx + dy * dy - 1.0;
  }
  return 0;
}

/* C's values in the order of ChainPattern: ∂P_i/∂p_{i−1} = −2 d, ∂P_i/∂p_i = 2 d. */
static inline int ChainCvals(sunrealtype t, const sunrealtype* x, sunrealtype* values,
                             void* user_data) {
  const ChainModel* chain = (const ChainModel*)user_data;
  sunindextype p = 0;
  int i;
  (void)t;
  for (i = 0; i < chain->links; ++i) {
    const sunrealtype dx = ChainDiff(x, i, 0), dy = ChainDiff(x, i, 1);
    if (i > 0) {
      values[p++] = -2.0 * dx;
      values[p++] = -2.0 * dy;
    }
    values[p++] = 2.0 * dx;
    values[p++] = 2.0 * dy;
  }
  return 0;
}

/* Ċ y − ḋ = 2 |v_i − v_{i−1}|². */
static inline int ChainCdotY(sunrealtype t, const sunrealtype* x, const sunrealtype* y,
                             sunrealtype* a, void* user_data) {
  const ChainModel* chain = (const ChainModel*)user_data;
  int i;
  (void)t;
  (void)x;
  for (i = 0; i < chain->links; ++i) {
    const sunrealtype dx = ChainDiff(y, i, 0), dy = ChainDiff(y, i, 1);
    a[i] = 2.0 * (dx * dx + dy * dy);
  }
  return 0;
}

/* The unit masses: n diagonal blocks of size 1. */
static inline int ChainMassBlocks(sunrealtype t, const sunrealtype* x, sunrealtype* blocks,
                                  void* user_data) {
  const ChainModel* chain = (const ChainModel*)user_data;
  int i;
  (void)t;
  (void)x;
  for (i = 0; i < 2 * chain->links; ++i) blocks[i] = 1.0;
  return 0;
}

/* Gravity on every mass: B + F = (0, −g, 0, −g, …). */
static inline int ChainForces(sunrealtype t, const sunrealtype* x, const sunrealtype* y,
                              sunrealtype* f, void* user_data) {
  const ChainModel* chain = (const ChainModel*)user_data;
  int i;
  (void)t;
  (void)x;
  (void)y;
  for (i = 0; i < chain->links; ++i) {
    f[2 * i] = 0.0;
    f[2 * i + 1] = -chain->g;
  }
  return 0;
}

/* The program's own RHS (unit masses): x' = y, y' = (0, −g, …). user_data: the ChainModel. */
static inline int ChainFreeFall(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  const ChainModel* chain = (const ChainModel*)user_data;
  const sunrealtype* s = N_VGetArrayPointer(y);
  sunrealtype* d = N_VGetArrayPointer(ydot);
  const int n = 2 * chain->links;
  int i;
  (void)t;
  for (i = 0; i < n; ++i) d[i] = s[n + i];
  return ChainForces(t, s, s + n, d + n, user_data);
}

/* The start: the chain straight along +x, at rest (consistent). */
static inline void ChainStart(int links, sunrealtype* state) {
  int i;
  for (i = 0; i < 4 * links; ++i) state[i] = 0.0;
  for (i = 0; i < links; ++i) state[2 * i] = (sunrealtype)(i + 1);
}

#endif /* DLM_EXAMPLES_C_CHAIN_MODEL_H_ */
