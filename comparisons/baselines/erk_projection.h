// SPDX-License-Identifier: BSD-3-Clause
// The baseline `erk-projection`: the explicit alternative a SUNDIALS user would write for a
// constrained mechanical system. ARKODE's ERKStep (any ERK table; fixed steps, or ERKStep's OWN
// step-size control from rtol/atol) on the CLASSICAL multiplier (docs/method.md §3,
// formulation A, Y = M⁻¹), and after every accepted step, in ERKStep's post-process-step
// function, the projection of positions and velocities onto the constraint manifold in the
// metric of M (manifold_projection.h): Gauss–Newton x ← x − M⁻¹Cᵀ(C M⁻¹ Cᵀ)⁻¹ P until
// ‖P‖∞ ≤ projection_tolerance, then y ← y − M⁻¹Jᵀ(J M⁻¹ Jᵀ)⁻¹(J y − [d; b]). Outputs are step ends
// (ERKStepSetStopTime at each output time, ARK_ONE_STEP: no interpolation). Unlike CVODE's
// CVodeSetProjErrEst there is no projected error estimate: ERKStep's controller judges the
// unprojected step. What the post-process function costs in f evaluations depends on the
// version (SUNDIALS 6.4.1 evaluates stage 0 afresh after it, which costs an FSAL table one f per
// step; 7.x copies the FSAL table's UNPROJECTED last stage): counted in ErkProjectionStats.
// Figures: docs/notes/baseline_credentials.md; tests: tests/erk_projection_test.cc.
#ifndef DLM_COMPARISONS_BASELINES_ERK_PROJECTION_H_
#define DLM_COMPARISONS_BASELINES_ERK_PROJECTION_H_

#include <nvector/nvector_serial.h>

#include <functional>
#include <memory>
#include <string>

#include "baselines/manifold_projection.h"
#include "dlm/internal/callback_guard.h"
#include "dlm/linear_solver.h"
#include "dlm/mechanical_system.h"
#include "dlm/run_summary.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

struct ErkProjectionOptions {
  // The ERK table, one of MethodNames() (adaptive steps: one with an embedding).
  std::string method = "ARKODE_DORMAND_PRINCE_7_4_5";
  // Fixed step size h > 0 (t_end − t0 and the output spacing whole multiples of it), or 0 for
  // ERKStep's own step-size control from rtol and atol (ERKStepSStolerances).
  double h = 0.0;
  double rtol = 1e-8;   // > 0 (adaptive steps)
  double atol = 1e-10;  // > 0, every component (adaptive steps)
  // Gauss–Newton on the positions stops once ‖P(x)‖∞ ≤ this (checked before every update, so a
  // step that left P below it is not moved), > 0.
  double projection_tolerance = 1e-12;
  // Gauss–Newton updates allowed per projection (more: the run fails), ≥ 1.
  int max_projection_iters = 10;
  // false: the bare classical ODE, no projection (drift measurements).
  bool project = true;
  // The metric of the projection: kInverseMass (the default) or kIdentity.
  ProjectionMetric metric = ProjectionMetric::kInverseMass;
  // The back end of C W Cᵀ for models that declare their structure (kAuto: from the pattern).
  LinearSolverOptions linear_solver;
  // Budget of accepted steps for one Run, > 0.
  long max_steps = 10000000;

  // True when usable; otherwise *why names the field and the valid values.
  bool IsValid(std::string* why) const;
};

