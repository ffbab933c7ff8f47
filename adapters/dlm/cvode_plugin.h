// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// Constraints for an existing CVODE Adams program (fixed-point corrector). CVODE cannot swap the
/// RHS of an initialised memory, so CvodePlugin::Init takes the place of the program's CVodeInit
/// and the rest stays as the program has it (MyRhs: its RHS for the unconstrained motion, ẋ = y,
/// ẏ = M⁻¹(B + F), and its user data `data`; model: a dlm::MechanicalSystem):
/// \code
///   void* mem = CVodeCreate(CV_ADAMS, ctx);
///   dlm::CvodePlugin plugin(model);
///   plugin.Init(mem, MyRhs, &data, t0, y);  // instead of CVodeInit(mem, MyRhs, t0, y)
///   CVodeSStolerances(mem, 1e-8, 1e-10);    // options after it, as usual
///   SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(y, 0, ctx);
///   CVodeSetNonlinearSolver(mem, nls);
///   CVode(mem, tout, y, &t, CV_NORMAL);     // the program's own loop
/// \endcode
/// Not one-step exact: what it guarantees, and what it does not support, at CvodePlugin.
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

/// Options of CvodePlugin: the order cap and the start phase.
struct DLM_ADAPTERS_EXPORT CvodePluginOptions {
  /// CVodeSetMaxOrd given by Init, 1 … 8 (above 8 the violation grows, cvode_adams_driver.h).
  int max_order = 5;
  /// Whether an inconsistent start is pulled onto the constraints before CVODE starts.
  bool pull_back_start = true;
  /// The start counts as consistent when max(‖P‖∞, ‖V‖∞) ≤ this, > 0.
  double start_tolerance = 1e-10;
  /// Step size of the start phase, ≥ 0 (0: 1e-3 ‖y0‖/‖f(t0, y0)‖ in the RMS norm, at most 1e-3).
  double start_step = 0.0;
  /// Largest number of start-phase steps, ≥ 1.
  int max_start_steps = 20;

  /// True when usable; otherwise *why names the field and the valid values.
  bool IsValid(std::string* why) const;
};

/// How the RHS calls of a run were classified (for tests and diagnostics).
struct DLM_ADAPTERS_EXPORT CvodePluginStats {
  long start_steps = 0;      ///< explicit steps of the start phase
  long initial_calls = 0;    ///< calls with CVodeGetCurrentStep = 0 (compensation off)
  long new_steps = 0;        ///< step starts recovered from a change of CVodeGetNumSteps
  long corrector_calls = 0;  ///< other calls with h > 0 (corrector iterations, retries)
  long restart_calls = 0;    ///< calls at t = t_n with h > 0 (CVODE's order-1 reload)
  int max_order_used = 0;    ///< highest order seen at a step start
};

/// The discrete multiplier attached to a user's CVODE Adams memory (see the top of this file). How
/// it finds each step start in CVODE's calls: docs/notes/cvode_plugin_probe.md. What it
/// guarantees, and what not:
///  * every corrector call of step n+1 sees the compensation terms P_n/h, V_n/h of its own step
///    start (to round-off) and its attempt's h — as the `cvode-adams` stepper (StepperKind);
///  * it is NOT one-step exact: the Adams history carries f values with the compensation terms
///    of earlier steps, so P contracts by a factor per step instead of vanishing
///    (docs/method.md §7.11); the violation stays bounded at the level of CVODE's local error;
///  * the order is capped: Init sets CVodeSetMaxOrd(max_order, 5 by default) and an attempt at
///    an order above 8 (where P grows) stops the run with a message naming CVodeSetMaxOrd;
///  * an inconsistent start is first pulled onto the constraints by explicit steps of the
///    method (merson) before CVODE starts — CVODE then starts at start_time() > t0, the
///    program's y0 is left as it was;
///  * CV_NORMAL outputs are CVODE's interpolants (violation of the size of the local error);
///    the `cvode-adams` stepper's split of the last step before a stop time is not applied;
///  * a fatal failure (a callback's < 0, a singular matrix) stops the run: SUNNonlinSol_FixedPoint
///    6.4.1 reports any failed RHS call as a recoverable convergence failure, so after a fatal
///    one the plugin fails every later call and CVODE gives up with CV_CONV_FAILURE; the cause is
///    last_error().
/// Not supported (CVODE 6.4.1 has no getter that would let the plugin refuse them quietly): BDF,
/// and Newton iteration with a linear solver — the analysis is for Adams with the fixed-point
/// corrector; CVodeSetUserData after Init (the plugin is CVODE's user data; f receives
/// user_data); CVodeReInit (the step count restarts; call Init again instead, which for CVODE
/// 6.4.1 means a fresh CVodeCreate memory).
class DLM_ADAPTERS_EXPORT CvodePlugin {
 public:
  /// `model` must outlive the plugin. Throws Error(kIllInput) for invalid options.
  explicit CvodePlugin(const MechanicalSystem& model,
                       const MultiplierOptions& options = MultiplierOptions(),
                       const CvodePluginOptions& plugin_options = CvodePluginOptions());
  CvodePlugin(const CvodePlugin&) = delete;
  CvodePlugin& operator=(const CvodePlugin&) = delete;
  ~CvodePlugin();

  /// In place of CVodeInit(cvode_mem, f, t0, y0): the start phase if needed, then CVodeInit
  /// with dlm's RHS, CVodeSetUserData(plugin) and CVodeSetMaxOrd. Returns 0 or a negative
  /// ReturnCode value with last_error() set.
  int Init(void* cvode_mem, CVRhsFn f, void* user_data, double t0, N_Vector y0);
  /// CVODE 6.4.1 cannot take its RHS back (CVodeInit on an initialised memory leaks it, and
  /// CVodeReInit takes no f): Detach makes dlm's RHS a pass-through that calls the program's f
  /// with its user data, so the program may continue unconstrained; the plugin must then
  /// outlive the CVODE memory. CVODE's user data stays the plugin, the order cap stays.
  /// Fails (kIllInput) when nothing is attached or the program gave no f.
  int Detach();

  /// Where CVODE started: t0, or the end of the start phase.
  double start_time() const;
  /// The classification of the RHS calls since Init.
  const CvodePluginStats& stats() const;
  /// The message of the last failure (empty when none).
  const std::string& last_error() const;
  /// The code of that failure (kSuccess when none).
  ReturnCode last_error_code() const;
  /// Evaluations, factorisations and the largest violations at step starts so far.
  const RhsCounters& counters() const;
  /// The constrained RHS that wraps the program's (its options, multipliers and counters).
  SteppedRhs& rhs();

  /// CVRhsFn: classifies the call (docs/notes/cvode_plugin_probe.md), then evaluates. user_data:
  /// the plugin.
  static int Rhs(double t, N_Vector y, N_Vector ydot, void* user_data);

 private:
  friend struct internal::PluginAccess;
  /// The start phase: explicit steps until the start is consistent; (t, state) advanced.
  void PullBack(double* t, double* state);
  /// Classifies a call with h > 0 and sets the step start or size.
  void Prepare(double t, double h);
  /// y_n = Σ_k (−h)^k/k! y^(k)(tcur), k = 0 … q, from the predicted Nordsieck array into ystart_.
  void RecoverStepStart(double tcur, double h, int q);
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace dlm

#endif  // DLM_CVODE_PLUGIN_H_
