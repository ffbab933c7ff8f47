// SPDX-License-Identifier: BSD-3-Clause
// The baseline `cvode-projection` of docs/method.md §6: CVODE's variable-order BDF method (Newton
// iteration with the dense direct solver and a difference-quotient Jacobian, or fixed-point
// iteration: CvodeProjectionOptions::iteration) on the mechanical form with the CLASSICAL
// multiplier (docs/method.md §3, formulation A, Y = M⁻¹),
//
//     ẋ = y,   ẏ = M⁻¹ (B + F + Jᵀ λ_A),   λ_A = −(J M⁻¹ Jᵀ)⁻¹ (J M⁻¹ (B + F) + [Ċy − ḋ; Ȧy − ḃ]),
//
// J = [C; A], and CVODE's coordinate projection (CVodeSetProjFn; the formulas at ProjFn) after
// every step onto {P(x,t) = 0, C y − d = 0, A y − b = 0}, in the metric of ProjectionMetric.
// Every reported state is a projected step end (outputs are stop times); λ is the classical
// multiplier there, in docs/method.md §3's sign. Tolerances: rtol for every component, atol for
// the positions, atol_velocity for the velocities (CVodeSVtolerances). Why it is set up so, how
// it behaves, and its figures: docs/notes/cvode_projection.md.
#ifndef DLM_COMPARISONS_BASELINES_CVODE_PROJECTION_H_
#define DLM_COMPARISONS_BASELINES_CVODE_PROJECTION_H_

#include <nvector/nvector_serial.h>

#include <functional>
#include <memory>
#include <string>

#include "baselines/manifold_projection.h"
#include "dlm/internal/callback_guard.h"
#include "dlm/stepped_rhs.h"
#include "dlm/mechanical_system.h"
#include "dlm/run_summary.h"

namespace dlm {

// CVODE's nonlinear solver for the BDF corrector.
enum class CvodeIteration {
  kNewton,      // Newton with SUNDIALS' dense LU and CVODE's difference-quotient Jacobian
  kFixedPoint,  // fixed-point (functional) iteration: no Jacobian, for non-stiff problems
};

// "newton", "fixed-point".
const char* ToString(CvodeIteration iteration);

struct CvodeProjectionOptions {
  // Relative tolerance of CVODE's local error test, > 0.
  double rtol = 1e-8;
  // Absolute tolerance of the position components x, > 0.
  double atol = 1e-10;
  // Absolute tolerance of the velocity components y, > 0.
  double atol_velocity = 1e-10;
  // Highest BDF order CVODE may use, 1 … 5.
  int max_order = 5;
  // Budget of accepted steps for one Run, > 0 (also passed to CVodeSetMaxNumSteps).
  long max_steps = 10000000;
  // Whether CVODE projects after every step; false integrates the bare classical ODE (tests).
  bool project = true;
  // The metric W of the position, velocity and error projections.
  ProjectionMetric metric = ProjectionMetric::kInverseMass;
  // eps_proj of CVodeSetEpsProj: Gauss–Newton stops once the WRMS norm of its update is at most
  // this, > 0 (CVODE's default 0.1, relative to the error test's 1).
  double projection_tolerance = 0.1;
  // Gauss–Newton iterations allowed per projection before it fails (recoverably), ≥ 1. After a
  // step a few suffice; the default also lets the first projection pull an inconsistent start
  // onto the constraints (the figures: docs/notes/cvode_projection.md).
  int max_projection_iters = 10;
  // Whether the local error estimate is projected too (CVodeSetProjErrEst).
  bool project_error = true;
  // The corrector iteration (SUNNonlinSol_Newton with dense LU, or SUNNonlinSol_FixedPoint).
  CvodeIteration iteration = CvodeIteration::kNewton;

  // True when usable; otherwise *why names the field and the valid values.
  bool IsValid(std::string* why) const;
};

// What one Run did beyond RunSummary; CVODE's own counters, and figures of the projections.
struct CvodeProjectionStats {
  long error_test_failures = 0;    // CVodeGetNumErrTestFails
  long convergence_failures = 0;   // CVodeGetNumNonlinSolvConvFails
  long projection_failures = 0;    // CVodeGetNumProjFails (recoverable failures, step retried)
  long projections = 0;            // CVodeGetNumProjEvals (step attempts projected)
  long jacobian_evals = 0;         // CVodeGetNumJacEvals (difference-quotient Jacobians)
  long cvode_rhs_evals = 0;        // CVodeGetNumRhsEvals + CVodeGetNumLinRhsEvals
  int max_gauss_newton_iters = 0;  // most position iterations in one projection
  double max_position_correction = 0.0;    // max over projections of ‖Δx‖∞
  double max_velocity_correction = 0.0;    // max over projections of ‖Δy‖∞
  double first_position_correction = 0.0;  // ‖Δx‖∞ of the first projection of the run
  int last_order = 0;                      // BDF order of the last step
  double last_step = 0.0;                  // size of the last step
};

class CvodeProjection {
 public:
  // Receives the state at an output time with the classical λ there (docs/method.md's sign).
  using OutputFn =
      std::function<void(double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda)>;

