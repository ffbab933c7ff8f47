// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The one stepper seam of the adapters: every way dlm integrates a SteppedRhs — ERKStep with
/// fixed steps (ErkFixedStepDriver), ERKStep with dlm's own step-size control
/// (ErkAdaptiveDriver), CVODE Adams and BDF (CvodeAdamsDriver) — and, through a thin adapter in the
/// comparisons, the IDA and CVODE-projection baselines, behind one interface:
///
///     auto rhs = dlm::MakeConstrainedRhs(model, multipliers);       // the core's entry point
///     dlm::StepperOptions o;                                        // kind, method, h or
///     tolerances o.kind = dlm::StepperKind::kErkAdaptive; o.rtol = 1e-8; o.atol = 1e-10; auto
///     stepper = dlm::MakeStepper(rhs.get(), o); dlm::RunSummary s = stepper->Run(t0, state0,
///     t_end, output_every, output);
///
/// Run integrates from (t0, state0) to t_end and calls `output` at t0 (step 0), at every output
/// time t0 + k·output_every (k = 1, 2, …) and at t_end, or after every accepted step when
/// output_every is 0. Every output time is a step end, never an interpolated point (the
/// baselines' adapter documents its own). Failures are reported in the summary, never thrown,
/// except for bad arguments (Error(kIllInput)). RunSummary::wall_seconds is measured by
/// RunClock (run_clock.h) the same way for every stepper.
///
/// Each stepper declares the promises it keeps (StepperPromises); the conformance suite
/// (tests/stepper_conformance_test.cc) checks every declared promise for every stepper.
#ifndef DLM_STEPPER_H_
#define DLM_STEPPER_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dlm/adapters_export.h"
#include "dlm/run_summary.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

/// The violation limit of a run: a step start with ‖P_n‖∞ or ‖V_n‖∞ above
///   limit = max(growth · (that norm at the first step start), floor)
/// stops the run with kUnstable. A stable run of the discrete multiplier keeps the violations at
/// the level of the truncation error (or pulls an inconsistent start back), far below it.
struct DLM_ADAPTERS_EXPORT GrowthLimits {
  double growth = 1e6;  ///< > 1, or 0 to switch the monitor off
  double floor = 1.0;   ///< > 0: violations below it are never called a blow-up

  /// True when usable; otherwise *why names the field.
  bool IsValid(std::string* why) const;
};


class StageObserver;

/// Called after step `step` (0: the start) at the integrator's time t with the state there.
using OutputFn = std::function<void(long step, double t, const double* state)>;

/// Which of dlm's steppers integrates (see the top of this file).
enum class StepperKind {
  kErkFixed,     ///< "erk-fixed": ERKStep, fixed steps of size h (ErkFixedStepDriver)
  kErkAdaptive,  ///< "erk-adaptive": ERKStep, h controlled by dlm from rtol/atol
                 ///< (ErkAdaptiveDriver)
  kCvodeAdams,   ///< "cvode-adams": CVODE's Adams method, fixed-point corrector (CvodeAdamsDriver)
  kCvodeBdf,     ///< "cvode-bdf": CVODE's BDF, Newton, constraints at the corrector (same driver)
};

/// "erk-fixed", "erk-adaptive", "cvode-adams", "cvode-bdf".
DLM_ADAPTERS_EXPORT const char* ToString(StepperKind kind);
/// Parses a name of ToString; false (and *kind unchanged) for an unknown name.
DLM_ADAPTERS_EXPORT bool FromString(const std::string& name, StepperKind* kind);
/// The names of every StepperKind, in declaration order.
DLM_ADAPTERS_EXPORT std::vector<std::string> StepperKindNames();

