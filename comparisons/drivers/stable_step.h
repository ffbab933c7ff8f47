// SPDX-License-Identifier: BSD-3-Clause
// The explicit stability limit of rk4 for a stepping RHS at a state, estimated from the largest
// frequency of the motion linearised there (used by `dlm bench scaling` to choose h for the 3D
// chain and the net).
//
// With J = ∂f/∂s the Jacobian of the RHS s' = f(s) at the state s, the stiff modes of a
// constrained mechanical system are oscillations: eigenvalues ±iω of J. rk4's stability region
// meets the imaginary axis at |h λ| = 2√2, so a step is stable for h ≤ 2√2/ω_max. ω_max² is the
// dominant eigenvalue (in modulus) of J², found by power iteration, w ← J(J w)/‖J(J w)‖, with
// J v by forward differences, J v ≈ (f(s + ε v) − f(s))/ε, ε = √u (1 + ‖s‖∞) for ‖v‖₂ = 1. The
// iteration approaches ω_max² from below, so the estimate errs towards larger steps: callers
// take a fraction of it. Real eigenvalues (unstable or damped modes) are estimated the same way
// (rk4 meets the negative real axis at 2.79, within 2 % of 2√2 = 2.83).
#ifndef DLM_COMPARISONS_DRIVERS_STABLE_STEP_H_
#define DLM_COMPARISONS_DRIVERS_STABLE_STEP_H_

#include "dlm/mechanical_system.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

// What the power iteration found.
struct StableStepEstimate {
  double omega_max = 0.0;  // √ρ(J²), the largest frequency [1/s]
  double h_limit = 0.0;    // 2√2 / omega_max, rk4's explicit stability limit
  int iterations = 0;      // power iterations done (each two RHS evaluations past the base)
};

// The estimate at (t, state) of `rhs` (its BeginStep is called at state with step h_hint, so
// that frozen step-start terms are those of state). Stops when two successive estimates of
// ω_max agree to `tolerance` (relative) or after max_iterations. Throws Error(kIllInput) for
// a state of the wrong size, and whatever the RHS throws.
StableStepEstimate EstimateRk4StableStep(SteppedRhs& rhs, double t, const Vector& state,
                                         double h_hint, int max_iterations = 80,
                                         double tolerance = 1e-3);

}  // namespace dlm

#endif  // DLM_COMPARISONS_DRIVERS_STABLE_STEP_H_
