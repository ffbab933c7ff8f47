// SPDX-License-Identifier: BSD-3-Clause
// The CVODE plugin: dlm's RHS given to CVodeInit, the step start recovered inside the RHS from
// a change of CVODE's step count and its Nordsieck history (reasons: cvode_plugin.h).
#include "dlm/cvode_plugin.h"

#include <nvector/nvector_serial.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "dlm/erk_fixed_step_driver.h"
#include "dlm/option_checks.h"

namespace dlm {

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
    : link_(model, options), options_(plugin_options) {
  std::string why;
  if (!options_.IsValid(&why)) throw Error(ReturnCode::kIllInput, "CvodePluginOptions: " + why);
}

namespace {

// max(‖P‖∞, ‖V‖∞) at (t, state).
double Violation(SteppedRhs& rhs, double t, const double* state, Vector* P, Vector* V) {
  rhs.Violations(t, state, *P, *V);
  const double p = P->size() > 0 ? P->cwiseAbs().maxCoeff() : 0.0;
  const double v = V->size() > 0 ? V->cwiseAbs().maxCoeff() : 0.0;
  return std::max(p, v);
}

}  // namespace

void CvodePlugin::PullBack(double* t, double* state) {
  SteppedRhs& rhs = link_.rhs();
  const int n = rhs.state_size();
  Vector P(rhs.num_position_residuals()), V(rhs.num_velocity_residuals());
  double violation = Violation(rhs, *t, state, &P, &V);
  if (violation <= options_.start_tolerance) return;
  double hs = options_.start_step;
  if (hs == 0.0) {
    // 1e-3 ‖y0‖/‖f(t0, y0)‖ (RMS norms, f without compensation), at most 1e-3.
    std::vector<double> f(n);
    rhs.BeginStep(*t, state, 1.0);
    rhs.SuspendCompensation();
    rhs.Evaluate(*t, state, f.data());
    Eigen::Map<const Vector> y_map(state, n), f_map(f.data(), n);
    const double y_norm = std::max(y_map.norm(), 1e-3 * std::sqrt(static_cast<double>(n)));
    const double f_norm = f_map.norm();
    hs = f_norm > 0.0 ? std::min(1e-3, 1e-3 * y_norm / f_norm) : 1e-3;
  }
  FixedStepOptions step_options;
  step_options.method = "merson";
  step_options.h = hs;
  ErkFixedStepDriver driver(&rhs, step_options);
  while (violation > options_.start_tolerance) {
    if (stats_.start_steps >= options_.max_start_steps) {
      std::ostringstream os;
      os << "CvodePlugin::Init: the start values are inconsistent, and " << stats_.start_steps
         << " start steps of size " << hs << " left a violation of " << violation
         << " (start_tolerance " << options_.start_tolerance
         << "): give consistent start values or a start_step";
      throw Error(ReturnCode::kIntegratorFailure, os.str());
    }
    const RunSummary summary = driver.Run(*t, Eigen::Map<const Vector>(state, n), 1, 1,
                                          [&](long step, double t_step, const double* s) {
                                            if (step == 1) {
                                              *t = t_step;
                                              std::copy(s, s + n, state);
                                            }
                                          });
    if (!summary.ok())
      throw Error(summary.status, "CvodePlugin::Init start phase: " + summary.message);
    ++stats_.start_steps;
    violation = Violation(rhs, *t, state, &P, &V);
  }
}

int CvodePlugin::Init(void* cvode_mem, CVRhsFn f, void* user_data, double t0, N_Vector y0) {
  link_.ClearErrors();
  const char* who = "CvodePlugin::Init";
  stats_ = CvodePluginStats();
  detached_ = false;
  try {
    RequireMemory(cvode_mem, who, "cvode_mem");
    if (!std::isfinite(t0))
      throw Error(ReturnCode::kIllInput, std::string(who) + ": t0 is not finite");
    link_.Connect(who, f, user_data, y0);
    // The start values (possibly pulled onto the constraints) in a clone of the program's y0.
    ystart_.reset(N_VClone(y0));
    dky_.reset(N_VClone(y0));
    if (!ystart_ || !dky_)
      throw Error(ReturnCode::kInternal, std::string(who) + ": N_VClone failed");
    double* start = N_VGetArrayPointer(ystart_.get());
    std::copy(N_VGetArrayPointer(y0), N_VGetArrayPointer(y0) + N_VGetLength(y0), start);
    double t = t0;
    if (options_.pull_back_start) PullBack(&t, start);
    start_time_ = t;
    link_.rhs().ResetCounters();
    if (CVodeInit(cvode_mem, &CvodePlugin::Rhs, t, ystart_.get()) != CV_SUCCESS ||
        CVodeSetUserData(cvode_mem, this) != CV_SUCCESS ||
        CVodeSetMaxOrd(cvode_mem, options_.max_order) != CV_SUCCESS) {
      throw Error(ReturnCode::kIntegratorFailure,
                  std::string(who) +
                      ": CVODE refused CVodeInit, CVodeSetUserData or "
                      "CVodeSetMaxOrd (is cvode_mem from CVodeCreate(CV_ADAMS) "
                      "and not initialised yet?)");
    }
    cvode_mem_ = cvode_mem;
    recorded_steps_ = 0;
    StepHook& hook = link_.hook();
    hook.set_allow_retry(true);  // CVODE retries a recoverable failure with a smaller step
    hook.Start(t, start, 1.0);   // the first corrector call sets h
    link_.rhs().SuspendCompensation();
  } catch (const Error& e) {
    return link_.Fail(e);
  }
  return 0;
}

int CvodePlugin::Detach() {
  link_.ClearErrors();
  try {
    link_.RequireDetachable("CvodePlugin::Detach", cvode_mem_);
  } catch (const Error& e) {
    return link_.Fail(e);
  }
  detached_ = true;
  return 0;
}

void CvodePlugin::RecoverStepStart(double tcur, double h, int q) {
  // y_n = Σ_k (−h)^k/k! y^(k)(tcur): the predicted Nordsieck polynomial at t_n = tcur − h.
  N_Vector y = ystart_.get();
  N_VConst(0.0, y);
  double c = 1.0;
  for (int k = 0; k <= q; ++k) {
    if (CVodeGetDky(cvode_mem_, tcur, k, dky_.get()) != CV_SUCCESS) {
      std::ostringstream os;
      os << "CvodePlugin: CVodeGetDky(tcur = " << tcur << ", k = " << k
         << ") failed while recovering the step start";
      throw Error(ReturnCode::kInternal, os.str());
    }
    N_VLinearSum(1.0, y, c, dky_.get(), y);
    c *= -h / static_cast<double>(k + 1);
  }
}

void CvodePlugin::Prepare(double t, double h) {
  long steps = 0;
  CVodeGetNumSteps(cvode_mem_, &steps);
  SteppedRhs& rhs = link_.rhs();
  if (steps != recorded_steps_) {
    // The first corrector call of a new step: the last attempt was accepted.
    int q = 0;
    double tcur = 0.0;
    CVodeGetCurrentOrder(cvode_mem_, &q);
    CVodeGetCurrentTime(cvode_mem_, &tcur);
    if (q > 8) {
      std::ostringstream os;
      os << "at t = " << tcur << ": CVODE steps at Adams order " << q
         << ", where the discrete multiplier's violation grows; keep CVodeSetMaxOrd at 8 or "
            "less (CvodePlugin sets 5)";
      throw Error(ReturnCode::kIllInput, os.str());
    }
    stats_.max_order_used = std::max(stats_.max_order_used, q);
    RecoverStepStart(tcur, h, q);
    rhs.BeginStep(tcur - h, N_VGetArrayPointer(ystart_.get()), h);
    recorded_steps_ = steps;
    ++stats_.new_steps;
    return;
  }
  const double t_n = rhs.step_start().t;
  const double tol = 16.0 * std::numeric_limits<double>::epsilon() * (std::abs(t) + std::abs(h));
  if (std::abs(t - t_n) <= tol) {
    ++stats_.restart_calls;  // cvDoErrorTest's order-1 reload at t_n with the new h
  } else {
    ++stats_.corrector_calls;
  }
  rhs.SetStepSize(h);
}

int CvodePlugin::Rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* plugin = static_cast<CvodePlugin*>(user_data);
  if (plugin->detached_) {
    // Pass-through: the program's own RHS.
    return plugin->link_.user_rhs()(t, y, ydot, plugin->link_.user_data());
  }
  // SUNNonlinSol_FixedPoint 6.4.1 turns a failed RHS call into a recoverable convergence
  // failure (it breaks out of its loop and returns SUN_NLS_CONV_RECVR): CVODE would cut h and go
  // on. After a fatal failure every call fails again, so CVODE stops (CV_CONV_FAILURE).
  const CallbackError& failure = plugin->link_.last_error();
  if (failure.failed() && ToSundialsReturn(failure.code()) < 0) return -1;
  const int flag = GuardCallback(&plugin->link_.error(), [&] {
    double h = 0.0;
    CVodeGetCurrentStep(plugin->cvode_mem_, &h);
    if (h == 0.0) {
      // CVode's derivative at the start and cvHin's estimate: no step exists yet.
      ++plugin->stats_.initial_calls;
      plugin->link_.rhs().SuspendCompensation();
    } else {
      plugin->Prepare(t, h);
    }
  });
  if (flag != 0) return flag;
  return StepHook::Rhs(t, y, ydot, &plugin->link_.hook());
}

}  // namespace dlm
