// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Adaptive-step integration of a constrained system with ARKODE ERKStep through the stepping
/// layer, with the step size controlled from OUTSIDE ERKStep (docs/sundials.md, "Two
/// designs for adaptive steps"). ERKStep runs in fixed-step mode, one step per
/// ERKStepEvolve(…, ARK_ONE_STEP) call; the driver sets the size of every step itself, so that
/// every RHS evaluation of a step, stage 0 included, carries the compensation terms P_n/h and
/// V_n/h of exactly the h that step has (docs/method.md §3).
///
/// Where the decisions are made. ERKStep evaluates stage 0 of step n+1 inside the call that
/// completes step n, right after the post-process-step function. So the post-process function
/// is where step n is judged: by then every stage derivative k_i of step n has been seen (a
/// StageObserver collects them), it forms the embedded error estimate
///
///     est = h Σ_i (b_i − d_i) k_i,   err = ‖est‖_w  (weighted RMS, w_i = 1/(rtol |y_n,i| + atol)),
///
/// accepts the step when err ≤ 1 and then records the next step start (t_{n+1}, y_{n+1}) with the
/// next step size already chosen, before stage 0 of step n+1 is evaluated. (So one buffer of s
/// stage derivatives suffices: the estimate is formed before stage 0 of step n+1 overwrites
/// k_0, and ERKStepSetFixedStep for step n+1 is called after ERKStepEvolve returns, which is in
/// time because ERKStep reads the fixed step size at the top of each step.) A rejected step cannot
/// be undone there (ERKStep completes it after the callback); the driver then calls
/// ERKStepReset(t_n, y_n) after ERKStepEvolve returns, sets the smaller h and records the step
/// start again, and the retried step evaluates stage 0 afresh at (t_n, y_n) with its own h.
///
/// Step-size controller (error per step, Hairer–Nørsett–Wanner I §II.4):
///     h_new = h · min(g, max(min_shrink, safety · err^(−1/(p+1))))
/// with p the order of the embedding, g = max_growth, and g = 1 on the step after a rejection;
/// then h_new ≤ max_step. The I controller is the default: on the pendulum the PI form
/// (option pi_beta) cut the rejections by up to 7× but took more steps, so more RHS evaluations
/// in total. After a step that was clipped to land on an output time, the next step starts from
/// the size proposed before the clipping (a clipped step says nothing against it).
/// Every step ends exactly on each output time and on t_end (the step is clipped so that
/// ERKStep's t_n + h is that time, bit for bit): the driver never interpolates, so the
/// constraints hold at every output as at every step end.
///
/// Inconsistent start values (restoration steps). When a step starts off the manifold, the
/// compensation moves the state during the step by D_n = h (k_0 − k_0|no compensation), which does
/// not depend on h (for X = Y = M⁻¹: D_n = −(M⁻¹Cᵀ(C M⁻¹ Cᵀ)⁻¹ P_n, M⁻¹Jᵀ(J M⁻¹ Jᵀ)⁻¹ V_n)). The
/// error of integrating that pull does not shrink with h either — the stage states do not
/// approach y_n as h → 0 — so err ≤ 1 can be out of reach and the step size would collapse
/// (docs/sundials.md, "Two designs…": the first one ends in ARK_ERR_FAILURE there). So the driver
/// models the error of a retried step as err(h) = E + A h^(p+1): from the rejected attempt
/// (h', err') and the retry (h, err) at the same (t_n, y_n) it splits err into the part that the
/// step size controls, A h^(p+1) = (err' − err) r/(1 − r) with r = (h/h')^(p+1), and the rest E.
/// When E ≤ restoration_ratio · ‖D_n‖_w — the error that h cannot remove is a fraction of the
/// correction the step makes, so the violation contracts — the retry is accepted if
/// A h^(p+1) ≤ 1 (a "restoration step"), and the controller works on A h^(p+1). D_n comes free:
/// stage-0 derivatives at the same point are affine in 1/h, and the two attempts give two.
/// Otherwise, and on every first attempt, the test is err ≤ 1. The relaxed test accepts at most
/// err ≤ 1 + restoration_ratio · ‖D_n‖_w; on a consistent start ‖D_n‖_w is of the order of the
/// scaled local error (≲ 1), so it is the usual test there. Without it, the pendulum started at
/// radius 2 fails at the minimum step with every method tried (merson, DP5, BS3).
///
/// RHS evaluations that serve no step, made with compensation suspended (inverse_step() == 0)
/// and reported to the observer like all others: two for the initial-step estimate (when
/// options.initial_step is 0), and the stage 0 that ERKStep evaluates at the end of every
/// rejected attempt (ERKStep does not know that the attempt was rejected).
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
  /// controller (Hairer–Wanner use 0.04 for DOPRI5).
  double pi_beta = 0.0;
  /// Smallest factor by which a rejection shrinks h, in (0, 1).
  double min_shrink = 0.2;
  /// A retried step from an inconsistent start may be accepted on the part of its error estimate
  /// that h controls when the rest is at most this fraction of the correction D_n it makes (see
  /// the top of this file), in (0, 1].
  double restoration_ratio = 0.5;

  /// True when usable; otherwise *why names the field and the valid values (for a method without
  /// an embedding: the methods that have one).
  bool IsValid(std::string* why) const;
};

/// Runs a SteppedRhs on ERKStep with adaptive steps controlled from outside ERKStep (see the top of
/// this file). Promises: every stage of an attempt sees its step start and h; a linear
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
  /// attempt and one stage 0 that serves no step) and all RHS evaluations. Failures
  /// (minimum step, max_steps, a model failure) are reported in the summary, never thrown, except
  /// for bad arguments (Error(kIllInput)). A recoverable model failure (NaN or Inf in a stage)
  /// rejects the attempt like a failed error test and h is cut; when it persists down to the
  /// minimum step, the summary carries that failure's code and message (component and time).
  RunSummary Run(double t0, ConstVectorRef state0, double t_end, double output_every,
                 const OutputFn& output) {
    return Integrate(t0, state0, t_end, output_every, output);
  }
  StepperPromises promises() const override;

  /// Accepted restoration steps of the last run (see the top of this file).
  long restoration_steps() const { return restoration_steps_; }

  /// For tests: receives every RHS evaluation with its step start (see the top of this file for
  /// the evaluations that serve no step).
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
