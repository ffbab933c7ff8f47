// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Constraints for an existing ARKODE ERKStep program: the user keeps their integrator set-up
/// (table, step sizes, tolerances) and their RHS for the UNCONSTRAINED dynamics; dlm wraps that
/// RHS with the discrete multiplier and takes over ERKStep's user-data and post-process slots,
/// chaining the user's own (ERKStep has one slot of each). In a user's program:
///
///     void* mem = ERKStepCreate(MyRhs, t0, y, ctx);           // unchanged set-up …
///     ERKStepSetFixedStep(mem, h);                              // … fixed or adaptive
///     MyConstraints constraints;                                // a dlm::MechanicalSystem
///     dlm::ErkPlugin plugin(constraints);                       // + the dlm lines
///     plugin.Attach(mem, MyRhs, my_user_data, MyPostprocess, t0, y, h);
///     ERKStepEvolve(mem, tout, y, &t, ARK_NORMAL);              // unchanged loop
///
/// MyRhs(t, y, ydot, my_user_data) computes ẋ = y, ẏ = M⁻¹ (B + F) for the state layout of
/// mechanical_system.h; the constraints model supplies P, C, d, Ċy − ḋ and M (its Forces is not
/// used). The stepping RHS is MakeConstrainedRhs(model, options) (constrained_rhs.h): a model
/// that declares its sparsity and a block-diagonal mass gets the sparse back ends, as `dlm run`.
/// Attach swaps the RHS in with ERKStepReInit, which keeps every option already set; the
/// callbacks are StepHook's (step_hook.h), so the step start is recorded exactly as in
/// ErkFixedStepDriver.
///
/// Fixed steps (h > 0): exactly the stepping layer of ErkFixedStepDriver — each step's stages
/// see the compensation terms P_n/h, V_n/h of that step, frozen at its start.
/// Adaptive steps (h = 0): the attempt's h is read from ERKStepGetCurrentStep for stages 1…s−1;
/// stage 0 is evaluated before its step size exists and uses the previous step's h (none for
/// the very first step), so a step leaves b₀ (1 − h/h_prev) P_n behind instead of 0
/// (docs/sundials.md). Attach caps ERKStep's growth factors at 1 + 1/(2 b₀), which keeps that
/// factor below 1/2: the violation still contracts every accepted step and cannot accumulate.
/// For one-step exactness with adaptive steps use ErkAdaptiveDriver, which controls h itself,
/// or ARKStep through ArkStepPlugin (ARKStep evaluates stage 0 inside each attempt).
#ifndef DLM_ERK_PLUGIN_H_
#define DLM_ERK_PLUGIN_H_

#include <arkode/arkode_erkstep.h>

#include <memory>
#include <string>

#include "dlm/adapters_export.h"
#include "dlm/error.h"
#include "dlm/mechanical_system.h"
#include "dlm/multiplier_options.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

namespace internal {
struct PluginAccess;
}  // namespace internal

/// The discrete multiplier attached to a user's ERKStep memory (see the top of this file).
class DLM_ADAPTERS_EXPORT ErkPlugin {
 public:
  /// `model` must outlive the plugin. Throws Error(kIllInput) for invalid options.
  explicit ErkPlugin(const MechanicalSystem& model,
                     const MultiplierOptions& options = MultiplierOptions());
  ErkPlugin(const ErkPlugin&) = delete;
  ErkPlugin& operator=(const ErkPlugin&) = delete;
  ~ErkPlugin();

  /// Attaches to `arkode_mem`, whose RHS `user_rhs` takes `user_data`; `user_postprocess` (may
  /// be null) is the user's post-process-step function, called after dlm's. A null `user_rhs`
  /// makes the model's Forces and Mass give the free motion (ẋ = y, ẏ = M⁻¹ (B + F)). (t0, y0) is
  /// the start; h > 0 the fixed step size, 0 for adaptive stepping. Returns 0, or a negative
  /// ReturnCode value with last_error() set. Call before the first ERKStepEvolve.
  int Attach(void* arkode_mem, ARKRhsFn user_rhs, void* user_data,
             ARKPostProcessFn user_postprocess, double t0, N_Vector y0, double h);
  /// Gives the ERKStep memory back to the program: ERKStepReInit at (t, y) with the program's
  /// RHS, its user data and post-process function (the growth caps of an adaptive Attach
  /// stay; set your own again if you had any). Fails (kIllInput) when nothing is attached or
  /// the program gave no RHS (user_rhs = nullptr). Returns 0 or a negative ReturnCode value.
  int Detach(double t, N_Vector y);

  /// The message of the last failure (empty when none): what went wrong, and at which t.
  const std::string& last_error() const;
  /// The code of that failure (kSuccess when none).
  ReturnCode last_error_code() const;
  /// Evaluations, factorisations and the largest violations at step starts so far.
  const RhsCounters& counters() const;
  /// The constrained RHS that wraps the user's (its options, multipliers and counters).
  SteppedRhs& rhs();

  /// The callbacks given to ERKStep; user_data is the program's, by which the plugin is found
  /// (an unknown pointer: −1, DLMGetLastErrorMessage(NULL) says why).
  static int Rhs(double t, N_Vector y, N_Vector ydot, void* user_data);
  /// ERKStep's post-process-step callback: records the step start, then calls the user's.
  static int PostprocessStep(double t, N_Vector y, void* user_data);

 private:
  friend struct internal::PluginAccess;
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace dlm

#endif  // DLM_ERK_PLUGIN_H_
