// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Adaptive-step integration of a constrained system with ARKODE ERKStep, the step size controlled
/// from OUTSIDE ERKStep (docs/sundials.md, "Two designs for adaptive steps"): ERKStep runs in
/// fixed-step mode, one ERKStepEvolve(…, ARK_ONE_STEP) call per step, and the driver sets every
/// step's size itself, so that every RHS evaluation of a step, stage 0 included, carries the
/// compensation terms P_n/h and V_n/h of exactly that step's h (docs/method.md §3). An attempt is
/// accepted when err = ‖h Σ_i (b_i − d_i) k_i‖_w ≤ 1 (weighted RMS, w_i = 1/(rtol |y_n,i| + atol));
/// the next step size (error per step, Hairer–Nørsett–Wanner I §II.4) is
///     h_new = min(max_step, h · min(g, max(min_shrink, safety · err^(−1/(p+1)))))
/// with p the order of the embedding, g = max_growth, and g = 1 on the step after a rejection.
/// Every output time and t_end is a step end, bit for bit (never interpolated). From an
/// inconsistent start a retry may be accepted as a restoration step (docs/method.md §7.10). How
/// the decisions fit ERKStep's calls, the restoration test, the measurements behind the
/// defaults: docs/notes/erk_adaptive_driver.md.
#ifndef DLM_ERK_ADAPTIVE_DRIVER_H_
#define DLM_ERK_ADAPTIVE_DRIVER_H_

#include <limits>
#include <string>
#include <vector>

#include "dlm/internal/callback_guard.h"
#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/run_summary.h"
#include "dlm/internal/step_hook.h"
#include "dlm/stepped_rhs.h"
#include "dlm/stepper.h"

namespace dlm {

/// The names of MethodNames() whose tables have an embedding (an error estimate), which an
/// adaptive run needs.
std::vector<std::string> EmbeddedMethodNames();

/// Options of ErkAdaptiveDriver: the embedded method, the tolerances and the step-size controller.
struct AdaptiveStepOptions {
  /// An explicit Runge–Kutta method with an embedding, one of EmbeddedMethodNames().
  std::string method = "merson";
  /// Relative tolerance of the local error test, > 0.
  double rtol = 1e-6;
  /// Absolute tolerance of the local error test, the same for every state component, > 0.
  double atol = 1e-9;
  /// Size of the first step attempt; 0: estimated from the start values (see Run).
  double initial_step = 0.0;
  /// Smallest step size a rejected attempt may fall back to, ≥ 0 (steps clipped to land on an
  /// output time may be smaller). The run fails below max(min_step, 64 ε |t|).
  double min_step = 0.0;
  /// Largest step size, > 0; infinity: no limit.
  double max_step = std::numeric_limits<double>::infinity();
  /// Maximum number of step attempts (accepted and rejected) in one run, > 0.
  long max_steps = 10000000;
  /// Safety factor of the step-size controller, in (0, 1).
  double safety = 0.9;
  /// Largest factor by which h grows from one step to the next, > 1.
  double max_growth = 10.0;
  /// β of the PI controller on accepted steps (Hairer–Wanner's DOPRI5 form):
  /// factor = safety · err_n^(−(1/(p+1) − 0.75 β)) · err_{n−1}^β, in [0, 0.2]; 0: the plain I
  /// controller, the default (Hairer–Wanner use 0.04 for DOPRI5; why the I controller:
  /// docs/notes/erk_adaptive_driver.md).
  double pi_beta = 0.0;
  /// Smallest factor by which a rejection shrinks h, in (0, 1).
  double min_shrink = 0.2;
  /// A retried step from an inconsistent start may be accepted on the part of its error estimate
  /// that h controls when the rest is at most this fraction of the correction D_n it makes
  /// (docs/method.md §7.10), in (0, 1].
  double restoration_ratio = 0.5;

