// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Constraints for an existing ARKODE ARKStep program in explicit mode (an ERK table through
/// ARKStepCreate(fe, NULL, …)): as ErkPlugin, the program keeps its set-up and its RHS fe for
/// the UNCONSTRAINED motion, and dlm takes over ARKStep's user-data and post-process slots,
/// chaining the program's own:
///
///     void* mem = ARKStepCreate(MyRhs, NULL, t0, y, ctx);   // unchanged set-up …
///     dlm::ArkStepPlugin plugin(model);                      // + the dlm lines
///     plugin.Attach(mem, MyRhs, my_user_data, MyPostprocess, t0, y, h);
///     ARKStepEvolve(mem, tout, y, &t, ARK_NORMAL);           // unchanged loop
///
/// Refused: ImEx or implicit set-ups (an fi, which the attachment would drop) and mass
/// matrices (the model's M is dlm's; ARKStep's would apply twice).
///
/// How ARKStep 6.4.1 calls fe, unlike ERKStep (checked by experiment,
/// docs/notes/cvode_plugin_probe.md):
///  * stage 0 is evaluated inside EVERY attempt, at exactly (t_n, y_n), and
///    ARKStepGetCurrentStep is that attempt's h at every stage (also after rejections);
///  * with the default Hermite interpolant and a post-process function, one extra call per
///    accepted step follows the post-process function, at (t_{n+1}, y_{n+1}), for the
///    interpolant's derivative; it counts in ARKStep's nfe;
///  * the first call (t0, y0) and the initial step estimate have ARKStepGetCurrentStep = 0.
/// Consequences: every call is served with the step start recorded by the post-process function
/// and h from ARKStepGetCurrentStep (0: compensation suspended). Fixed steps (h > 0) are the
/// stepping layer of ErkFixedStepDriver; ADAPTIVE steps (h = 0) are one-step exact too (each
/// stage of the accepted attempt sees P_n/h of its own h) — no growth caps are needed, unlike
/// ErkPlugin. The extra call of a fixed-step run has the same inputs as the next step's stage 0,
/// so its result is kept and stage 0 reuses it (a bitwise check of the state): one constrained
/// evaluation per stage. In adaptive runs the extra call uses the last h (only the interpolant
/// sees it); ARKStepSetInterpolantType(mem, ARK_INTERP_LAGRANGE) removes it.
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

namespace dlm {

namespace internal {
struct PluginAccess;
}  // namespace internal

/// The discrete multiplier attached to a user's explicit ARKStep memory (see the top of this
/// file).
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
  /// Stage-0 evaluations taken from the extra interpolant call (fixed steps).
  long reused_evaluations() const;

  /// ARKRhsFn for fe; user_data is the program's, by which the plugin is found (an unknown
  /// pointer: −1, DLMGetLastErrorMessage(NULL) says why).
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
