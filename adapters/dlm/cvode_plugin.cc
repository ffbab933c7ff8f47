// SPDX-License-Identifier: BSD-3-Clause
// The CVODE plugin: dlm's RHS given to CVodeInit, found by the program's user_data
// (user_data_registry.h). BDF: the constraints at the corrector (SteppedRhs::SetCorrector) for
// every call inside a nonlinear solve; Adams: the step start recovered from CVODE's Nordsieck
// history (the facts per version: docs/notes/cvode_plugin_probe.md).
#include "dlm/cvode_plugin.h"

#include <nvector/nvector_serial.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "dlm/internal/cvode_corrector.h"
#include "dlm/internal/option_checks.h"
#include "dlm/internal/plugin_access.h"
#include "dlm/internal/plugin_link.h"
#include "dlm/internal/start_phase.h"
#include "dlm/internal/sundials_handles.h"
#include "dlm/internal/user_data_registry.h"

namespace dlm {

// The plugin's state, behind the public class (docs/api.md: the installed headers hold
// contracts only). Its static members are the callbacks CVODE calls.
struct CvodePlugin::State {
  State(const MechanicalSystem& model, const MultiplierOptions& multipliers,
        const CvodePluginOptions& plugin_options)
      : link(model, multipliers), options(plugin_options), corrector(&link.rhs()) {}

  PluginLink link;
  CvodePluginOptions options;
  CvodePluginStats stats;
  void* cvode_mem = nullptr;
  const void* key = nullptr;  ///< the program's user_data, under which the state is registered
  bool registered = false;
  bool bdf = false;
  bool detached = false;
  double start_time = 0.0;
  internal::NVectorHandle ystart;  ///< the start (pulled back), then Adams' recovered y_n
  internal::NVectorHandle scratch;  ///< CVodeGetDky's output; BDF: a = ypred − rl1 zn1
  internal::NVectorHandle scratch2;
  Vector P, V;                      ///< violations at a corrected state
  // Adams: the step start.
  long recorded_steps = 0;  ///< CVodeGetNumSteps at the recorded step start
  internal::CvodeCorrector corrector;  ///< BDF: which calls are the corrector's
  long calls_since_check = 0; ///< RHS calls since the last projection call (CVodeInit check)
  unsigned long init_sequence = 0;  ///< NextFailureSequence at Init/ReInit
  unsigned long call_sequence = 0;  ///< NextFailureSequence at the last callback
  long calls = 0;                   ///< callbacks since Init/ReInit
  // Non-finite values: a streak of recoverable failures near one time.
  bool stopped = false;  ///< a streak of non-finite values ended the run
  int nonfinite_streak = 0;
  double nonfinite_t = 0.0, nonfinite_h = 0.0;

  // --- CVODE's callbacks -----------------------------------------------------------------
  /// CVRhsFn given to CVodeInit: initial calls, cvHin's, the order-1 reload, difference-quotient
  /// Jacobians (BDF); every call (Adams).
  static int MainRhs(double t, N_Vector y, N_Vector ydot, void* user_data);
  /// CVRhsFn given to CVodeSetNlsRhsFn (BDF): the nonlinear system function's calls.
  static int CorrectorRhs(double t, N_Vector y, N_Vector ydot, void* user_data);
  /// CVProjFn (BDF): records the corrected state, projects the error estimate.
  static int Projection(double t, N_Vector ycur, N_Vector corr, double eps, N_Vector err,
                        void* user_data);