  /// True when usable; otherwise *why names the field and the valid values (for a method without
  /// an embedding: the methods that have one).
  bool IsValid(std::string* why) const;
};

/// Runs a SteppedRhs on ERKStep with adaptive steps controlled from outside ERKStep (see the top of
/// this file). Promises: every stage of an attempt sees its step start and h; a linear scleronomic
/// constraint met to round-off after the first accepted step; inconsistent starts pulled back
/// (restoration steps); callback failures stop the run. No violation order (no fixed h to
/// halve); steps allocate nothing, but the promise is not declared: the suite's allocation
/// check runs fixed-size step sequences only.
class ErkAdaptiveDriver : public Stepper {
 public:
  /// `rhs` must outlive the driver. Throws Error(kIllInput) for invalid options.
  ErkAdaptiveDriver(SteppedRhs* rhs, const AdaptiveStepOptions& options);

  /// Integrates from (t0, state0) to t_end with adaptive steps, calling `output` at the start
  /// (step 0), at t0 + k·output_every for k = 1, 2, … and at t_end — each a step end, never an
  /// interpolated point — or after every accepted step when output_every is 0. The step index
  /// passed to `output` counts accepted steps. The first step is options.initial_step, or, when
  /// that is 0, the estimate of Hairer–Nørsett–Wanner (I §II.4) from the derivative with the
  /// compensation suspended: h₀ = 0.01 ‖y₀‖_w/‖f₀‖_w, one explicit Euler step, then
  /// min(100 h₀, (0.01/max(‖f₀‖_w, ‖f₁ − f₀‖_w/h₀))^(1/(q+1))) with q the method's order.
  /// The summary counts accepted steps, rejected attempts (each costs the s evaluations of the
  /// attempt, and on SUNDIALS 6.4 one stage 0 that serves no step) and all RHS evaluations.
  /// Failures (minimum step, max_steps, a model failure) are reported in the summary, never
  /// thrown, except for bad arguments (Error(kIllInput)). A recoverable model failure (NaN or Inf
  /// in a stage) rejects the attempt like a failed error test and h is cut; when it persists down
  /// to the minimum step, the summary carries that failure's code and message (component and
  /// time).
  RunSummary Run(double t0, ConstVectorRef state0, double t_end, double output_every,
                 const OutputFn& output) {
    return Integrate(t0, state0, t_end, output_every, output);
  }
  StepperPromises promises() const override;

  /// Accepted restoration steps of the last run (docs/method.md §7.10).
  long restoration_steps() const { return restoration_steps_; }

  /// For tests: receives every RHS evaluation with its step start. The ones that serve no step
  /// come with the compensation suspended (inverse_step() == 0): two for the initial-step
  /// estimate (initial_step = 0), and on SUNDIALS 6.4 the stage 0 that ERKStep evaluates at the
  /// end of every rejected attempt (ERKStep does not know that the attempt was rejected).
  void set_observer(StageObserver* observer) override { observer_ = observer; }


 protected:
  /// Run's body (the Stepper form, same contract).
  RunSummary Integrate(double t0, ConstVectorRef state0, double t_end, double output_every,
                       const OutputFn& output) override;

 private:
  /// Keeps the stage derivatives k_i of the current attempt and forwards every evaluation to
  /// the user's observer.
  class StageCollector : public StageObserver {
   public:
    explicit StageCollector(ErkAdaptiveDriver* driver) : driver_(driver) {}
    void OnStage(double t, const double* state, const double* state_dot,
                 const StepStart& start) override;

   private:
    ErkAdaptiveDriver* driver_;
  };

  /// What the post-process function decided about the attempt it judged.
  enum class Verdict { kNone, kAccepted, kRejected, kStepTooSmall };

  /// ARKRhsFn: forwards to StepHook::Rhs. user_data is the driver.
  static int Rhs(double t, N_Vector y, N_Vector ydot, void* user_data);
  /// ARKPostProcessFn: judges the attempt that ends at (t, y). user_data is the driver.
  static int EndOfAttempt(double t, N_Vector y, void* user_data);

