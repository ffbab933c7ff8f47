// SPDX-License-Identifier: BSD-3-Clause
// This file implements EstimateRk4StableStep (stable_step.h): power iteration on J² with
// forward-difference products J v.
#include "drivers/stable_step.h"

#include <cmath>
#include <cstdint>
#include <limits>

#include "dlm/error.h"

namespace dlm {

StableStepEstimate EstimateRk4StableStep(SteppedRhs& rhs, double t, const Vector& state,
                                         double h_hint, int max_iterations, double tolerance) {
  const Eigen::Index n = state.size();
  if (n != rhs.state_size() || n == 0) {
    throw Error(ReturnCode::kIllInput, "EstimateRk4StableStep: the state has " +
                                           std::to_string(n) + " entries; the RHS expects " +
                                           std::to_string(rhs.state_size()));
  }
  rhs.BeginStep(t, state.data(), h_hint);
  Vector f0(n), f1(n), probe(n), w(n);
  rhs.Evaluate(t, state.data(), f0.data());
  const double eps =
      std::sqrt(std::numeric_limits<double>::epsilon()) * (1.0 + state.cwiseAbs().maxCoeff());
  // J v for ‖v‖₂ = 1, into out.
  auto apply = [&](const Vector& v, Vector& out) {
    probe = state + eps * v;
    rhs.Evaluate(t, probe.data(), f1.data());
    out = (f1 - f0) / eps;
  };
  // A deterministic start vector with every component nonzero.
  std::uint64_t seed = 0x2545F4914F6CDD1DULL;
  for (Eigen::Index i = 0; i < n; ++i) {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    w[i] = static_cast<double>(seed >> 11) * (1.0 / 9007199254740992.0) - 0.5;
  }
  w.normalize();
  StableStepEstimate estimate;
  Vector jw(n), jjw(n);
  double previous = 0.0;
  for (int k = 1; k <= max_iterations; ++k) {
    apply(w, jw);
    const double norm1 = jw.norm();
    if (!(norm1 > 0.0) || !std::isfinite(norm1)) break;
    jw /= norm1;
    apply(jw, jjw);
    const double norm2 = jjw.norm();
    if (!(norm2 > 0.0) || !std::isfinite(norm2)) break;
    const double omega = std::sqrt(norm1 * norm2);  // √‖J² w‖ for ‖w‖ = 1
    estimate.omega_max = std::max(estimate.omega_max, omega);
    estimate.iterations = k;
    w = jjw / norm2;
    if (k > 3 && std::abs(omega - previous) <= tolerance * omega) break;
    previous = omega;
  }
  estimate.h_limit = estimate.omega_max > 0.0 ? 2.0 * std::sqrt(2.0) / estimate.omega_max
                                              : std::numeric_limits<double>::infinity();
  return estimate;
}

}  // namespace dlm
