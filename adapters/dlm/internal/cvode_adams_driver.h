// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The discrete multiplier inside CVODE's variable-step, variable-order Adams–Moulton method with
/// the fixed-point corrector (SUNNonlinSol_FixedPoint): `--method cvode-adams`, a stepper of
/// dlm's stepping layer with error control by rtol/atol (CVODE 6.4.1). The step start (t_n, y_n)
/// is recorded after every CV_ONE_STEP call; every corrector call, at t = t_n + h with the
/// attempt's h (CVodeGetCurrentStep), is served with it; calls with h = 0 (the initial f, cvHin's
/// estimates) have the compensation suspended; a call that fits no step is refused (Error
/// kInternal). Outputs are stop times, never interpolated. NOT one-step exact: the Adams history
/// carries the compensation terms of earlier steps, so P contracts by a factor per step for
/// orders ≤ 8 and grows above (docs/method.md §7.11), hence max_order = 5 by default. A step that
/// would leave less than a step to a stop time is split in two (split_last_step), and an
/// inconsistent start is first pulled back by explicit steps (pull_back_start). The CVODE calls
/// behind this and the measurements behind each choice: docs/notes/cvode_adams.md.
#ifndef DLM_CVODE_ADAMS_DRIVER_H_
#define DLM_CVODE_ADAMS_DRIVER_H_

#include <string>
#include <vector>

#include "dlm/internal/callback_guard.h"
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
  /// Highest Adams order CVODE may use, 1 … 12; above 8 P grows (docs/method.md §7.11).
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
  /// method (merson) before CVODE takes over (docs/notes/cvode_adams.md §4).
  bool pull_back_start = true;
  /// The start is consistent enough for CVODE when the pull-back ‖Δ‖ of the compensation terms,
  /// Δ = h·(f with P_n/h, V_n/h − f without), in CVODE's weighted RMS norm, is at most this; > 0.
  double start_threshold = 0.1;
  /// Step size of the start phase, ≥ 0 (0: 0.01 ‖y0‖/‖f(t0, y0)‖ in the weighted norm).
  double start_step = 0.0;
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
  double max_time_mismatch = 0.0;  ///< max over corrector calls of |(t − h) − t_n|
  int max_order_used = 0;          ///< highest order of an accepted CVODE step
  double min_step = 0.0;           ///< smallest accepted CVODE step
  double max_step = 0.0;           ///< largest accepted CVODE step
};

/// Runs a SteppedRhs on CVODE's Adams method with the step start recorded after every step (see the
/// top of this file). Promises: every corrector call sees the recorded step start; inconsistent
/// starts pulled back (start phase); callback failures stop the run. NOT one-step exact for
/// linear constraints (the Adams history carries earlier compensation terms, docs/method.md
/// §7.11) and no violation order (error control, no fixed h).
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
  CvodeAdamsStats stats_;
  CallbackError error_;
  StageObserver* observer_ = nullptr;
  void* cvode_mem_ = nullptr;                 ///< valid during Run only
  std::vector<double> f_on_, f_off_, delta_;  ///< PullBack's workspace
};

}  // namespace dlm

#endif  // DLM_CVODE_ADAMS_DRIVER_H_
