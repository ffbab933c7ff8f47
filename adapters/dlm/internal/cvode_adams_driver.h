// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The discrete multiplier inside CVODE's variable-step, variable-order Adams–Moulton method with
/// the fixed-point corrector (SUNNonlinSol_FixedPoint): `--method cvode-adams`, a method of
/// dlm's stepping layer with error control by rtol/atol (CVODE 6.4.1). With options.bdf,
/// `--method cvode-bdf`: CVODE's BDF with Newton, the constraints imposed at the corrector
/// (cvode_corrector.h; docs/method.md "At an implicit corrector"), dense LU with CVODE's
/// difference-quotient Jacobian for small states, SPGMR with difference-quotient J·v for large
/// ones, the error estimate projected onto the constraints' tangent space. Items 1–5 below are
/// Adams'; BDF ends every step on the constraints to the nonlinear solver's tolerance.
///
/// How the step start reaches the RHS (checked in cvode.c and by cvode_adams_test):
///  * CVodeGetCurrentStep returns cv_next_h, which inside a step attempt equals cv_h, the h the
///    corrector multiplies f by (set at the top of CVode's step loop and by every cvRescale, also
///    after rejections). It is 0 on the initial f(t0, y0) and cvHin's estimate calls: there the
///    compensation is suspended. All corrector calls are at t = tcur = t_n + h.
///  * y_n = zn[0] is returned by each CV_ONE_STEP call; BeginStep(t_n, y_n) right after it is in
///    time: no RHS call happens between the return and the next step's corrector (cvStep →
///    cvAdjustParams → cvPredict → cvSet → cvNls). The test checks that every compensated call
///    sees bitwise the t_n, P_n, V_n of the last accepted step.
///  * t − h ≠ t_n has three causes, all handled: round-off of (t_n + h) − h (measured ≤ 9e-16);
///    the step clamped to a stop time (t = tstop, h = (tstop − t_n)(1 − 4u)), after which CVODE
///    relabels tn as tstop; and cvDoErrorTest's order-1 reload zn[1] = h f(t_n, y_n) after
///    repeated error-test failures, a call AT t_n with the new h (same P_n, V_n, that h). Any
///    other call is refused (Error kInternal).
///  * Outputs are stop times (CVodeSetStopTime), so they are accepted steps, never interpolated.
///
/// What is and is not stable, and why (docs/method.md §7.11; the measurements on the pendulum
/// behind each choice are in docs/notes/cvode_adams.md):
///  1. The Nordsieck history carries f values with the compensation terms of earlier steps. In
///     the P direction (a model: constant h, order q, linearised) a step gives p_{n+1} = p_n −
///     Σ_{j<q} β_j p_{n−j} (β_j Adams–Moulton weights): P no longer vanishes in one step (as with
///     explicit Runge–Kutta methods) but contracts for q ≤ 8 and grows for q ≥ 9 (spectral radius
///     above 1). Hence max_order = 5 by default: bounded violations at the tolerance level
///     without drift, where the classical multiplier on the same driver drifts.
///  2. Compensation with the corrector's own coefficient, P_n/γ with γ = h/l1 = h β_0
///     (CVodeGetCurrentGamma), would cancel P in one step if the history held no compensation;
///     with the history it gives p_{n+1} = −Σ_{j≥1} (β_j/β_0) p_{n−j}, unstable from q = 3.
///     Not used.
///  3. The fixed-point corrector does not iterate the compensation: every iteration of a step
///     sees the same frozen P_n/h, V_n/h; only C(x) moves with the iterate.
///  4. Step-size changes: Nordsieck rescaling keeps the history's f values, so a compensation
///     term P_k/h_k enters the next step with weight ∝ h_new/h_k. CVODE clamps the step before a
///     stop time to the remainder, however small, then grows h by up to 10× per step: the tiny
///     step's P_k/h_k is amplified. Therefore a step that would leave less than one step to the
///     stop time is split into two equal ones (split_last_step).
///  5. Inconsistent starts defeat CVODE on its own, for any h, because the pull-back does not
///     shrink with h (the corrector equation of the first step can lack a real solution, or the
///     error estimate sees the whole pull-back). So the driver first takes explicit steps of the
///     method (merson, the same compensation terms) until the pull-back Δ = h (f − f without
///     compensation) is below start_threshold in CVODE's weighted norm, then starts CVODE there
///     (no projection, no re-initialisation inside the run).
#ifndef DLM_CVODE_ADAMS_DRIVER_H_
#define DLM_CVODE_ADAMS_DRIVER_H_

