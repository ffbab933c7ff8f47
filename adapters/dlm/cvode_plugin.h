// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// Constraints for an existing CVODE program. Init replaces the program's CVodeInit, ReInit its
/// CVodeReInit; everything else stays the program's: BDF or Adams, Newton with any linear solver
/// (its Jacobian of the UNCONSTRAINED f, or CVODE's difference quotients) or fixed point; its
/// Jacobian and root functions get its own user_data (MyRhs: the unconstrained motion ẋ = y,
/// ẏ = M⁻¹(B + F); model: a dlm::MechanicalSystem):
/// \code
///   void* mem = CVodeCreate(CV_BDF, ctx);
///   dlm::CvodePlugin plugin(model);
///   plugin.Init(mem, MyRhs, &data, t0, y);  // instead of CVodeInit(mem, MyRhs, t0, y)
///   CVodeSStolerances(mem, 1e-8, 1e-10);    // options after it, as usual
///   CVode(mem, tout, y, &t, CV_NORMAL);     // the program's own loop
/// \endcode
/// BDF: the constraints are imposed at CVODE's corrector; Adams: at the step start (bounded, not
/// exact). What each guarantees, and what not: at CvodePlugin.
// clang-format on
#ifndef DLM_CVODE_PLUGIN_H_
#define DLM_CVODE_PLUGIN_H_

#include <cvode/cvode.h>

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

/// Options of CvodePlugin.
struct DLM_ADAPTERS_EXPORT CvodePluginOptions {
  /// Adams: CVodeSetMaxOrd given by Init, 1 … 8 (above 8 the violation grows). BDF: not used.
  int max_order = 5;
  /// Whether an inconsistent start is pulled onto the constraints before CVODE starts.
  bool pull_back_start = true;
  /// The start counts as consistent when max(‖P‖∞, ‖V‖∞) ≤ this, > 0.
  double start_tolerance = 1e-10;
  /// Step size of the start phase, ≥ 0 (0: 1e-3 ‖y0‖/‖f(t0, y0)‖ in the RMS norm, at most 1e-3).
  double start_step = 0.0;
  /// Largest number of start-phase steps, ≥ 1.
  int max_start_steps = 20;
  /// BDF: CVODE's local error estimate is projected onto the constraints' tangent space
  /// (CVodeSetProjFn with CVodeSetProjErrEst; the state is left as the corrector made it).
  bool project_error_estimate = true;
  /// BDF: the corrector's term −∂V/∂x·(a_x + γ ẋ − x)/γ (SteppedRhs::set_corrector_coupling):
  /// Newton converges with the program's Jacobian of its unconstrained f, and V follows P.
  bool corrector_coupling = true;
  /// Non-finite values at ever smaller steps near one time before the run stops, ≥ 1.
  int max_nonfinite_retries = 10;

  /// True when usable; otherwise *why names the field and the valid values.
  bool IsValid(std::string* why) const;
};

/// How the RHS calls of a run were classified (for tests and diagnostics).
struct DLM_ADAPTERS_EXPORT CvodePluginStats {
  bool bdf = false;          ///< the method found at Init (false: Adams)
  long start_steps = 0;      ///< explicit steps of the start phase
  long initial_calls = 0;    ///< calls outside a step (CVODE's f(t0, y0), its h0 estimate)
  long new_steps = 0;        ///< Adams: step starts recovered from a change of CVodeGetNumSteps
  long corrector_calls = 0;  ///< calls inside a step attempt (BDF: at the corrector)
  long jacobian_calls = 0;   ///< BDF: corrector calls of difference-quotient Jacobians
  long restart_calls = 0;    ///< calls at t = t_n of cvDoErrorTest's order-1 reload
  long corrected_states = 0; ///< BDF: corrected states seen (CVODE's projection call)
  int max_order_used = 0;    ///< Adams: highest order seen at a step start
};