/// What MakeStepper sets up. Fields a kind does not use are ignored by it.
struct DLM_ADAPTERS_EXPORT StepperOptions {
  /// The stepper.
  StepperKind kind = StepperKind::kErkFixed;
  /// The explicit Runge–Kutta table (MethodNames(); with an embedding, EmbeddedMethodNames(),
  /// for kErkAdaptive). Not used by kCvodeAdams.
  std::string method = "merson";
  /// kErkFixed: the step size h > 0; t_end − t0 and output_every must be whole multiples of it.
  double h = 0.01;
  /// kErkAdaptive, kCvodeAdams, kCvodeBdf: relative tolerance of the local error test, > 0.
  double rtol = 1e-6;
  /// kErkAdaptive, kCvodeAdams, kCvodeBdf: absolute tolerance (every state component), > 0.
  double atol = 1e-9;
  /// kErkFixed: the run stops with kUnstable when the violations grow beyond these limits.
  GrowthLimits growth;
  /// kCvodeAdams: the highest Adams order, 1 … 12 (above 8 P grows; cvode_adams_driver.h).
  /// kCvodeBdf: the highest BDF order, 1 … 5.
  int max_order = 5;
  /// kCvodeBdf: Newton's linear solver, "auto", "dense" or "spgmr" (cvode_adams_driver.h).
  std::string linear_solver = "auto";

  /// True when usable for `kind`; otherwise *why names the field and the valid values.
  bool IsValid(std::string* why) const;
};

/// The promises a stepper keeps, each checked by the conformance suite where it is declared
/// (docs/method.md §4 for why the method keeps them).
struct DLM_ADAPTERS_EXPORT StepperPromises {
  /// Every RHS evaluation that serves a step sees that step's start (t_n, state_n) and its h:
  /// stage 0 at exactly (t_n, state_n), the others at t_n + c_i h.
  bool stages_see_their_step_start = false;
  /// A linear constraint is met to round-off after ONE step from an inconsistent start.
  bool one_step_exact_for_linear_constraints = false;
  /// k + 1 for a method of order k: at consistent starts P(x_{n+1}) = O(h^{k+1}), so halving h
  /// divides the violation by about 2^{k+1}; 0 when there is no fixed h to halve (error control).
  int violation_order = 0;
  /// An inconsistent start (positions and velocities off the manifold) is pulled back onto it.
  bool pulls_back_inconsistent_start = false;
  /// Steps after the first allocate no heap memory.
  bool allocation_free_steps = false;
  /// A failing model callback stops the run; the summary carries its code and message.
  bool reports_callback_failures = true;
  /// > 0: after every accepted step max(‖P‖∞, ‖V‖∞) ≤ this (an implicit method with the
  /// constraints imposed at its corrector: the nonlinear solver's tolerance); 0: not declared.
  double step_end_violation = 0.0;
};

/// One integrator behind the seam (see the top of this file).
class DLM_ADAPTERS_EXPORT Stepper {
 public:
  virtual ~Stepper() = default;

  /// Integrates from (t0, state0) to t_end (see the top of this file for the output times):
  /// Integrate of the stepper. (Not virtual, so that a driver may keep a Run of its own with
  /// other arguments — ErkFixedStepDriver's step counts — without an ambiguous overload.)
  RunSummary Run(double t0, ConstVectorRef state0, double t_end, double output_every,
                 const OutputFn& output) {
    return Integrate(t0, state0, t_end, output_every, output);
  }
  /// The promises this stepper keeps (see StepperPromises).
  virtual StepperPromises promises() const = 0;
  /// For tests: receives every RHS evaluation with its step start (nullptr: none). Steppers
  /// that evaluate no SteppedRhs (the baselines) ignore it.
  virtual void set_observer(StageObserver* observer) = 0;

 protected:
  /// The stepper's Run (same contract).
  virtual RunSummary Integrate(double t0, ConstVectorRef state0, double t_end, double output_every,
                               const OutputFn& output) = 0;
};

/// The stepper of options.kind on `rhs`, which must outlive it. Throws Error(kIllInput) for
/// invalid options (the message names the field).
DLM_ADAPTERS_EXPORT std::unique_ptr<Stepper> MakeStepper(SteppedRhs* rhs, const StepperOptions& options);

/// value / h when it is a whole number k ≥ 1 (to 1e-9 relative); otherwise throws
/// Error(kIllInput) naming `value_name` and `h_name` (flag or field names) and both values.
DLM_ADAPTERS_EXPORT long WholeMultiple(double value, double h, const char* value_name, const char* h_name);

}  // namespace dlm

#endif  // DLM_STEPPER_H_
