// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The stepping layer's glue to ARKODE ERKStep: the RHS callback and the post-process-step
/// callback that together give every RHS evaluation the step start (t_n, x_n, y_n) and the step
/// size h of the step it serves (docs/method.md §3).
///
/// In ERKStep 6.4.1 (docs/sundials.md "ERKStep stage 0"): stage 0 of step n+1 is evaluated at
/// the end of step n; the step-size getter returns 0 at the first call; and tables whose last node
/// is c_s = 1 (rk4, merson, heun, …) get their last stage copied into the next step's stage 0
/// (upstream issue #311) unless a post-process-step function is set. StepHook therefore
///   * keeps h itself (SetStepSize), never asking ERKStep for it;
///   * records the step start in PostprocessStep, which ERKStep runs once per accepted step
///     before stage 0 of the next one — and whose presence also disables the faulty stage copy,
///     so stage 0 is a fresh evaluation at exactly (t_{n+1}, y_{n+1}).
#ifndef DLM_STEP_HOOK_H_
#define DLM_STEP_HOOK_H_

#include <sundials/sundials_nvector.h>

#include "dlm/internal/callback_guard.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

/// Receives every RHS evaluation made through a StepHook, with the step start that served it.
/// For tests and diagnostics; the default hook has none.
class StageObserver {
 public:
  virtual ~StageObserver() = default;
  /// One evaluation f(t, state) = state_dot, made for the step that `start` describes.
  virtual void OnStage(double t, const double* state, const double* state_dot,
                       const StepStart& start) = 0;
};

/// The RHS and post-process-step callbacks of ERKStep for a SteppedRhs (see the top of this file).
class StepHook {
 public:
  /// `rhs` must outlive the hook. The hook is the ERKStep user data.
  explicit StepHook(SteppedRhs* rhs) : rhs_(rhs) {}

  /// Records the first step start (t0, state0) with step size h; call before the first step.
  void Start(double t0, const double* state0, double h);
  /// The step size of the steps that follow (fixed-step mode: the one h of the run).
  void SetStepSize(double h);

  /// ARKRhsFn: ydot = f(t, y) with the current step start. user_data is the StepHook.
  static int Rhs(double t, N_Vector y, N_Vector ydot, void* user_data);
  /// ARKPostProcessFn: records (t_{n+1}, y_{n+1}) as the next step start. user_data is the hook.
  static int PostprocessStep(double t, N_Vector y, void* user_data);

  /// The right-hand side the callbacks serve.
  SteppedRhs& rhs() { return *rhs_; }
  /// The last failure of a callback since Start, with its message.
  const CallbackError& error() const { return error_; }
  /// For tests and the adaptive driver: receives every RHS evaluation with its step start
  /// (nullptr: none).
  void set_observer(StageObserver* observer) { observer_ = observer; }
  /// Whether a recoverable failure may be returned as such (> 0) so that the integrator retries
  /// with a smaller step. Off by default: a fixed-step run cannot retry, so there every failure
  /// is fatal (−1) and the run stops with the message.
  void set_allow_retry(bool allow) { allow_retry_ = allow; }

 private:
  SteppedRhs* rhs_;
  double h_ = 0.0;
  CallbackError error_;
  StageObserver* observer_ = nullptr;
  bool allow_retry_ = false;
};

}  // namespace dlm

#endif  // DLM_STEP_HOOK_H_