/// The discrete multiplier attached to a user's CVODE memory (see the top of this file). How it
/// tells CVODE's calls apart: docs/notes/cvode_plugin_probe.md. What it guarantees, and what not:
///  * BDF (Newton with any linear solver, or fixed point): every call inside a nonlinear solve
///    imposes the constraints at the corrector's solution (docs/method.md §7.12), so after every
///    accepted step P and V are at the nonlinear solver's tolerance: at CVODE's default settings
///    a few rtol with Newton (a few hundred with CVODE's difference-quotient Jacobian), round-off
///    in P with fixed point (docs/notes/cvode_plugin_levels.md). dlm sets CVodeSetNlsRhsFn and
///    CVodeSetProjFn (the error estimate is projected, the state left as it is);
///  * Adams: every corrector call sees its step start's compensation terms, the start recovered
///    with the order CVODE uses (docs/method.md §7.11); not one-step exact, bounded at the level
///    of the local error; Init sets CVodeSetMaxOrd(max_order, 5 by default);
///  * an inconsistent start (Init, ReInit) is first pulled onto the constraints by explicit
///    Merson steps; CVODE then starts at start_time() > t0, the program's y0 is left as it was;
///  * outputs at a stop time are step ends; CV_NORMAL outputs without one and CVodeGetDky are
///    CVODE's interpolants, off the constraints by about the tolerance;
///  * misuse is reported, never a crash: CVodeSetUserData after Init or a destroyed plugin makes
///    dlm's RHS fail (CVODE returns CV_RHSFUNC_FAIL or CV_FIRST_RHSFUNC_ERR); CVodeInit after
///    Init is named at the next step or the next C API query; a plain CVodeReInit with an
///    inconsistent start stops at CVODE's first call with a message naming ReInit; a non-finite
///    value that persists while CVODE cuts the step ends the run after max_nonfinite_retries.
class DLM_ADAPTERS_EXPORT CvodePlugin {
 public:
  /// `model` must outlive the plugin. Throws Error(kIllInput) for invalid options.
  explicit CvodePlugin(const MechanicalSystem& model,
                       const MultiplierOptions& options = MultiplierOptions(),
                       const CvodePluginOptions& plugin_options = CvodePluginOptions());
  CvodePlugin(const CvodePlugin&) = delete;
  CvodePlugin& operator=(const CvodePlugin&) = delete;
  /// Unregisters the plugin: a later CVODE call of dlm's RHS fails cleanly (CVODE returns an
  /// RHS failure; DLMGetLastErrorMessage(NULL) says why).
  ~CvodePlugin();

  /// In place of CVodeInit(cvode_mem, f, t0, y0) on a memory from CVodeCreate (BDF or Adams),
  /// not initialised yet: the start phase if needed, then CVodeInit with dlm's RHS and
  /// CVodeSetUserData(user_data) (user_data identifies the plugin: one attached memory per
  /// pointer). Returns 0 or a negative ReturnCode value with last_error() set.
  int Init(void* cvode_mem, CVRhsFn f, void* user_data, double t0, N_Vector y0);
  /// In place of CVodeReInit(cvode_mem, t0, y0) for a memory given to Init: a new start,
  /// consistent or not (an inconsistent one is pulled onto the constraints first).
  int ReInit(void* cvode_mem, double t0, N_Vector y0);
  /// CVODE cannot take its RHS back: Detach makes dlm's RHS a pass-through that calls the
  /// program's f, so the program may continue unconstrained; the plugin must then outlive the
  /// CVODE memory. Fails (kIllInput) when nothing is attached or the program gave no f.
  int Detach();

  /// Where CVODE started: t0, or the end of the start phase.
  double start_time() const;
  /// The classification of the RHS calls since Init.
  const CvodePluginStats& stats() const;
  /// The message of the last failure (empty when none).
  const std::string& last_error() const;
  /// The code of that failure (kSuccess when none).
  ReturnCode last_error_code() const;
  /// Evaluations, factorisations and the largest violations (Adams: at step starts; BDF: at
  /// the corrected states) so far.
  const RhsCounters& counters() const;
  /// The constrained RHS that wraps the program's (its options, multipliers and counters).
  SteppedRhs& rhs();

 private:
  friend struct internal::PluginAccess;
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace dlm

#endif  // DLM_CVODE_PLUGIN_H_