  /// The body of EndOfAttempt: the error test, the next step size and, when accepted, the next
  /// step start.
  void JudgeAttempt(double t, N_Vector y);
  /// An evaluation with compensation suspended, for no step; reported to the observer.
  void EvaluateAuxiliary(double t, const double* state, double* state_dot);
  /// Weighted RMS norm of v (n entries) with the weights of the current step start.
  double WeightedNorm(const double* v) const;
  /// The first step size (see Run); two evaluations.
  double EstimateInitialStep(double t0, const double* state0);
  /// The next time that a step from t must end on: the next output time, or t_end.
  double Target(double t) const;
  /// The step size from t for the proposal h: h itself, half the remaining distance when a full
  /// h would leave a sliver, or the step that lands bit for bit on Target(t) (*lands = true).
  double ClipStep(double t, double h, bool* lands) const;
  /// The step size below which a rejected attempt from t fails the run.
  double MinimumStep(double t) const;
  /// The error weights at the step start y_n: w_i = 1 / (rtol |y_n,i| + atol).
  void SetErrorWeights();
  /// Records in *summary that the error test asked for a step below MinimumStep(t_n): the sizes,
  /// the failing stage's message if a stage kept failing, and the uncontrolled part of the
  /// estimate after an inconsistent start.
  void ReportStepTooSmall(RunSummary* summary) const;

  SteppedRhs* rhs_;
  AdaptiveStepOptions options_;
  StepHook hook_;
  StageCollector collector_;
  StageObserver* observer_ = nullptr;
  CallbackError error_;  ///< failures in EndOfAttempt

  /// The run's times and the method, set by Run.
  double t0_ = 0.0, t_end_ = 0.0, output_every_ = 0.0;
  int n_ = 0;               ///< state size
  int stages_ = 0;          ///< s
  int method_order_ = 0;    ///< q, the order of the method
  int embedded_order_ = 0;  ///< p, the order of its embedding
  std::vector<double> e_;   ///< b_i − d_i, s

  /// Storage sized once per run.
  std::vector<double> k_;        ///< s × n stage derivatives of the current attempt, row i = k_i
  std::vector<double> weights_;  ///< n, 1/(rtol |y_n,i| + atol)
  std::vector<double> k0_ref_;   ///< n, stage 0 of the last rejected attempt from (t_n, y_n)
  std::vector<double> scratch_;  ///< n
  double* y_n_ = nullptr;        ///< n, the current step start (data of an N_Vector of the run)

  /// The current attempt.
  double t_n_ = 0.0;              ///< its start
  double h_ = 0.0;                ///< its size
  double h_proposed_ = 0.0;       ///< the controller's proposal before clipping
  bool lands_ = false;            ///< it ends exactly on Target(t_n_)
  bool after_rejection_ = false;  ///< it retries a rejected attempt
  double h_ref_ = 0.0;            ///< size of the last rejected attempt from (t_n, y_n)
  double err_ref_ = 0.0;          ///< its err
  int next_stage_ = 0;            ///< index of the next stage derivative to arrive

  /// The verdict on the last judged attempt and what follows from it.
  Verdict verdict_ = Verdict::kNone;
  double err_ = 0.0;           ///< err of the judged attempt
  double correction_ = 0.0;    ///< ‖D_n‖_w of a judged retry, else 0
  double uncontrolled_ = 0.0;  ///< the part E of err that h does not control (retries), else 0
  double err_previous_ = 1.0;  ///< control value of the last accepted step (≥ 1e-4), for PI
  double h_next_ = 0.0;        ///< size of the next attempt
  double h_proposed_next_ = 0.0;
  bool lands_next_ = false;
  long restoration_steps_ = 0;
};

}  // namespace dlm

#endif  // DLM_ERK_ADAPTIVE_DRIVER_H_
