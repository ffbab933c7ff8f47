// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Eigen implementations of the SUNDIALS serial-vector operations that ERKStep calls in every
/// fixed step, installed into an N_Vector's operation table (the documented way to customise a
/// vector, SUNDIALS 6.4.1 user guide "Description of the NVECTOR modules"). Why they exist, and
/// the measurement behind the default: docs/notes/vector_ops.md. They compute the same
/// quantities with Eigen:
///
///     linearsum          z = a x + b y
///     scale, const       z = c x,  z = c
///     wsqrsumlocal       Σ (x_i w_i)²,   wrmsnorm = sqrt(Σ (x_i w_i)² / N)
///     linearcombination  z = Σ_k c_k X_k, in one pass through cache-sized chunks (SUNDIALS'
///                        serial version makes one pass per term; z may alias an X_k). Terms
///                        k ≥ 1 with c_k = 0 are skipped (rk4's tableau has three): the result
///                        differs from SUNDIALS' only when such an X_k holds Inf or NaN
#ifndef DLM_SERIAL_VECTOR_OPS_H_
#define DLM_SERIAL_VECTOR_OPS_H_

#include <nvector/nvector_serial.h>

namespace dlm {
namespace internal {

/// True when the build replaces the operations (the CMake option DLM_EIGEN_VECTOR_OPS; the
/// measurement behind its default is in docs/notes/vector_ops.md).
bool EigenSerialOpsEnabled();

/// What every driver and baseline calls on its state vector: InstallEigenSerialOps(v) when
/// EigenSerialOpsEnabled(), otherwise nothing (SUNDIALS' own serial operations stay).
void UseEigenSerialOps(N_Vector v);

/// Replaces the operations listed above in v's operation table (clones made afterwards, such
/// as ERKStep's work vectors, copy the table), whatever the build option says (tests compare
/// both). v must be a serial vector (N_VNew_Serial).
void InstallEigenSerialOps(N_Vector v);

}  // namespace internal
}  // namespace dlm

#endif  // DLM_SERIAL_VECTOR_OPS_H_
