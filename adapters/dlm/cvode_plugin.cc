// SPDX-License-Identifier: BSD-3-Clause
// The CVODE plugin: dlm's RHS given to CVodeInit, the step start recovered inside the RHS from
// a change of CVODE's step count and its Nordsieck history (reasons: cvode_plugin.h).
#include "dlm/cvode_plugin.h"

#include "dlm/internal/plugin_access.h"
#include "dlm/internal/plugin_link.h"
#include "dlm/internal/start_phase.h"
#include "dlm/internal/sundials_handles.h"

#include <nvector/nvector_serial.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "dlm/internal/option_checks.h"

namespace dlm {

// The plugin's state, behind the public class (docs/api.md: the installed headers hold
// contracts only).
struct CvodePlugin::State {
  State(const MechanicalSystem& model, const MultiplierOptions& multipliers,
        const CvodePluginOptions& plugin_options)
      : link(model, multipliers), options(plugin_options) {}

  PluginLink link;
  CvodePluginOptions options;
  CvodePluginStats stats;
  void* cvode_mem = nullptr;
  long recorded_steps = 0;  ///< CVodeGetNumSteps at the recorded step start
  double start_time = 0.0;
  bool detached = false;
  internal::NVectorHandle ystart;  ///< recovered y_n
  internal::NVectorHandle dky;     ///< scratch for CVodeGetDky
};

bool CvodePluginOptions::IsValid(std::string* why) const {
  std::ostringstream os;
  if (max_order < 1 || max_order > 8) {
    os << "max_order = " << max_order << ": expected 1 … 8 (above 8 the violation grows)";
  } else if (const std::string start = internal::StartPhaseProblem(
                 "start_tolerance", start_tolerance, start_step, max_start_steps);
             !start.empty()) {
    os << start;
  } else {
    return true;
  }
  *why = os.str();
  return false;
}

CvodePlugin::CvodePlugin(const MechanicalSystem& model, const MultiplierOptions& options,
                         const CvodePluginOptions& plugin_options)
    : state_(std::make_unique<State>(model, options, plugin_options)) {
  std::string why;
  if (!state_->options.IsValid(&why)) throw Error(ReturnCode::kIllInput, "CvodePluginOptions: " + why);

}

CvodePlugin::~CvodePlugin() = default;

double CvodePlugin::start_time() const { return state_->start_time; }
const CvodePluginStats& CvodePlugin::stats() const { return state_->stats; }
const std::string& CvodePlugin::last_error() const { return state_->link.last_error().message(); }
ReturnCode CvodePlugin::last_error_code() const { return state_->link.last_error().code(); }
const RhsCounters& CvodePlugin::counters() const { return state_->link.rhs().counters(); }
SteppedRhs& CvodePlugin::rhs() { return state_->link.rhs(); }

void CvodePlugin::PullBack(double* t, double* state) {
  internal::StartPhaseOptions start;
  start.tolerance = state_->options.start_tolerance;
  start.step = state_->options.start_step;
  start.max_steps = state_->options.max_start_steps;
  start.who = "CvodePlugin::Init";
  state_->stats.start_steps = internal::RunStartPhase(state_->link.rhs(), start, t, state);
}

int CvodePlugin::Init(void* cvode_mem, CVRhsFn f, void* user_data, double t0, N_Vector y0) {
  state_->link.ClearErrors();
  const char* who = "CvodePlugin::Init";
  state_->stats = CvodePluginStats();
  state_->detached = false;
  try {
    RequireMemory(cvode_mem, who, "cvode_mem");
    if (!std::isfinite(t0))
      throw Error(ReturnCode::kIllInput, std::string(who) + ": t0 is not finite");
    state_->link.Connect(who, f, user_data, y0);
    // The start values (possibly pulled onto the constraints) in a clone of the program's y0.
    state_->ystart.reset(N_VClone(y0));
    state_->dky.reset(N_VClone(y0));
    if (!state_->ystart || !state_->dky)
      throw Error(ReturnCode::kInternal, std::string(who) + ": N_VClone failed");
    double* start = N_VGetArrayPointer(state_->ystart.get());
    std::copy(N_VGetArrayPointer(y0), N_VGetArrayPointer(y0) + N_VGetLength(y0), start);
    double t = t0;
    if (state_->options.pull_back_start) PullBack(&t, start);
    state_->start_time = t;
    state_->link.rhs().ResetCounters();
    if (CVodeInit(cvode_mem, &CvodePlugin::Rhs, t, state_->ystart.get()) != CV_SUCCESS ||
        CVodeSetUserData(cvode_mem, this) != CV_SUCCESS ||
        CVodeSetMaxOrd(cvode_mem, state_->options.max_order) != CV_SUCCESS) {
      throw Error(ReturnCode::kIntegratorFailure,
                  std::string(who) +
                      ": CVODE refused CVodeInit, CVodeSetUserData or "
                      "CVodeSetMaxOrd (is cvode_mem from CVodeCreate(CV_ADAMS) "
                      "and not initialised yet?)");
    }
    state_->cvode_mem = cvode_mem;
    state_->recorded_steps = 0;
    StepHook& hook = state_->link.hook();
    hook.set_allow_retry(true);  // CVODE retries a recoverable failure with a smaller step
    hook.Start(t, start, 1.0);   // the first corrector call sets h
    state_->link.rhs().SuspendCompensation();
  } catch (const Error& e) {
    return state_->link.Fail(e);
  }
  return 0;
}

int CvodePlugin::Detach() {
  state_->link.ClearErrors();
  try {
    state_->link.RequireDetachable("CvodePlugin::Detach", state_->cvode_mem);
  } catch (const Error& e) {
    return state_->link.Fail(e);
  }
  state_->detached = true;
  return 0;
}

void CvodePlugin::RecoverStepStart(double tcur, double h, int q) {
  // y_n = Σ_k (−h)^k/k! y^(k)(tcur): the predicted Nordsieck polynomial at t_n = tcur − h.
  N_Vector y = state_->ystart.get();
  N_VConst(0.0, y);
  double c = 1.0;
  for (int k = 0; k <= q; ++k) {
    if (CVodeGetDky(state_->cvode_mem, tcur, k, state_->dky.get()) != CV_SUCCESS) {
      std::ostringstream os;
      os << "CvodePlugin: CVodeGetDky(tcur = " << tcur << ", k = " << k
         << ") failed while recovering the step start";
      throw Error(ReturnCode::kInternal, os.str());
    }
    N_VLinearSum(1.0, y, c, state_->dky.get(), y);
    c *= -h / static_cast<double>(k + 1);
  }
}

void CvodePlugin::Prepare(double t, double h) {
  long steps = 0;
  CVodeGetNumSteps(state_->cvode_mem, &steps);
  SteppedRhs& rhs = state_->link.rhs();
  if (steps != state_->recorded_steps) {
    // The first corrector call of a new step: the last attempt was accepted.
    int q = 0;
    double tcur = 0.0;
    CVodeGetCurrentOrder(state_->cvode_mem, &q);
    CVodeGetCurrentTime(state_->cvode_mem, &tcur);
    if (q > 8) {
      std::ostringstream os;
      os << "at t = " << tcur << ": CVODE steps at Adams order " << q
         << ", where the discrete multiplier's violation grows; keep CVodeSetMaxOrd at 8 or "
            "less (CvodePlugin sets 5)";
      throw Error(ReturnCode::kIllInput, os.str());
    }
    state_->stats.max_order_used = std::max(state_->stats.max_order_used, q);
    RecoverStepStart(tcur, h, q);
    rhs.BeginStep(tcur - h, N_VGetArrayPointer(state_->ystart.get()), h);
    state_->recorded_steps = steps;
    ++state_->stats.new_steps;
    return;
  }
  const double t_n = rhs.step_start().t;
  const double tol = 16.0 * std::numeric_limits<double>::epsilon() * (std::abs(t) + std::abs(h));
  if (std::abs(t - t_n) <= tol) {
    ++state_->stats.restart_calls;  // cvDoErrorTest's order-1 reload at t_n with the new h
  } else {
    ++state_->stats.corrector_calls;
  }
  rhs.SetStepSize(h);
}

int CvodePlugin::Rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* plugin = static_cast<CvodePlugin*>(user_data);
  if (plugin->state_->detached) {
    // Pass-through: the program's own RHS.
    return plugin->state_->link.user_rhs()(t, y, ydot, plugin->state_->link.user_data());
  }
  // SUNNonlinSol_FixedPoint 6.4.1 turns a failed RHS call into a recoverable convergence
  // failure (it breaks out of its loop and returns SUN_NLS_CONV_RECVR): CVODE would cut h and go
  // on. After a fatal failure every call fails again, so CVODE stops (CV_CONV_FAILURE).
  const CallbackError& failure = plugin->state_->link.last_error();
  if (failure.failed() && ToSundialsReturn(failure.code()) < 0) return -1;
  const int flag = GuardCallback(&plugin->state_->link.error(), [&] {
    double h = 0.0;
    CVodeGetCurrentStep(plugin->state_->cvode_mem, &h);
    if (h == 0.0) {
      // CVode's derivative at the start and cvHin's estimate: no step exists yet.
      ++plugin->state_->stats.initial_calls;
      plugin->state_->link.rhs().SuspendCompensation();
    } else {
      plugin->Prepare(t, h);
    }
  });
  if (flag != 0) return flag;
  return StepHook::Rhs(t, y, ydot, &plugin->state_->link.hook());
}

}  // namespace dlm

namespace dlm::internal {
PluginLink& PluginAccess::Link(CvodePlugin& plugin) { return plugin.state_->link; }
}  // namespace dlm::internal