  // `system` must outlive this object. Throws Error(kIllInput) for invalid options or model
  // sizes.
  CvodeProjection(const MechanicalSystem& system, const CvodeProjectionOptions& options);
  CvodeProjection(const CvodeProjection&) = delete;
  CvodeProjection& operator=(const CvodeProjection&) = delete;

  // Integrates from (t0, x0, y0) to t_end > t0, calling `output` at t0, at t0 + k·output_every
  // (k = 1, 2, …) and at t_end, all reached exactly as CVODE stop times, or after every
  // accepted step (and at t_end) when output_every = 0. The start values are used as given (not
  // projected): CVODE projects for the first time after its first step. Solver failures end the
  // run and are reported in the summary (status, and CVODE's flag name in the message), never
  // thrown; bad arguments throw Error(kIllInput).
  //
  // Summary: steps = CVodeGetNumSteps; rhs_evals = evaluations of the classical right-hand side
  // (difference-quotient Jacobian columns included); factorizations = CVodeGetNumLinSolvSetups
  // (LU factorisations of the Newton matrix); rejected_steps = error-test failures + nonlinear
  // convergence failures + projection failures; max_abs_P, max_abs_V = max ‖P‖∞ and ‖V‖∞ of the
  // model at t0 and after every accepted step (the projected states, from the projection's own
  // evaluation at them; without the projection a separate evaluation per step).
  RunSummary Run(double t0, ConstVectorRef x0, ConstVectorRef y0, double t_end, double output_every,
                 const OutputFn& output);

  // Projects (x, y) onto {P = 0, C y − d = 0, A y − b = 0} at t outside a run, with the
  // positions' and velocities' Gauss–Newton steps of ProjFn in the metric of the
  // options (kErrorWeights: the weights 1/(rtol |u| + atol) of the options' tolerances), the
  // positions iterated until the update is below 10⁻³ in that norm (round-off is left). Throws
  // Error(kRecoverable) when Gauss–Newton does not converge in max_projection_iters.
  void ProjectState(double t, VectorRef x, VectorRef y);

  const CvodeProjectionOptions& options() const { return options_; }
  // The figures of the last Run.
  const CvodeProjectionStats& stats() const { return stats_; }

  // CVRhsFn: ydot = classical right-hand side at (t, y). user_data: this object.
  static int RhsFn(double t, N_Vector y, N_Vector ydot, void* user_data);
  // CVProjFn, called by CVODE with the corrected, not yet accepted state (x̃, ỹ) at t_{n+1}:
  // returns the correction and, with project_error, projects the local error estimate.
  //   positions   Gauss–Newton, x ← x − W Cᵀ (C W Cᵀ)⁻¹ P(x,t), C = C(x,t) at each iterate, until
  //               the update's WRMS norm (CVODE's error weights, all 2n components, velocity
  //               slots zero) is ≤ eps_proj (CVodeSetEpsProj). The last update is applied, so with
  //               the quadratic convergence of Gauss–Newton the residual left is O(update²):
  //               round-off level for any sensible eps_proj. More than max_projection_iters
  //               iterations: a recoverable failure (CVODE retries the step 4× smaller).
  //   velocities  one exact solve at the new positions x⁺ (the constraint is linear in y):
  //               y ← y − W Jᵀ (J W Jᵀ)⁻¹ (J y − [d; b]),   J = [C; A](x⁺, t).
  //   error       the estimate e = (e_x, e_y) mapped by the derivative of this projection at the
  //               projected point (the linearised "positions first, then velocities" projector):
  //                 e_x ← e_x − W Cᵀ (C W Cᵀ)⁻¹ C e_x,
  //                 e_y ← e_y − W Jᵀ (J W Jᵀ)⁻¹ (J e_y + V_x e_x),   V = J y − [d; b],
  //               V_x e_x a forward difference of V in x along e_x (one more constraint Jacobian
  //               evaluation). CVODE's error test then sees the projected estimate, so error
  //               components normal to the manifold, which the projection removed from the
  //               solution, do not reject steps.
  // user_data: this object.
  static int ProjFn(double t, N_Vector ycur, N_Vector corr, double eps_proj, N_Vector err,
                    void* user_data);

 private:
  // corr = Π(ycur) − ycur and, when err is non-null, err ← Π'(err) (see ProjFn).
  void Project(double t, const double* ycur, double* corr, double eps_proj, double* err);

  const MechanicalSystem& system_;
  const CvodeProjectionOptions options_;
  std::unique_ptr<SteppedRhs> rhs_;  // classical multiplier, Y = M⁻¹, the model's structure
  const int nq_, nc_, nv_, nk_;
  CallbackError error_;
  CvodeProjectionStats stats_;
  void* cvode_mem_ = nullptr;  // valid during Run only
  N_Vector ewt_ = nullptr;     // CVODE's error weights, valid during Run only
  bool first_projection_ = true;
  double projected_P_ = 0.0, projected_V_ = 0.0;  // ‖P‖∞, ‖V‖∞ after the last projection

  // The projection (dense, in the metric of the options) and its workspace, sized once.
  std::unique_ptr<ManifoldProjection> projection_;
  Vector x_, y_;            // n, the iterate
  Vector viol_P_, viol_V_;  // m, nk: violations of the reported states
};

}  // namespace dlm

#endif  // DLM_COMPARISONS_BASELINES_CVODE_PROJECTION_H_
