/// \file
/// Fixed-step integration of a constrained system with ARKODE ERKStep through the stepping layer
/// (StepHook): the explicit Runge–Kutta method by name, the step size h, and a loop of
/// ERKStepEvolve(…, ARK_ONE_STEP) calls with output every k steps.
#ifndef DLM_ERK_FIXED_STEP_DRIVER_H_
#define DLM_ERK_FIXED_STEP_DRIVER_H_

#include <functional>
#include <string>

#include "dlm/growth_monitor.h"
#include "dlm/run_summary.h"
#include "dlm/step_hook.h"
#include "dlm/stepped_rhs.h"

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

/// Called after step `step` (0: the start) at ARKODE's time t with the state (x, y) there.
using OutputFn = std::function<void(long step, double t, const double* state)>;

/// Runs a SteppedRhs on ERKStep with fixed steps of size h.
class ErkFixedStepDriver {
 public:
  /// `rhs` must outlive the driver. Throws Error(kIllInput) for invalid options.
  ErkFixedStepDriver(SteppedRhs* rhs, const FixedStepOptions& options);

  /// Takes `num_steps` steps of size h from (t0, state0), calling `output` at the start and after
  /// every `output_every`-th step (and after the last). Failures are reported in the summary,
  /// never thrown, except for bad arguments (Error(kIllInput)).
  RunSummary Run(double t0, ConstVectorRef state0, long num_steps, long output_every,
                 const OutputFn& output);

  /// For tests: receives every RHS evaluation with its step start.
  void set_observer(StageObserver* observer) { hook_.set_observer(observer); }

 private:
  SteppedRhs* rhs_;
  FixedStepOptions options_;
  StepHook hook_;
};

}  // namespace dlm

#endif  // DLM_ERK_FIXED_STEP_DRIVER_H_
