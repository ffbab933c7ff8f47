// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The finiteness check of a right-hand side's output, shared by MechanicalRhs,
/// SparseMechanicalRhs, AugmentedMechanicalRhs and FirstOrderRhs: one vectorised test on the hot
/// path, and an out-of-line, cold report naming the first non-finite component. Internal.
#ifndef DLM_FINITE_CHECK_H_
#define DLM_FINITE_CHECK_H_

#include <cmath>
#include <sstream>

#include <Eigen/Core>

#include "dlm/error.h"

// Marks failure and rank-loss paths out of line and cold.
#if defined(__GNUC__)
#define DLM_COLD __attribute__((noinline, cold))
#else
#define DLM_COLD
#endif

namespace dlm {
namespace internal {

/// True when the n values are all finite: 0·v is ±0 for a finite v and NaN for ±∞ or NaN, so
/// the sum is NaN exactly when one is not (one vectorised pass instead of a branch per entry).
inline bool AllFinite(const double* v, int n) {
  return !std::isnan((Eigen::Map<const Eigen::VectorXd>(v, n).array() * 0.0).sum());
}

/// Throws Error(kNonFinite) naming the first non-finite component i of the n values v of a
/// right-hand side at time t (the first nq are ẋ, the rest ẏ); AllFinite(v, n) refused them.
[[noreturn]] DLM_COLD inline void ThrowNonFinite(double t, const double* v, int n, int nq) {
  int i = 0;
  while (i + 1 < n && std::isfinite(v[i])) ++i;
  std::ostringstream os;
  os << "at t = " << t << ": the right-hand side component " << i << " ("
     << (i < nq ? "x_dot[" : "y_dot[") << (i < nq ? i : i - nq) << "]) is " << v[i]
     << "; the model produced a non-finite value";
  throw Error(ReturnCode::kNonFinite, os.str());
}

/// ThrowNonFinite(t, v, n, nq) unless the n values are all finite.
inline void CheckFinite(double t, const double* v, int n, int nq) {
  if (!AllFinite(v, n)) ThrowNonFinite(t, v, n, nq);
}

}  // namespace internal
}  // namespace dlm

#endif  // DLM_FINITE_CHECK_H_