// What one Run did beyond RunSummary.
struct ErkProjectionStats {
  long attempts = 0;             // ERKStepGetNumStepAttempts
  long error_test_failures = 0;  // ERKStepGetNumErrTestFails
  long arkode_rhs_evals = 0;     // ERKStepGetNumRhsEvals (the classical RHS, all calls)
  long projections = 0;          // post-process calls that projected (accepted steps)
  long gauss_newton_updates = 0;
  int max_gauss_newton_updates = 0;  // most updates in one projection
  long projection_factorizations = 0;
  long projection_evaluations = 0;  // model evaluation passes of the projections
  // RHS calls at exactly (t_{n+1}, projected y_{n+1}) right after a projection: the fresh
  // stage 0 that SUNDIALS 6.4.1 evaluates after every post-process function.
  long fresh_stage0_evals = 0;
  // The f evaluations the projection costs beyond the table's own: fresh stage-0 evaluations
  // of a first-same-as-last table (whose stage 0 is otherwise its last stage of the step before).
  long extra_rhs_evals = 0;
  // Steps of an FSAL table after which no fresh stage 0 came: stage 0 was the UNPROJECTED last
  // stage (SUNDIALS 7.x).
  long unprojected_stage0_reuses = 0;
  bool fsal = false;  // the table is first-same-as-last (c_s = 1, last row of A = b)
  double max_position_correction = 0.0;    // max over projections of ‖Δx‖∞
  double max_velocity_correction = 0.0;    // max over projections of ‖Δy‖∞
  double first_position_correction = 0.0;  // ‖Δx‖∞ of the first projection
};

class ErkProjection {
 public:
  // Receives the state at an output time with the classical λ there (docs/method.md's sign).
  using OutputFn =
      std::function<void(double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda)>;

  // `system` must outlive this object. Throws Error(kIllInput) for invalid options.
  ErkProjection(const MechanicalSystem& system, const ErkProjectionOptions& options);
  ErkProjection(const ErkProjection&) = delete;
  ErkProjection& operator=(const ErkProjection&) = delete;

  // Integrates from (t0, x0, y0) to t_end > t0, calling `output` at t0, at t0 + k·output_every
  // and at t_end (ERKStep stop times), or after every accepted step when output_every = 0. The
  // start is used as given: the first projection follows the first step. Failures end the run
  // and are reported in the summary, never thrown; bad arguments throw Error(kIllInput).
  // Summary: steps = accepted steps; rhs_evals = all evaluations of the classical RHS;
  // factorizations = those of the RHS and of the projections; rejected_steps = error-test
  // failures; max_abs_P, max_abs_V at t0 and after every step (the projection's own values);
  // wall_seconds the stepping loop (RunClock, outputs excluded).
  RunSummary Run(double t0, ConstVectorRef x0, ConstVectorRef y0, double t_end, double output_every,
                 const OutputFn& output);

  const ErkProjectionOptions& options() const { return options_; }
  const ErkProjectionStats& stats() const { return stats_; }
  // The projection's back end, e.g. "dense (compile-time sizes)" or "banded (…)".
  std::string ProjectionDescription() const { return projection_->Description(); }

  // ARKRhsFn: the classical RHS. user_data: this object.
  static int RhsFn(double t, N_Vector y, N_Vector ydot, void* user_data);
  // ARKPostProcessFn: projects ERKStep's accepted y_{n+1} in place. user_data: this object.
  static int PostprocessFn(double t, N_Vector y, void* user_data);

 private:
  void Project(double t, double* state);

  const MechanicalSystem& system_;
  const ErkProjectionOptions options_;
  std::unique_ptr<SteppedRhs> rhs_;  // classical multiplier, Y = M⁻¹, the model's structure
  std::unique_ptr<ManifoldProjection> projection_;
  const int nq_, nc_, nk_;
  CallbackError error_;
  ErkProjectionStats stats_;
  GaussNewtonStop stop_;
  bool first_projection_ = true;
  bool after_projection_ = false;  // the next RHS call may be the fresh stage 0 at t_projected_
  double t_projected_ = 0.0;
  double step_P_ = 0.0, step_V_ = 0.0;  // ‖P‖∞, ‖V‖∞ of the last accepted state
  Vector before_;                       // 2n, the state before the projection
  Vector viol_P_, viol_V_;              // without the projection: the violations per step
};

}  // namespace dlm

#endif  // DLM_COMPARISONS_BASELINES_ERK_PROJECTION_H_
