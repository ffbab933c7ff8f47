// SPDX-License-Identifier: BSD-3-Clause
// The plugins' start phase: fixed Merson steps until the start is consistent.
#include "dlm/internal/start_phase.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "dlm/error.h"
#include "dlm/internal/erk_fixed_step_driver.h"

namespace dlm::internal {

namespace {

// max(‖P‖∞, ‖V‖∞) at (t, state).
double Violation(SteppedRhs& rhs, double t, const double* state, Vector* P, Vector* V) {
  rhs.Violations(t, state, *P, *V);
  const double p = P->size() > 0 ? P->cwiseAbs().maxCoeff() : 0.0;
  const double v = V->size() > 0 ? V->cwiseAbs().maxCoeff() : 0.0;
  return std::max(p, v);
}

// 1e-3 ‖y0‖/‖f(t0, y0)‖ (f without compensation), at most 1e-3.
double StartStep(SteppedRhs& rhs, double t, double* state) {
  const int n = rhs.state_size();
  std::vector<double> f(n);
  rhs.BeginStep(t, state, 1.0);
  rhs.SuspendCompensation();
  rhs.Evaluate(t, state, f.data());
  Eigen::Map<const Vector> y_map(state, n), f_map(f.data(), n);
  const double y_norm = std::max(y_map.norm(), 1e-3 * std::sqrt(static_cast<double>(n)));
  const double f_norm = f_map.norm();
  return f_norm > 0.0 ? std::min(1e-3, 1e-3 * y_norm / f_norm) : 1e-3;
}

}  // namespace

long RunStartPhase(SteppedRhs& rhs, const StartPhaseOptions& options, double* t, double* state) {
  const int n = rhs.state_size();
  Vector P(rhs.num_position_residuals()), V(rhs.num_velocity_residuals());
  double violation = Violation(rhs, *t, state, &P, &V);
  if (violation <= options.tolerance) return 0;
  const double hs = options.step > 0.0 ? options.step : StartStep(rhs, *t, state);
  FixedStepOptions step_options;
  step_options.method = "merson";
  step_options.h = hs;
  ErkFixedStepDriver driver(&rhs, step_options);
  long steps = 0;
  while (violation > options.tolerance) {
    if (steps >= options.max_steps) {
      std::ostringstream os;
      os << options.who << ": the start values are inconsistent, and " << steps
         << " start steps of size " << hs << " left a violation of " << violation
         << " (start tolerance " << options.tolerance
         << "): give consistent start values or a start step";
      throw Error(ReturnCode::kIntegratorFailure, os.str());
    }
    const RunSummary summary = driver.Run(*t, Eigen::Map<const Vector>(state, n), 1, 1,
                                          [&](long step, double t_step, const double* s) {
                                            if (step == 1) {
                                              *t = t_step;
                                              std::copy(s, s + n, state);
                                            }
                                          });
    if (!summary.ok()) {
      throw Error(summary.status, std::string(options.who) + " start phase: " + summary.message);
    }
    ++steps;
    violation = Violation(rhs, *t, state, &P, &V);
  }
  return steps;
}

}  // namespace dlm::internal