#include <string>
#include <vector>

#include "dlm/internal/callback_guard.h"
#include "dlm/internal/cvode_corrector.h"
#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/run_summary.h"
#include "dlm/internal/step_hook.h"
#include "dlm/stepped_rhs.h"
#include "dlm/stepper.h"

namespace dlm {

/// Options of CvodeAdamsDriver: tolerances, the order cap and the step budget.
struct CvodeAdamsOptions {
  /// Relative tolerance of CVODE's local error test, > 0.
  double rtol = 1e-8;
  /// Absolute tolerance (one for every state component), > 0.
  double atol = 1e-10;
  /// Highest Adams order CVODE may use, 1 … 12; above 8 P grows (see the top of this file).
  int max_order = 5;
  /// Budget of accepted steps for one Run (start phase included), > 0.
  long max_steps = 1000000;
  /// Fixed-point corrector iterations per step attempt, ≥ 1 (CVODE's default 3).
  int max_corrector_iters = 3;
  /// Anderson acceleration depth m of SUNNonlinSol_FixedPoint, ≥ 0 (0: plain fixed point).
  int anderson_vectors = 0;
  /// First CVODE step size, ≥ 0 (0: CVODE's own estimate).
  double initial_step = 0.0;
  /// Largest CVODE step size, ≥ 0 (0: unlimited).
  double max_step = 0.0;
  /// Whether a step that would leave less than one step size to the next stop time is split
  /// into two equal steps (CVODE would otherwise clamp the next step to the remainder).
  bool split_last_step = true;
  /// Whether an inconsistent start is first pulled onto the manifold by explicit steps of the
  /// method (merson) before CVODE takes over; see the top of this file.
  bool pull_back_start = true;
  /// The start is consistent enough for CVODE when the pull-back ‖Δ‖ of the compensation terms,
  /// Δ = h·(f with P_n/h, V_n/h − f without), in CVODE's weighted RMS norm, is at most this; > 0.
  double start_threshold = 0.1;
  /// Step size of the start phase, ≥ 0 (0: 0.01 ‖y0‖/‖f(t0, y0)‖ in the weighted norm).
  double start_step = 0.0;
  /// CVODE's BDF at the corrector (cvode-bdf; max_order then 1 … 5) instead of Adams.
  bool bdf = false;
  /// BDF: "dense" (LU, CVODE's difference-quotient Jacobian), "spgmr" (difference-quotient J·v,
  /// preconditioned by the kinematic block [I, −γI; 0, I] for a mechanical state) or "auto"
  /// (dense up to 400 state components).
  std::string linear_solver = "auto";
  /// Largest number of start-phase steps before the run fails, ≥ 1.
  int max_start_steps = 20;

  /// True when usable; otherwise *why names the field and the valid values.
  bool IsValid(std::string* why) const;
};

/// What one Run did beyond RunSummary: the start phase, CVODE's own counts, and how each RHS
/// call was classified against the recorded step start (t_n, y_n).
struct CvodeAdamsStats {
  long start_steps = 0;            ///< explicit merson steps of the start phase
  double cvode_t0 = 0.0;           ///< time at which CVODE took over
  double start_pull_back = 0.0;    ///< ‖Δ‖ (weighted RMS) at t0, before any start step
  double cvode_pull_back = 0.0;    ///< ‖Δ‖ at cvode_t0
  long cvode_steps = 0;            ///< steps accepted by CVODE
  long error_test_failures = 0;    ///< CVODE step attempts rejected by the error test
  long corrector_failures = 0;     ///< CVODE step attempts whose fixed-point iteration failed
  long initial_calls = 0;          ///< RHS calls with CVodeGetCurrentStep = 0 (compensation off)
  long corrector_calls = 0;        ///< RHS calls at t = t_n + h (corrector iterations)
  long restart_calls = 0;          ///< RHS calls at t = t_n with h > 0 (CVODE's order-1 reload)
  long jacobian_calls = 0;         ///< BDF: difference-quotient calls inside a solve
  long linear_iters = 0;           ///< BDF with SPGMR: CVodeGetNumLinIters
  double max_time_mismatch = 0.0;  ///< max over corrector calls of |(t − h) − t_n|
  int max_order_used = 0;          ///< highest order of an accepted CVODE step
  double min_step = 0.0;           ///< smallest accepted CVODE step
  double max_step = 0.0;           ///< largest accepted CVODE step
};

/// Runs a SteppedRhs on CVODE's Adams method with the step start recorded after every step (see the
/// top of this file). Promises: every corrector call sees the recorded step start; inconsistent
/// starts pulled back (start phase); callback failures stop the run. NOT one-step exact for
/// linear constraints (the Adams history carries earlier compensation terms, item 1 above) and
/// no violation order (error control, no fixed h).
class CvodeAdamsDriver : public Stepper {
 public:
  /// `rhs` must outlive the driver. Throws Error(kIllInput) for invalid options.
  CvodeAdamsDriver(SteppedRhs* rhs, const CvodeAdamsOptions& options);
  CvodeAdamsDriver(const CvodeAdamsDriver&) = delete;
  CvodeAdamsDriver& operator=(const CvodeAdamsDriver&) = delete;

