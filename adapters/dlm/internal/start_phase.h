// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The start phase of the plugins that cannot serve an inconsistent start themselves (CVODE; ARKStep
/// with adaptive steps on SUNDIALS 7, whose stage 0 of the first step is evaluated once, before a
/// step size exists, and reused by every retry): fixed explicit steps of Merson's method with the
/// discrete multiplier until the start is on the constraints (docs/method.md §4, promise 3).
#ifndef DLM_INTERNAL_START_PHASE_H_
#define DLM_INTERNAL_START_PHASE_H_

#include "dlm/stepped_rhs.h"

namespace dlm::internal {

/// How the start phase runs.
struct StartPhaseOptions {
  double tolerance = 1e-10;  ///< done when max(‖P‖∞, ‖V‖∞) ≤ tolerance
  double step = 0.0;         ///< the step size; 0: 1e-3 ‖y0‖/‖f(t0, y0)‖, at most 1e-3
  int max_steps = 20;        ///< more steps than this: Error(kIntegratorFailure)
  const char* who = "";      ///< the caller's name, for messages ("CvodePlugin::Init")
};

/// Advances (t, state) by fixed Merson steps of the discrete multiplier on `rhs` until the
/// violation is at most options.tolerance; returns the number of steps taken (0 for a consistent
/// start). Throws Error(kIntegratorFailure) naming the violation left after options.max_steps.
long RunStartPhase(SteppedRhs& rhs, const StartPhaseOptions& options, double* t, double* state);

}  // namespace dlm::internal

#endif  // DLM_INTERNAL_START_PHASE_H_
