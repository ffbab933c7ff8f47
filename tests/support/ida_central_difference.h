// SPDX-License-Identifier: BSD-3-Clause
// The Newton matrix of an IDA residual by central differences, J = ∂F/∂u + c_j ∂F/∂u̇, as the
// reference that the generated Jacobian of IdaBaseline is tested against (error O(δ²)).
#ifndef DLM_TESTS_SUPPORT_IDA_CENTRAL_DIFFERENCE_H_
#define DLM_TESTS_SUPPORT_IDA_CENTRAL_DIFFERENCE_H_

#include <algorithm>
#include <cmath>

#include "baselines/ida_baseline.h"

namespace dlm {
namespace testing_support {

// Column j: (F(u + δe_j, u̇ + c_j δe_j) − F(u − δe_j, u̇ − c_j δe_j)) / 2δ, δ = 1e-5 max(1, |u_j|).
inline Matrix IdaCentralDifferenceJacobian(IdaBaseline& ida, double t, double cj,
                                           const Vector& u, const Vector& u_dot) {
  const int nu = ida.state_size();
  Matrix J(nu, nu);
  Vector up(nu), um(nu), udp(nu), udm(nu), Fp(nu), Fm(nu);
  for (int j = 0; j < nu; ++j) {
    const double delta = 1e-5 * std::max(1.0, std::abs(u[j]));
    up = um = u;
    udp = udm = u_dot;
    up[j] += delta;
    um[j] -= delta;
    udp[j] += cj * delta;
    udm[j] -= cj * delta;
    ida.Residual(t, up.data(), udp.data(), Fp.data());
    ida.Residual(t, um.data(), udm.data(), Fm.data());
    J.col(j) = (Fp - Fm) / (2.0 * delta);
  }
  return J;
}

}  // namespace testing_support
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_IDA_CENTRAL_DIFFERENCE_H_
