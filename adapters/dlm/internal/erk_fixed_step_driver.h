// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Fixed-step integration of a constrained system with ARKODE ERKStep through the stepping layer
/// (StepHook): the explicit Runge–Kutta method by name, the step size h, and a loop of
/// ERKStepEvolve(…, ARK_ONE_STEP) calls with output every k steps. A Stepper (stepper.h).
#ifndef DLM_ERK_FIXED_STEP_DRIVER_H_
#define DLM_ERK_FIXED_STEP_DRIVER_H_

#include <functional>
#include <string>

#include "dlm/internal/growth_monitor.h"
#include "dlm/run_summary.h"
#include "dlm/internal/step_hook.h"
#include "dlm/stepped_rhs.h"
#include "dlm/stepper.h"

namespace dlm {

/// Options of ErkFixedStepDriver: the method and the step size.
struct FixedStepOptions {
  /// An explicit Runge–Kutta method, one of MethodNames() (butcher_tables.h).
  std::string method = "merson";
  /// The fixed step size h, > 0.
  double h = 0.01;
  /// The run stops with kUnstable when the violations grow beyond these limits (growth_monitor.h).
  GrowthLimits growth;

  /// True when usable; otherwise *why names the field and the valid values.
  bool IsValid(std::string* why) const;
};

/// Runs a SteppedRhs on ERKStep with fixed steps of size h. Promises (StepperPromises): every
/// stage sees its step start; linear scleronomic constraints met to round-off after one step
/// (rheonomic ones up to the quadrature error of the weights); violation order k + 1 for a
/// method of order k (proved by the paper for forward Euler, RK2 and RK4, conjectured for other
/// orders; docs/method.md §4, promise 2); inconsistent starts pulled back; no allocation per
/// step; callback failures stop the run with their message.
class ErkFixedStepDriver : public Stepper {
 public:
  /// `rhs` must outlive the driver. Throws Error(kIllInput) for invalid options.
  ErkFixedStepDriver(SteppedRhs* rhs, const FixedStepOptions& options);

  /// Takes `num_steps` steps of size h from (t0, state0), calling `output` at the start and after
  /// every `output_every`-th step (and after the last). Failures are reported in the summary,
  /// never thrown, except for bad arguments (Error(kIllInput)).
  RunSummary Run(double t0, ConstVectorRef state0, long num_steps, long output_every,
                 const OutputFn& output);
  StepperPromises promises() const override;

  /// For tests: receives every RHS evaluation with its step start.
  void set_observer(StageObserver* observer) override { hook_.set_observer(observer); }

 protected:
  /// The Stepper form (Stepper::Run): t_end − t0 and output_every (0: every step) must be whole
  /// multiples of h (Error(kIllInput) otherwise); then Run with the step counts.
  RunSummary Integrate(double t0, ConstVectorRef state0, double t_end, double output_every,
                       const OutputFn& output) override;

 private:
  SteppedRhs* rhs_;
  FixedStepOptions options_;
  StepHook hook_;
};

}  // namespace dlm

#endif  // DLM_ERK_FIXED_STEP_DRIVER_H_
