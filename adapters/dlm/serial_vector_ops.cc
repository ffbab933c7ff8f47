// SPDX-License-Identifier: BSD-3-Clause
// Eigen versions of the serial-vector operations of a fixed ERKStep step.
#include "dlm/internal/serial_vector_ops.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

// Set for this file only by the CMake option DLM_EIGEN_VECTOR_OPS (CMakeLists.txt).
#ifndef DLM_EIGEN_VECTOR_OPS
#define DLM_EIGEN_VECTOR_OPS 0
#endif

namespace dlm {
namespace internal {
namespace {

using Map = Eigen::Map<Eigen::VectorXd>;

Map View(N_Vector v) { return Map(NV_DATA_S(v), NV_LENGTH_S(v)); }

void LinearSum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  View(z) = a * View(x) + b * View(y);
}

void Scale(sunrealtype c, N_Vector x, N_Vector z) { View(z) = c * View(x); }

void Const(sunrealtype c, N_Vector z) { View(z).setConstant(c); }

sunrealtype WSqrSumLocal(N_Vector x, N_Vector w) {
  return View(x).cwiseProduct(View(w)).squaredNorm();
}

sunrealtype WrmsNorm(N_Vector x, N_Vector w) {
  return std::sqrt(WSqrSumLocal(x, w) / static_cast<double>(NV_LENGTH_S(x)));
}

int LinearCombination(int nvec, sunrealtype* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  // Chunks small enough that the partial sum stays in L1 while the terms stream through.
  constexpr Eigen::Index kChunk = 512;
  const Eigen::Index n = NV_LENGTH_S(z);
  double* zd = NV_DATA_S(z);
  double buffer[kChunk];
  for (Eigen::Index start = 0; start < n; start += kChunk) {
    const Eigen::Index len = std::min(kChunk, n - start);
    Map sum(buffer, len);
    sum = c[0] * Map(NV_DATA_S(X[0]) + start, len);
    for (int k = 1; k < nvec; ++k) {
      if (c[k] != 0.0) sum += c[k] * Map(NV_DATA_S(X[k]) + start, len);
    }
    Map(zd + start, len) = sum;  // after all reads: z may be one of the X_k
  }
  return 0;
}

}  // namespace

bool EigenSerialOpsEnabled() { return DLM_EIGEN_VECTOR_OPS != 0; }

void UseEigenSerialOps(N_Vector v) {
  if (EigenSerialOpsEnabled()) InstallEigenSerialOps(v);
}

void InstallEigenSerialOps(N_Vector v) {
  v->ops->nvlinearsum = LinearSum;
  v->ops->nvscale = Scale;
  v->ops->nvconst = Const;
  v->ops->nvwsqrsumlocal = WSqrSumLocal;
  v->ops->nvwrmsnorm = WrmsNorm;
  v->ops->nvlinearcombination = LinearCombination;
}

}  // namespace internal
}  // namespace dlm
