// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// Constraints for an existing ARKODE ARKStep program in explicit mode (an ERK table through
/// ARKStepCreate(fe, NULL, …)): as with ErkPlugin, the program keeps its set-up and its RHS fe for
/// the UNCONSTRAINED motion, and dlm takes over ARKStep's user-data and post-process slots,
/// chaining the program's own (MyPostprocess may be NULL; model: a dlm::MechanicalSystem):
/// \code
///   void* mem = ARKStepCreate(MyRhs, nullptr, t0, y, ctx);      // unchanged set-up
///   dlm::ArkStepPlugin plugin(model);
///   plugin.Attach(mem, MyRhs, &data, MyPostprocess, t0, y, h);  // h > 0 fixed, 0 adaptive
///   ARKStepEvolve(mem, tout, y, &t, ARK_NORMAL);                 // unchanged loop
/// \endcode
/// Fixed steps are one-step exact; adaptive ones too on SUNDIALS 6.4 (ARKStep evaluates stage 0
/// in every attempt, with its h), on 7.x at first attempts only (docs/sundials.md "SUNDIALS
/// 7.1.1"). Refused: ImEx or implicit set-ups (an fi) and mass matrices. How ARKStep 6.4 calls
/// fe, and what the plugin makes of it: docs/notes/cvode_plugin_probe.md.
// clang-format on
#ifndef DLM_ARKSTEP_PLUGIN_H_
#define DLM_ARKSTEP_PLUGIN_H_

#include <arkode/arkode_arkstep.h>

#include <memory>
#include <string>

#include "dlm/adapters_export.h"
#include "dlm/error.h"
#include "dlm/mechanical_system.h"
#include "dlm/multiplier_options.h"
#include "dlm/stepped_rhs.h"
#include "dlm/version.h"  // checks the SUNDIALS headers' major version

namespace dlm {

namespace internal {
struct PluginAccess;
}  // namespace internal

/// The discrete multiplier attached to a user's explicit ARKStep memory (see the top of this
/// file). Every call is served with the step start recorded by the post-process function and h
/// from ARKStepGetCurrentStep (0: compensation suspended), so no growth caps are needed, unlike
/// ErkPlugin. With the default Hermite interpolant ARKStep 6.4 makes one extra call per step
/// after the post-process function; in fixed steps its result is reused for the next stage 0
/// (reused_evaluations), in adaptive runs it uses the last h (only the interpolant sees it):
/// ARKStepSetInterpolantType(mem, ARK_INTERP_LAGRANGE) removes it. SUNDIALS 7.x evaluates stage
/// 0 once per step (a retry reuses it, so adaptive steps are exact on first attempts only) and
/// makes no extra call: docs/sundials.md "SUNDIALS 7.1.1".
class DLM_ADAPTERS_EXPORT ArkStepPlugin {
 public:
  /// `model` must outlive the plugin. Throws Error(kIllInput) for invalid options.
  explicit ArkStepPlugin(const MechanicalSystem& model,
                         const MultiplierOptions& options = MultiplierOptions());
  ArkStepPlugin(const ArkStepPlugin&) = delete;
  ArkStepPlugin& operator=(const ArkStepPlugin&) = delete;
  ~ArkStepPlugin();

  /// Attaches to `arkode_mem` as ErkPlugin::Attach does (fe the program's explicit RHS, may be
  /// null; h > 0 fixed steps, 0 adaptive), with ARKStepReInit(mem, dlm's fe, NULL, t0, y0).
  /// Returns 0, or a negative ReturnCode value with last_error() set (ImEx, a mass matrix, a
  /// bad state).
  int Attach(void* arkode_mem, ARKRhsFn fe, void* user_data, ARKPostProcessFn user_postprocess,
             double t0, N_Vector y0, double h);
  /// Gives the memory back: ARKStepReInit(mem, fe, NULL, t, y), the program's user data and
  /// post-process function. Fails (kIllInput) when nothing is attached or fe was null.
  int Detach(double t, N_Vector y);

  /// The message of the last failure (empty when none).
  const std::string& last_error() const;
  /// The code of that failure (kSuccess when none).
  ReturnCode last_error_code() const;
  /// Evaluations, factorisations and the largest violations at step starts so far.
  const RhsCounters& counters() const;
  /// The constrained RHS that wraps the program's (its options, multipliers and counters).
  SteppedRhs& rhs();
  /// Where ARKStep starts: t0, or, with adaptive steps on SUNDIALS 7 and an inconsistent start,
  /// the end of the start phase that pulled it onto the constraints (fixed Merson steps).
  double start_time() const;
  /// The steps of that start phase (0 for a consistent start, fixed steps or SUNDIALS 6.4).
  long start_steps() const;
  /// Stage-0 evaluations taken from the extra interpolant call (fixed steps).
  long reused_evaluations() const;

  /// ARKRhsFn for fe; user_data is the plugin.
  static int Rhs(double t, N_Vector y, N_Vector ydot, void* user_data);
  /// ARKStep's post-process-step callback: records the step start, then calls the user's.
  static int PostprocessStep(double t, N_Vector y, void* user_data);

 private:
  friend struct internal::PluginAccess;
  /// Throws Error(kIllInput) for an implicit part or a mass matrix in `arkode_mem`.
  static void RequireExplicit(void* arkode_mem);
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace dlm

#endif  // DLM_ARKSTEP_PLUGIN_H_