  // --- the work -----------------------------------------------------------------------------
  /// The state registered for user_data, or nullptr after recording why (RecordUnknownUserData).
  static State* Find(const char* callback, void* user_data, double t);
  /// The unknown-user_data record of this thread when it is newer than this plugin's last
  /// callback (CVODE then called another pointer's RHS: CVodeSetUserData after Init), or null.
  const std::string* Orphaned() const;
  int Main(double t, N_Vector y, N_Vector ydot);
  int Corrector(double t, N_Vector y, N_Vector ydot);
  int Project(double t, N_Vector ycur, N_Vector corr, N_Vector err);
  /// The program's f after Detach.
  int PassThrough(double t, N_Vector y, N_Vector ydot) {
    return link.user_rhs()(t, y, ydot, link.user_data());
  }
  /// Evaluates through the hook and turns a streak of non-finite values into a fatal failure.
  int Evaluate(double t, N_Vector y, N_Vector ydot);
  /// -1 once a fatal failure was recorded (SUNNonlinSol_FixedPoint takes any failure as
  /// recoverable; failing every later call makes CVODE stop).
  bool FailedFatally() const {
    const CallbackError& failure = link.last_error();
    return stopped || (failure.failed() && ToSundialsReturn(failure.code()) < 0);
  }
  /// Adams: classifies a call with h > 0 and sets the step start or size.
  void PrepareAdams(double t, double h);
  /// Adams: y_n of the step being attempted from CVODE's predicted Nordsieck history.
  void RecoverStepStart(double tcur, double h);
  /// A call at the start (y is CVODE's zn[0], no step taken): checks the start after a plain
  /// CVodeReInit and resets the per-run records.
  void AtStart(double t, N_Vector y);
  /// The start phase: explicit steps until the start is consistent; (t, state) advanced.
  void PullBack(double* t, double* state);
  /// ystart ← y0 pulled back; returns the time CVODE starts at.
  double PrepareStart(const char* who, double t0, N_Vector y0);
  /// max(‖P‖∞, ‖V‖∞) at (t, state) into P, V.
  double Violation(double t, const double* state);
  void ResetRun();
};

bool CvodePluginOptions::IsValid(std::string* why) const {
  std::ostringstream os;
  if (max_order < 1 || max_order > 8) {
    os << "max_order = " << max_order << ": expected 1 … 8 (above 8 the violation grows)";
  } else if (const std::string start = internal::StartPhaseProblem(
                 "start_tolerance", start_tolerance, start_step, max_start_steps);
             !start.empty()) {
    os << start;
  } else if (max_nonfinite_retries < 1) {
    os << "max_nonfinite_retries = " << max_nonfinite_retries << ": expected at least 1";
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
  if (!state_->options.IsValid(&why)) {
    throw Error(ReturnCode::kIllInput, "CvodePluginOptions: " + why);
  }
  state_->link.rhs().set_corrector_coupling(state_->options.corrector_coupling);
  state_->P = Vector::Zero(state_->link.rhs().num_position_residuals());
  state_->V = Vector::Zero(state_->link.rhs().num_velocity_residuals());
}

CvodePlugin::~CvodePlugin() {
  if (state_->registered) {
    internal::UnregisterUserData(internal::PluginKind::kCvode, state_->key, state_.get());
  }
}

double CvodePlugin::start_time() const { return state_->start_time; }
const CvodePluginStats& CvodePlugin::stats() const { return state_->stats; }
const std::string& CvodePlugin::last_error() const {
  const std::string* orphaned = state_->link.last_error().failed() ? nullptr : state_->Orphaned();
  return orphaned != nullptr ? *orphaned : state_->link.last_error().message();
}
ReturnCode CvodePlugin::last_error_code() const {
  if (!state_->link.last_error().failed() && state_->Orphaned() != nullptr) {
    return ReturnCode::kIntegratorFailure;
  }
  return state_->link.last_error().code();
}
const RhsCounters& CvodePlugin::counters() const { return state_->link.rhs().counters(); }
SteppedRhs& CvodePlugin::rhs() { return state_->link.rhs(); }

double CvodePlugin::State::Violation(double t, const double* state) {
  link.rhs().Violations(t, state, P, V);
  const double p = P.size() > 0 ? P.cwiseAbs().maxCoeff() : 0.0;
  const double v = V.size() > 0 ? V.cwiseAbs().maxCoeff() : 0.0;
  return std::max(p, v);
}

void CvodePlugin::State::PullBack(double* t, double* state) {
  internal::StartPhaseOptions start;
  start.tolerance = options.start_tolerance;
  start.step = options.start_step;
  start.max_steps = options.max_start_steps;
  start.who = "the start phase";
  stats.start_steps = internal::RunStartPhase(link.rhs(), start, t, state);
}

double CvodePlugin::State::PrepareStart(const char* who, double t0, N_Vector y0) {
  if (!std::isfinite(t0)) throw Error(ReturnCode::kIllInput, std::string(who) + ": t0 is not finite");
  stats.start_steps = 0;
  double* start = N_VGetArrayPointer(ystart.get());
  std::copy(N_VGetArrayPointer(y0), N_VGetArrayPointer(y0) + N_VGetLength(y0), start);
  double t = t0;
  try {
    if (options.pull_back_start) PullBack(&t, start);
  } catch (const Error& e) {
    throw Error(e.code(), std::string(who) + ": " + e.what());
  }
  start_time = t;
  return t;
}

void CvodePlugin::State::ResetRun() {
  init_sequence = internal::NextFailureSequence();
  calls = 0;
  recorded_steps = 0;
  corrector.Reset();
  calls_since_check = 0;
  nonfinite_streak = 0;
  stopped = false;
  StepHook& hook = link.hook();
  hook.set_allow_retry(true);  // CVODE retries a recoverable failure with a smaller step
  hook.Start(start_time, N_VGetArrayPointer(ystart.get()), 1.0);
  link.rhs().SuspendCompensation();
}

namespace {

// Whether the memory holds a method of more than order 5 (Adams' 12): CVodeInit's workspace is
// (qmax + 8) vectors (cvAllocVectors of 6.4.1 and 7.1.1); 0 when it cannot tell.
int AllocatedOrder(long lenrw_before, long lenrw_after, N_Vector y0) {
  sunindextype lrw1 = 0, liw1 = 0;
  if (y0->ops->nvspace == nullptr) return 0;
  N_VSpace(y0, &lrw1, &liw1);
  if (lrw1 <= 0) return 0;
  const long delta = lenrw_after - lenrw_before;
  if (delta % lrw1 != 0) return 0;
  return static_cast<int>(delta / lrw1) - 8;
}

}  // namespace

int CvodePlugin::Init(void* cvode_mem, CVRhsFn f, void* user_data, double t0, N_Vector y0) {
  State& s = *state_;
  s.link.ClearErrors();
  const char* who = "CvodePlugin::Init";
  s.stats = CvodePluginStats();
  s.detached = false;
  try {
    RequireMemory(cvode_mem, who, "cvode_mem");
    {
      // An initialised memory has its Nordsieck array (CVodeCreate zeroes the memory).
      double tcur = 0.0, gamma = 0.0, rl1 = 0.0;
      N_Vector ypred = nullptr, yn = nullptr, fn = nullptr, zn1 = nullptr;
      void* data = nullptr;
      CVodeGetNonlinearSystemData(cvode_mem, &tcur, &ypred, &yn, &fn, &gamma, &rl1, &zn1, &data);
      if (ypred != nullptr) {
        throw Error(ReturnCode::kIllInput,
                    std::string(who) +
                        ": cvode_mem is initialised already (CVodeInit, or an earlier Init); a "
                        "new start of it is ReInit (DLMCVodeReInit), or use a fresh CVodeCreate "
                        "memory");
      }
    }
    s.link.Connect(who, f, user_data, y0);
    // The registration: one attached CVODE memory per user_data pointer.
    if (s.registered && s.key != (user_data != nullptr ? user_data : static_cast<void*>(&s))) {
      internal::UnregisterUserData(internal::PluginKind::kCvode, s.key, &s);
      s.registered = false;
    }
    // NULL user data: the plugin's own pointer identifies it (the program's callbacks, which
    // were to get NULL, then get that pointer).
    void* key = user_data != nullptr ? user_data : static_cast<void*>(&s);
    if (internal::RegisterUserData(internal::PluginKind::kCvode, key, &s) != nullptr) {
      std::ostringstream os;
      os << who << ": user_data " << user_data
         << " is the user data of a CVODE memory attached to another dlm memory; every "
            "attached CVODE memory needs its own user_data pointer (dlm finds its RHS by it)";
      throw Error(ReturnCode::kIllInput, os.str());
    }
    s.key = key;
    s.registered = true;
    s.ystart.reset(N_VClone(y0));
    s.scratch.reset(N_VClone(y0));
    s.scratch2.reset(N_VClone(y0));
    if (!s.ystart || !s.scratch || !s.scratch2) {
      throw Error(ReturnCode::kInternal, std::string(who) + ": N_VClone failed");
    }
    const double t = s.PrepareStart(who, t0, y0);
    s.link.rhs().ResetCounters();
    long lenrw_before = 0, leniw = 0, lenrw_after = 0;
    CVodeGetWorkSpace(cvode_mem, &lenrw_before, &leniw);
    if (CVodeInit(cvode_mem, &State::MainRhs, t, s.ystart.get()) != CV_SUCCESS ||
        CVodeSetUserData(cvode_mem, const_cast<void*>(s.key)) != CV_SUCCESS) {
      throw Error(ReturnCode::kIntegratorFailure,
                  std::string(who) + ": CVODE refused CVodeInit or CVodeSetUserData");
    }
    CVodeGetWorkSpace(cvode_mem, &lenrw_after, &leniw);
    // The method: an order above 5 is Adams; otherwise CVODE accepts a projection for BDF only.
    const int qmax = AllocatedOrder(lenrw_before, lenrw_after, s.ystart.get());
    s.bdf = qmax <= 5 && CVodeSetProjFn(cvode_mem, &State::Projection) == CV_SUCCESS;
    s.stats.bdf = s.bdf;
    if (s.bdf) {
      if (CVodeSetNlsRhsFn(cvode_mem, &State::CorrectorRhs) != CV_SUCCESS ||
          CVodeSetProjErrEst(cvode_mem, s.options.project_error_estimate ? SUNTRUE : SUNFALSE) !=
              CV_SUCCESS) {
        throw Error(ReturnCode::kIntegratorFailure,
                    std::string(who) + ": CVODE refused CVodeSetNlsRhsFn or CVodeSetProjErrEst");
      }
    } else if (CVodeSetMaxOrd(cvode_mem, s.options.max_order) != CV_SUCCESS) {
      throw Error(ReturnCode::kIntegratorFailure,
                  std::string(who) + ": CVODE refused CVodeSetMaxOrd");
    }
    s.cvode_mem = cvode_mem;
    s.corrector.Connect(cvode_mem, s.ystart.get());
    s.ResetRun();
  } catch (const Error& e) {
    return s.link.Fail(e);
  }
  return 0;
}

int CvodePlugin::ReInit(void* cvode_mem, double t0, N_Vector y0) {
  State& s = *state_;
  s.link.ClearErrors();
  const char* who = "CvodePlugin::ReInit";
  try {
    RequireMemory(cvode_mem, who, "cvode_mem");
    if (cvode_mem != s.cvode_mem) {
      throw Error(ReturnCode::kIllInput,
                  std::string(who) + ": cvode_mem is not the memory given to Init (DLMCVodeInit)");
    }
    s.link.Connect(who, s.link.user_rhs(), s.link.user_data(), y0);
    const double t = s.PrepareStart(who, t0, y0);
    s.link.rhs().ResetCounters();
    if (CVodeReInit(cvode_mem, t, s.ystart.get()) != CV_SUCCESS) {
      throw Error(ReturnCode::kIntegratorFailure, std::string(who) + ": CVODE refused CVodeReInit");
    }
    s.stats = CvodePluginStats();
    s.stats.bdf = s.bdf;
    s.stats.start_steps = 0;
    s.detached = false;
    s.ResetRun();
  } catch (const Error& e) {
    return s.link.Fail(e);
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

// --- Callbacks --------------------------------------------------------------------------------

CvodePlugin::State* CvodePlugin::State::Find(const char* callback, void* user_data, double t) {
  auto* s = static_cast<State*>(internal::FindUserData(internal::PluginKind::kCvode, user_data));
  if (s == nullptr) {
    internal::RecordUnknownUserData(callback, user_data, t);
    return nullptr;
  }
  s->call_sequence = internal::NextFailureSequence();
  ++s->calls;
  return s;
}

const std::string* CvodePlugin::State::Orphaned() const {
  unsigned long sequence = 0;
  const std::string& message = internal::UnknownUserDataMessage(&sequence);
  if (cvode_mem == nullptr || sequence <= std::max(init_sequence, call_sequence)) return nullptr;
  return &message;
}

int CvodePlugin::State::MainRhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  State* s = Find("dlm's CVODE right-hand side", user_data, t);
  return s == nullptr ? -1 : s->Main(t, y, ydot);
}

int CvodePlugin::State::CorrectorRhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  State* s = Find("dlm's CVODE corrector right-hand side", user_data, t);
  return s == nullptr ? -1 : s->Corrector(t, y, ydot);
}

int CvodePlugin::State::Projection(double t, N_Vector ycur, N_Vector corr, double, N_Vector err,
                                   void* user_data) {
  State* s = Find("dlm's CVODE projection", user_data, t);
  return s == nullptr ? -1 : s->Project(t, ycur, corr, err);
}

int CvodePlugin::State::Evaluate(double t, N_Vector y, N_Vector ydot) {
  ++calls_since_check;
  const int flag = StepHook::Rhs(t, y, ydot, &link.hook());
  if (flag <= 0) return flag;
  // A recoverable failure: CVODE retries smaller. Non-finite values that persist near one time
  // as h shrinks end the run after max_nonfinite_retries (instead of steps of 1e-17).
  if (link.hook().error().code() != ReturnCode::kNonFinite) return flag;
  double h = 0.0;
  CVodeGetCurrentStep(cvode_mem, &h);
  if (nonfinite_streak == 0 || std::abs(t - nonfinite_t) > std::abs(nonfinite_h)) {
    nonfinite_streak = 0;
    nonfinite_t = t;
    nonfinite_h = h;
  }
  if (++nonfinite_streak < options.max_nonfinite_retries) return flag;
  std::ostringstream os;
  os << link.hook().error().message() << "; CVODE retried " << nonfinite_streak
     << " times with smaller steps (h = " << h << ") near t = " << nonfinite_t
     << " and the value stayed non-finite, so dlm stops the run";
  link.error().Set(ReturnCode::kNonFinite, os.str().c_str());
  stopped = true;  // every later call fails too
  return -1;
}

void CvodePlugin::State::AtStart(double t, N_Vector y) {
  long nst = 0;
  CVodeGetNumSteps(cvode_mem, &nst);
  if (nst != 0) return;
  // A start: the first CVode call after Init or ReInit, or after the program's own CVodeReInit.
  const double violation = Violation(t, N_VGetArrayPointer(y));
  if (violation > std::max(options.start_tolerance, 1e-8)) {
    std::ostringstream os;
    os << "CVODE starts at t = " << t << " from a state off the constraints (max(|P|, |V|) = "
       << violation
       << "): a CVodeReInit with inconsistent start values; call DLMCVodeReInit "
          "(CvodePlugin::ReInit) instead, which pulls the start onto the constraints";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  recorded_steps = 0;
  link.hook().Start(t, N_VGetArrayPointer(y), 1.0);
  link.rhs().SuspendCompensation();
}

int CvodePlugin::State::Main(double t, N_Vector y, N_Vector ydot) {
  if (detached) return PassThrough(t, y, ydot);
  if (FailedFatally()) return -1;
  const int flag = GuardCallback(&link.error(), [&] {
    if (bdf) {
      switch (corrector.OnMainCall(t, y, &State::CorrectorRhs)) {
        case internal::CvodeCall::kStart:
          ++stats.initial_calls;
          AtStart(t, y);
          link.rhs().SuspendCompensation();
          return;
        case internal::CvodeCall::kEstimate:
          ++stats.initial_calls;
          return;
        case internal::CvodeCall::kJacobian:
          ++stats.jacobian_calls;
          return;
        case internal::CvodeCall::kReload:
          ++stats.restart_calls;
          return;
        case internal::CvodeCall::kCorrector:
          ++stats.corrector_calls;
          return;
      }
      return;
    }
    double h = 0.0;
    CVodeGetCurrentStep(cvode_mem, &h);
    if (h == 0.0) {
      // CVode's derivative at the start and cvHin's estimate: no step exists yet.
      ++stats.initial_calls;
      double tcur = 0.0, gamma = 0.0, rl1 = 0.0;
      N_Vector ypred = nullptr, yn = nullptr, fn = nullptr, zn1 = nullptr;
      void* data = nullptr;
      CVodeGetNonlinearSystemData(cvode_mem, &tcur, &ypred, &yn, &fn, &gamma, &rl1, &zn1, &data);
      if (y == ypred) AtStart(t, y);
      link.rhs().SuspendCompensation();
    } else {
      PrepareAdams(t, h);
    }
  });
  if (flag != 0) return flag;
  return Evaluate(t, y, ydot);
}

int CvodePlugin::State::Corrector(double t, N_Vector y, N_Vector ydot) {
  if (detached) return PassThrough(t, y, ydot);
  if (FailedFatally()) return -1;
  const int flag = GuardCallback(&link.error(), [&] {
    if (!bdf) {
      throw Error(ReturnCode::kInternal,
                  "CVODE called dlm's corrector right-hand side on an Adams memory");
    }
    ++stats.corrector_calls;
    corrector.OnSystemCall(t);
  });
  if (flag != 0) return flag;
  return Evaluate(t, y, ydot);
}

int CvodePlugin::State::Project(double t, N_Vector ycur, N_Vector corr, N_Vector err) {
  N_VConst(0.0, corr);  // the state stays as the corrector made it
  if (detached) return 0;
  if (FailedFatally()) return -1;
  return GuardCallback(&link.error(), [&] {
    if (calls_since_check == 0) {
      throw Error(ReturnCode::kIllInput,
                  "CVODE took a step without calling dlm's right-hand side: CVodeInit was "
                  "called after DLMCVodeInit and replaced it; use DLMCVodeReInit for a new "
                  "start");
    }
    calls_since_check = 0;
    ++stats.corrected_states;
    link.rhs().RecordState(t, N_VGetArrayPointer(ycur));
    if (err != nullptr && options.project_error_estimate) {
      link.rhs().ProjectOntoTangent(t, N_VGetArrayPointer(ycur), N_VGetArrayPointer(err),
                                    N_VGetArrayPointer(scratch2.get()));
      N_VScale(1.0, scratch2.get(), err);
    }
  });
}

void CvodePlugin::State::RecoverStepStart(double tcur, double h) {
  // The predicted Nordsieck polynomial p (degree q, CVODE's current order) at t_n = tcur − h.
  // CVodeGetDky(t) accepts t ∈ [tcur − h_u, tcur] (h_u the last step) and any k ≤ q; neither q
  // (CVodeGetCurrentOrder is the order of the previous step while a step is attempted) nor
  // t_n when the step grew can be asked directly.
  double hu = 0.0;
  int qu = 0;
  CVodeGetLastStep(cvode_mem, &hu);
  CVodeGetLastOrder(cvode_mem, &qu);
  stats.max_order_used = std::max(stats.max_order_used, qu);
  auto dky = [&](double t, int k, N_Vector out) {
    if (CVodeGetDky(cvode_mem, t, k, out) != CV_SUCCESS) {
      std::ostringstream os;
      os << "CvodePlugin: CVodeGetDky(t = " << t << ", k = " << k
         << ") failed while recovering the step start (tcur = " << tcur << ", h = " << h
         << ", last step " << hu << " at order " << qu << ")";
      throw Error(ReturnCode::kInternal, os.str());
    }
  };
  N_Vector yn = ystart.get();
  if (h <= hu) {
    dky(tcur - h, 0, yn);
    return;
  }
  // The step grew. q ∈ {q_u − 1, q_u, q_u + 1}, and for Adams the column q_u + 1 of an order
  // increase is zero. With z_k = p^(k)(tcur) h^k/k! (k < q_u, all valid) and s* = −h_u/h:
  // D = p(tcur − h_u) − Σ_{k<q_u} z_k s*^k is z_{q_u} s*^{q_u} (or 0 after an order decrease),
  // so y_n = Σ_{k<q_u} z_k (−1)^k + D (h/h_u)^{q_u} in every case.
  const double s_star = -hu / h;
  N_VConst(0.0, yn);
  dky(tcur - hu, 0, scratch2.get());  // p(tcur − h_u)
  double c = 1.0, c_star = 1.0;       // (−1)^k h^k/k!·… and s*^k h^k/k!·…
  for (int k = 0; k < qu; ++k) {
    dky(tcur, k, scratch.get());
    N_VLinearSum(1.0, yn, c, scratch.get(), yn);
    N_VLinearSum(1.0, scratch2.get(), -c_star, scratch.get(), scratch2.get());
    c *= -h / static_cast<double>(k + 1);
    c_star *= s_star * h / static_cast<double>(k + 1);
  }
  N_VLinearSum(1.0, yn, std::pow(h / hu, qu), scratch2.get(), yn);
}

void CvodePlugin::State::PrepareAdams(double t, double h) {
  long steps = 0;
  CVodeGetNumSteps(cvode_mem, &steps);
  SteppedRhs& rhs = link.rhs();
  if (steps != recorded_steps) {
    // The first corrector call of a new step: the last attempt was accepted.
    double tcur = 0.0;
    CVodeGetCurrentTime(cvode_mem, &tcur);
    RecoverStepStart(tcur, h);
    if (stats.max_order_used > 8) {
      std::ostringstream os;
      os << "at t = " << tcur << ": CVODE steps at Adams order " << stats.max_order_used
         << ", where the discrete multiplier's violation grows; keep CVodeSetMaxOrd at 8 or "
            "less (CvodePlugin sets 5)";
      throw Error(ReturnCode::kIllInput, os.str());
    }
    rhs.BeginStep(tcur - h, N_VGetArrayPointer(ystart.get()), h);
    recorded_steps = steps;
    ++stats.new_steps;
    return;
  }
  const double t_n = rhs.step_start().t;
  const double tol = 16.0 * std::numeric_limits<double>::epsilon() * (std::abs(t) + std::abs(h));
  if (std::abs(t - t_n) <= tol) {
    ++stats.restart_calls;  // cvDoErrorTest's order-1 reload at t_n with the new h
  } else {
    ++stats.corrector_calls;
  }
  rhs.SetStepSize(h);
}

}  // namespace dlm

namespace dlm::internal {
PluginLink& PluginAccess::Link(CvodePlugin& plugin) { return plugin.state_->link; }

std::string PluginAccess::QueryProblem(const CvodePlugin& plugin) {
  const CvodePlugin::State& s = *plugin.state_;
  if (s.cvode_mem == nullptr || s.detached) return std::string();
  if (const std::string* orphaned = s.Orphaned()) return *orphaned;
  if (s.calls == 0) {
    return "CVODE has not called dlm's right-hand side since DLMCVodeInit (or DLMCVodeReInit): "
           "CVode has not run yet, or CVodeInit was called after DLMCVodeInit and replaced "
           "dlm's right-hand side (for a new start call DLMCVodeReInit); nothing dlm counts "
           "describes this integration";
  }
  return std::string();
}
}  // namespace dlm::internal