  /// Integrates from (t0, state0) to t_end > t0, calling `output` at the start and at
  /// t0 + k·output_every (k = 1, 2, …) and t_end, which CVODE reaches exactly as stop times
  /// (never interpolated), or after every accepted step when output_every = 0. Failures are
  /// reported in the summary, never thrown, except for bad arguments (Error(kIllInput)).
  RunSummary Run(double t0, ConstVectorRef state0, double t_end, double output_every,
                 const OutputFn& output) {
    return Integrate(t0, state0, t_end, output_every, output);
  }
  StepperPromises promises() const override;

  /// The figures of the last Run.
  const CvodeAdamsStats& stats() const { return stats_; }
  /// For tests: receives every RHS evaluation of CVODE and of the start phase with the step
  /// start it used (compensation suspended when rhs->inverse_step() is 0).
  void set_observer(StageObserver* observer) override { observer_ = observer; }

  /// CVRhsFn: ydot = f(t, y) for the recorded step start with CVODE's current step size h:
  /// h = 0 (initial and step-estimate calls) suspends the compensation; otherwise the call must
  /// be a corrector call, t − h = t_n, or CVODE's order-1 reload at t = t_n. user_data: the driver.
  static int Rhs(double t, N_Vector y, N_Vector ydot, void* user_data);
  /// BDF: the nonlinear system function's RHS (CVodeSetNlsRhsFn). user_data: the driver.
  static int SystemRhs(double t, N_Vector y, N_Vector ydot, void* user_data);
  /// BDF: CVProjFn; leaves the state, projects the error estimate, records the corrected state.
  static int Projection(double t, N_Vector ycur, N_Vector corr, double eps, N_Vector err,
                        void* user_data);
  /// BDF with SPGMR: z = [I, −γI; 0, I]⁻¹ r for a mechanical state (z = r otherwise).
  static int Preconditioner(double t, N_Vector y, N_Vector fy, N_Vector r, N_Vector z,
                            double gamma, double delta, int lr, void* user_data);


 protected:
  /// Run's body (the Stepper form, same contract).
  RunSummary Integrate(double t0, ConstVectorRef state0, double t_end, double output_every,
                       const OutputFn& output) override;

 private:
  struct Progress;

  /// The body of Rhs: classifies the call, sets the compensation, evaluates.
  void EvaluateRhs(double t, const double* state, double* state_dot);
  /// ‖Δ‖ at (t, y) (see CvodeAdamsOptions::start_threshold); two evaluations. Leaves f without
  /// compensation in f_off_.
  double PullBack(double t, const std::vector<double>& y);
  /// Explicit merson steps of the method until ‖Δ‖ ≤ start_threshold, or a failure in *p.
  void StartPhase(Progress* p);
  /// CVODE Adams from (p->t, p->y) to t_end.
  void CvodePhase(Progress* p);

  SteppedRhs* rhs_;
  CvodeAdamsOptions options_;
  internal::CvodeCorrector corrector_;  ///< BDF: which calls are the corrector's
  std::vector<double> projected_;       ///< BDF: the projected error estimate
  CvodeAdamsStats stats_;
  CallbackError error_;
  StageObserver* observer_ = nullptr;
  void* cvode_mem_ = nullptr;                 ///< valid during Run only
  std::vector<double> f_on_, f_off_, delta_;  ///< PullBack's workspace
};

}  // namespace dlm

#endif  // DLM_CVODE_ADAMS_DRIVER_H_
