/// \file
/// The seam between the multiplier formulations and the SUNDIALS adapters: a right-hand side
/// that serves one step at a time (docs/method.md §3). For a step [t_n, t_n + h] the adapter calls
/// BeginStep(t_n, state_n, h), which freezes the compensation terms P_n and V_n; every RHS
/// evaluation of that step's stages then uses them. MechanicalRhs (x, y state) and FirstOrderRhs
/// (x state) implement it.
#ifndef DLM_STEPPED_RHS_H_
#define DLM_STEPPED_RHS_H_

#include <string>

#include "dlm/mechanical_system.h"
#include "dlm/step_start.h"

namespace dlm {

/// What the evaluations have done so far in a run. Each counter counts exactly what it names.
struct RhsCounters {
  long rhs_evals = 0;       ///< calls of Evaluate (EvaluateForOutput excluded)
  long factorizations = 0;  ///< matrix factorisations made by Evaluate (M or G, C Z Cᵀ, …)
  long step_starts = 0;     ///< calls of BeginStep
  double max_abs_P = 0.0;   ///< max over step starts of ‖P_n‖∞
  double max_abs_V = 0.0;   ///< max over step starts of ‖V_n‖∞
};

/// A right-hand side that serves one step at a time (see the top of this file).
class SteppedRhs {
 public:
  virtual ~SteppedRhs() = default;

  /// Length of the SUNDIALS state vector.
  virtual int state_size() const = 0;
  /// Number of position residuals P (holonomic constraints).
  virtual int num_position_residuals() const = 0;
  /// Number of velocity residuals V (C y − d, then A y − b); 0 for first-order systems.
  virtual int num_velocity_residuals() const = 0;
  /// Number of multipliers λ (and of μ: num_position_residuals()).
  virtual int num_lambda() const = 0;

  /// The residuals P(x,t) and V at (t, state); sizes as above.
  virtual void Violations(double t, const double* state, VectorRef P, VectorRef V) = 0;

  /// Freezes the step start (t_n, state_n) for a step of size h > 0: P_n, V_n for the
  /// compensation terms, and the counters' max violations. Throws Error(kIllInput) for h ≤ 0.
  void BeginStep(double t_n, const double* state_n, double h);
  /// Changes h of the current step start, keeping t_n, P_n, V_n. h > 0.
  void SetStepSize(double h);
  /// Evaluations until the next BeginStep or SetStepSize use no compensation terms (P_n/h and
  /// V_n/h count as zero): for auxiliary calls that serve no step, such as a multistep
  /// integrator's initial calls, where no step size exists yet.
  void SuspendCompensation();
  /// The current step start (t_n, h, P_n, V_n).
  const StepStart& step_start() const { return start_; }
  /// 1/h of the current step start, or 0 while compensation is suspended.
  double inverse_step() const { return inverse_h_; }

  /// state_dot = f(t, state) for the current step start; counts one evaluation. Throws
  /// Error(kSingularMatrix) or Error(kNonFinite) with a message naming the time.
  void Evaluate(double t, const double* state, double* state_dot) {
    ++counters_.rhs_evals;
    Compute(t, state, state_dot, /*count=*/true);
  }
  /// As Evaluate into internal scratch storage, counting nothing: for reporting the multipliers
  /// at an output time.
  virtual void EvaluateForOutput(double t, const double* state) = 0;

  /// λ of the last evaluation, in docs/method.md's signs.
  virtual const Vector& lambda() const = 0;
  /// μ of the last evaluation, in docs/method.md's signs.
  virtual const Vector& mu() const = 0;

  /// Which linear-algebra back end solves C Z Cᵀ, and why it was chosen (for --stats).
  virtual std::string LinearSolverDescription() const { return "dense"; }

  /// What the evaluations have done since construction or the last ResetCounters().
  const RhsCounters& counters() const { return counters_; }
  /// Sets every counter to zero.
  void ResetCounters() { counters_ = RhsCounters(); }

 protected:
  /// Sizes the step-start storage; call from the derived constructor.
  void InitStepStart(int num_P, int num_V);
  /// The formulation's evaluation; increments counters().factorizations when `count`.
  virtual void Compute(double t, const double* state, double* state_dot, bool count) = 0;
  /// The counters, for the derived classes' evaluations.
  RhsCounters& mutable_counters() { return counters_; }

 private:
  StepStart start_;
  double inverse_h_ = 0.0;
  RhsCounters counters_;
};

}  // namespace dlm

#endif  // DLM_STEPPED_RHS_H_
