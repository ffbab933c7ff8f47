// SPDX-License-Identifier: BSD-3-Clause
// CVODE Adams–Moulton with the fixed-point corrector through the stepping layer: one step per
// CVode(…, CV_ONE_STEP) call, the step start (t_n, y_n) recorded after each return, CVODE's
// step size read in every RHS call, stop times at the output times, and an explicit start phase
// for inconsistent start values (the reasons are at the top of cvode_adams_driver.h).
#include "dlm/internal/cvode_adams_driver.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <sstream>
#include <type_traits>
#include <vector>

#include "dlm/internal/butcher_tables.h"
#include "dlm/internal/option_checks.h"
#include "dlm/internal/run_clock.h"
#include "dlm/internal/serial_vector_ops.h"
#include "dlm/internal/sundials_flags.h"
#include <cvode/cvode_ls.h>
#include "dlm/internal/sundials_handles.h"

namespace dlm {

bool CvodeAdamsOptions::IsValid(std::string* why) const {
  std::ostringstream os;
  auto non_negative = internal::NonNegativeFinite;
  if (const std::string tolerances = internal::ToleranceProblem(rtol, atol); !tolerances.empty()) {
    os << tolerances;
  } else if (max_order < 1 || max_order > (bdf ? 5 : 12)) {
    os << "max_order = " << max_order << ": expected 1 … " << (bdf ? 5 : 12)
       << (bdf ? " (the BDF orders of CVODE)" : " (the Adams orders of CVODE)");
  } else if (linear_solver != "auto" && linear_solver != "dense" && linear_solver != "spgmr") {
    os << "linear_solver = \"" << linear_solver << "\": expected auto, dense or spgmr";
  } else if (max_steps <= 0) {
    os << "max_steps = " << max_steps << ": expected a positive number";
  } else if (max_corrector_iters < 1) {
    os << "max_corrector_iters = " << max_corrector_iters << ": expected at least 1";
  } else if (anderson_vectors < 0) {
    os << "anderson_vectors = " << anderson_vectors << ": expected 0 or more";
  } else if (!non_negative(initial_step)) {
    os << "initial_step = " << initial_step << ": expected 0 (automatic) or a positive number";
  } else if (!non_negative(max_step)) {
    os << "max_step = " << max_step << ": expected 0 (unlimited) or a positive number";
  } else if (const std::string start = internal::StartPhaseProblem(
                 "start_threshold", start_threshold, start_step, max_start_steps);
             !start.empty()) {
    os << start;
  } else {
    return true;
  }
  *why = os.str();
  return false;
}

namespace {

using internal::CvodeHandle;
using internal::NonlinearSolverHandle;

// The package's flag names, through the shared helper (sundials_flags.h).
std::string FlagName(int flag) { return internal::FlagName(&CVodeGetReturnFlagName, flag); }
void Check(int flag, const char* call) { internal::CheckFlag(flag, call, &CVodeGetReturnFlagName); }

// ‖v‖ in CVODE's weighted RMS norm at y: sqrt(mean((v_i / (rtol |y_i| + atol))²)).
double WeightedRms(const std::vector<double>& v, const std::vector<double>& y, double rtol,
                   double atol) {
  double sum = 0.0;
  for (size_t i = 0; i < v.size(); ++i) {
    const double w = v[i] / (rtol * std::abs(y[i]) + atol);
    sum += w * w;
  }
  return v.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(v.size()));
}

// The options of `o` that CVODE takes after CVodeInit: tolerances, corrector iterations, order
// cap and step-size bounds (the nonlinear solver is set by the caller, who owns it).
void SetCvodeOptions(void* mem, const CvodeAdamsOptions& o) {
  Check(CVodeSStolerances(mem, o.rtol, o.atol), "CVodeSStolerances");
  Check(CVodeSetMaxNonlinIters(mem, o.max_corrector_iters), "CVodeSetMaxNonlinIters");
  Check(CVodeSetMaxOrd(mem, o.max_order), "CVodeSetMaxOrd");
  if (o.initial_step > 0.0) Check(CVodeSetInitStep(mem, o.initial_step), "CVodeSetInitStep");
  if (o.max_step > 0.0) Check(CVodeSetMaxStep(mem, o.max_step), "CVodeSetMaxStep");
}

// Why the CVODE step from t failed with `flag`: the right-hand side's error when it failed,
// otherwise CVODE's flag name and its own message (if any).
std::string CvodeStepFailure(double t, int flag, const CallbackError& error,
                             const std::string& cvode_message) {
  std::ostringstream os;
  os << "CVODE step from t = " << t << " failed: ";
  if (error.failed()) {
    os << error.message();
  } else {
    os << FlagName(flag);
    if (!cvode_message.empty()) os << " (" << cvode_message << ")";
  }
  return os.str();
}

}  // namespace

// Where a Run stands between its phases.
struct CvodeAdamsDriver::Progress {
  double t = 0.0;             // time of the last accepted step (or t0)
  std::vector<double> y;      // state there
  long steps = 0;             // accepted steps so far, start phase included
  double t0 = 0.0;            // start of the run
  double t_end = 0.0;         // end of the run
  double output_every = 0.0;  // output interval, 0: every step
  long next_k = 1;            // index of the next output time
  const OutputFn* output = nullptr;
  RunSummary* summary = nullptr;

  // The k-th output time t0 + k·output_every (a product, not a sum), or t_end.
  double OutputTime(long k) const {
    if (output_every == 0.0) return t_end;
    const double t_k = t0 + static_cast<double>(k) * output_every;
    return (t_k >= t_end - 1e-12 * std::max(1.0, std::abs(t_end))) ? t_end : t_k;
  }
  void Fail(ReturnCode code, const std::string& message) {
    summary->status = code;
    summary->message = message;
  }
  void Accept(double t_new) {
    t = t_new;
    ++steps;
    summary->steps = steps;
    summary->t_final = t;
  }
};

CvodeAdamsDriver::CvodeAdamsDriver(SteppedRhs* rhs, const CvodeAdamsOptions& options)
    : rhs_(rhs), options_(options), corrector_(rhs) {
  if (rhs_ == nullptr) throw Error(ReturnCode::kIllInput, "CvodeAdamsDriver: rhs is null");
  std::string why;
  if (!options_.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
}

void CvodeAdamsDriver::EvaluateRhs(double t, const double* state, double* state_dot) {
  if (options_.bdf) {
    rhs_->Evaluate(t, state, state_dot);
    if (observer_ != nullptr) observer_->OnStage(t, state, state_dot, rhs_->step_start());
    return;
  }
  double h = 0.0;
  Check(CVodeGetCurrentStep(cvode_mem_, &h), "CVodeGetCurrentStep");
  if (h == 0.0) {
    // CVode's derivative at (t0, y0) and cvHin's step-size estimate: no step exists yet.
    ++stats_.initial_calls;
    rhs_->SuspendCompensation();
  } else {
    const double t_n = rhs_->step_start().t;
    // t = t_n + h rounded, or tstop after CVODE's clamp (then h = (tstop − t_n)(1 − 4u)).
    const double tol = 16.0 * std::numeric_limits<double>::epsilon() * (std::abs(t) + std::abs(h));
    const double mismatch = std::abs((t - h) - t_n);
    if (mismatch <= tol) {
      ++stats_.corrector_calls;
      stats_.max_time_mismatch = std::max(stats_.max_time_mismatch, mismatch);
    } else if (std::abs(t - t_n) <= tol) {
      // cvDoErrorTest after repeated failures at order 1 reloads zn[1] = h f(t_n, y_n) with
      // the new h: the derivative at the start of the retried step, with its P_n, V_n and h.
      ++stats_.restart_calls;
    } else {
      std::ostringstream os;
      os << "CVODE called the right-hand side at t = " << t << " with step " << h
         << ", which serves no step from the recorded start t_n = " << t_n;
      throw Error(ReturnCode::kInternal, os.str());
    }
    rhs_->SetStepSize(h);
  }
  rhs_->Evaluate(t, state, state_dot);
  if (observer_ != nullptr) observer_->OnStage(t, state, state_dot, rhs_->step_start());
}

int CvodeAdamsDriver::Rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* driver = static_cast<CvodeAdamsDriver*>(user_data);
  return GuardCallback(&driver->error_, [&] {
    if (driver->options_.bdf) {
      switch (driver->corrector_.OnMainCall(t, y, &CvodeAdamsDriver::SystemRhs)) {
        case internal::CvodeCall::kJacobian:
          ++driver->stats_.jacobian_calls;
          break;
        case internal::CvodeCall::kCorrector:
          ++driver->stats_.corrector_calls;
          break;
        case internal::CvodeCall::kReload:
          ++driver->stats_.restart_calls;
          break;
        default:
          ++driver->stats_.initial_calls;
      }
    }
    driver->EvaluateRhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  });
}

int CvodeAdamsDriver::SystemRhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* driver = static_cast<CvodeAdamsDriver*>(user_data);
  return GuardCallback(&driver->error_, [&] {
    ++driver->stats_.corrector_calls;
    driver->corrector_.OnSystemCall(t);
    driver->EvaluateRhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  });
}

int CvodeAdamsDriver::Projection(double t, N_Vector ycur, N_Vector corr, double, N_Vector err,
                                 void* user_data) {
  auto* driver = static_cast<CvodeAdamsDriver*>(user_data);
  N_VConst(0.0, corr);  // the state stays as the corrector made it
  return GuardCallback(&driver->error_, [&] {
    const double* state = N_VGetArrayPointer(ycur);
    driver->rhs_->RecordState(t, state);
    if (err != nullptr) {
      double* e = N_VGetArrayPointer(err);
      driver->rhs_->ProjectOntoTangent(t, state, e, driver->projected_.data());
      std::copy(driver->projected_.begin(), driver->projected_.end(), e);
    }
  });
}

int CvodeAdamsDriver::Preconditioner(double, N_Vector, N_Vector, N_Vector r, N_Vector z,
                                     double gamma, double, int, void* user_data) {
  auto* driver = static_cast<CvodeAdamsDriver*>(user_data);
  N_VScale(1.0, r, z);
  if (driver->rhs_->num_velocity_residuals() == 0) return 0;  // not a mechanical state
  // [I, −γI; 0, I] z = r: the kinematic part ẋ = y of the free motion's Jacobian.
  const long n = driver->rhs_->state_size() / 2;
  double* zd = N_VGetArrayPointer(z);
  for (long i = 0; i < n; ++i) zd[i] += gamma * zd[n + i];
  return 0;
}

double CvodeAdamsDriver::PullBack(double t, const std::vector<double>& y) {
  // The compensation terms enter f as P_n/h and V_n/h, so h = 1 gives Δ for every h.
  rhs_->BeginStep(t, y.data(), 1.0);
  rhs_->Evaluate(t, y.data(), f_on_.data());
  rhs_->SuspendCompensation();
  rhs_->Evaluate(t, y.data(), f_off_.data());
  for (size_t i = 0; i < y.size(); ++i) delta_[i] = f_on_[i] - f_off_[i];
  return WeightedRms(delta_, y, options_.rtol, options_.atol);
}

void CvodeAdamsDriver::StartPhase(Progress* p) {
  const int n = static_cast<int>(p->y.size());
  double pull_back = stats_.start_pull_back;
  double hs = options_.start_step;
  if (hs == 0.0) {
    // Hairer–Nørsett–Wanner's first guess 0.01 ‖y0‖/‖f(t0, y0)‖ (f without compensation,
    // left in f_off_ by PullBack).
    const double y_norm = WeightedRms(p->y, p->y, options_.rtol, options_.atol);
    const double f_norm = WeightedRms(f_off_, p->y, options_.rtol, options_.atol);
    hs = (f_norm > 0.0 && y_norm > 0.0) ? 0.01 * y_norm / f_norm : 1e-6 * (p->t_end - p->t0);
  }
  // The start phase ends before the first stop time.
  hs = std::min(hs, (p->OutputTime(1) - p->t0) / (2.0 * options_.max_start_steps));

  internal::ButcherTableHandle table = MakeButcherTable("merson");
  const int s = table->stages;
  std::vector<std::vector<double>> k(s, std::vector<double>(n));
  std::vector<double> stage(n);
  while (pull_back > options_.start_threshold) {
    if (stats_.start_steps >= options_.max_start_steps) {
      std::ostringstream os;
      os << "the start values are inconsistent, and " << stats_.start_steps
         << " start steps of size " << hs << " left a pull-back of " << pull_back
         << " (weighted RMS norm; CVODE needs at most " << options_.start_threshold << ")";
      p->Fail(ReturnCode::kIntegratorFailure, os.str());
      return;
    }
    // One explicit Runge–Kutta step of the method: P_n, V_n frozen at its start.
    rhs_->BeginStep(p->t, p->y.data(), hs);
    for (int i = 0; i < s; ++i) {
      for (int j = 0; j < n; ++j) {
        double sum = 0.0;
        for (int l = 0; l < i; ++l) sum += table->A[i][l] * k[l][j];
        stage[j] = p->y[j] + hs * sum;
      }
      const double t_stage = p->t + table->c[i] * hs;
      rhs_->Evaluate(t_stage, stage.data(), k[i].data());
      if (observer_ != nullptr) {
        observer_->OnStage(t_stage, stage.data(), k[i].data(), rhs_->step_start());
      }
    }
    for (int j = 0; j < n; ++j) {
      double sum = 0.0;
      for (int i = 0; i < s; ++i) sum += table->b[i] * k[i][j];
      p->y[j] += hs * sum;
    }
    ++stats_.start_steps;
    p->Accept(p->t0 + static_cast<double>(stats_.start_steps) * hs);
    if (*p->output && p->output_every == 0.0) (*p->output)(p->steps, p->t, p->y.data());
    pull_back = PullBack(p->t, p->y);
  }
  stats_.cvode_pull_back = pull_back;
}

// Long (~80 lines): CVODE's handles live in this scope in the order of creation, and the one-step
// loop with its stop times, outputs and step statistics uses all of them.
void CvodeAdamsDriver::CvodePhase(Progress* p) {
  const int n = static_cast<int>(p->y.size());
  std::string cvode_message;
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle yv(N_VNew_Serial(n, ctx.get()));
  if (!yv) throw Error(ReturnCode::kInternal, "N_VNew_Serial failed");
  internal::UseEigenSerialOps(yv.get());  // unoptimised Debian SUNDIALS (serial_vector_ops.h)
  double* y_data = N_VGetArrayPointer(yv.get());
  std::copy(p->y.begin(), p->y.end(), y_data);

  const bool bdf = options_.bdf;
  CvodeHandle mem(CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx.get()));
  if (!mem) throw Error(ReturnCode::kInternal, "CVodeCreate failed");
  Check(CVodeSetErrHandlerFn(mem.get(), &internal::KeepSundialsMessage, &cvode_message),
        "CVodeSetErrHandlerFn");
  Check(CVodeInit(mem.get(), &CvodeAdamsDriver::Rhs, p->t, yv.get()), "CVodeInit");
  Check(CVodeSetUserData(mem.get(), this), "CVodeSetUserData");
  NonlinearSolverHandle nls;
  internal::MatrixHandle A;
  internal::LinearSolverHandle LS;
  if (bdf) {
    // Newton (CVODE's default) with a linear solver; the corrector's RHS, the projection of
    // the error estimate, and the coupling term that lets a Jacobian be reused across γ.
    const bool dense = options_.linear_solver == "dense" ||
                       (options_.linear_solver == "auto" && n <= 400);
    if (dense) {
      A.reset(SUNDenseMatrix(n, n, ctx.get()));
      LS.reset(SUNLinSol_Dense(yv.get(), A.get(), ctx.get()));
    } else {
      LS.reset(SUNLinSol_SPGMR(yv.get(), SUN_PREC_LEFT, 0, ctx.get()));
    }
    if (!LS || (dense && !A)) throw Error(ReturnCode::kInternal, "the linear solver failed");
    Check(CVodeSetLinearSolver(mem.get(), LS.get(), A.get()), "CVodeSetLinearSolver");
    if (!dense) {
      Check(CVodeSetPreconditioner(mem.get(), nullptr, &CvodeAdamsDriver::Preconditioner),
            "CVodeSetPreconditioner");
    }
    Check(CVodeSetNlsRhsFn(mem.get(), &CvodeAdamsDriver::SystemRhs), "CVodeSetNlsRhsFn");
    Check(CVodeSetProjFn(mem.get(), &CvodeAdamsDriver::Projection), "CVodeSetProjFn");
    projected_.assign(n, 0.0);
    rhs_->set_corrector_coupling(true);
    corrector_.Connect(mem.get(), yv.get());
  } else {
    nls.reset(SUNNonlinSol_FixedPoint(yv.get(), options_.anderson_vectors, ctx.get()));
    if (!nls) throw Error(ReturnCode::kInternal, "SUNNonlinSol_FixedPoint failed");
    Check(CVodeSetNonlinearSolver(mem.get(), nls.get()), "CVodeSetNonlinearSolver");
  }
  SetCvodeOptions(mem.get(), options_);
  cvode_mem_ = mem.get();

  // The start of CVODE's first step; the first corrector call sets its h.
  rhs_->BeginStep(p->t, y_data, options_.initial_step > 0.0 ? options_.initial_step : 1.0);
  if (bdf) rhs_->SuspendCompensation();
  double t_stop = p->OutputTime(p->next_k);
  double h_next = 0.0;        // CVODE's next step size, …
  bool h_next_known = false;  // … known after a CV_SUCCESS return (after a stop: the last h)
  for (;;) {
    if (p->steps >= options_.max_steps) {
      std::ostringstream os;
      os << "max_steps = " << options_.max_steps << " steps taken before t = " << p->t_end;
      // CVODE cut its steps after recoverable failures until it ran out of them: say why.
      if (error_.failed()) os << "; a right-hand side evaluation failed: " << error_.message();
      p->Fail(error_.failed() ? error_.code() : ReturnCode::kIntegratorFailure, os.str());
      break;
    }
    // CVODE clamps a step that would pass the stop time to the remainder r, however small.
    // When h < r < 2h, stop halfway first: two steps of r/2 instead of h and r − h.
    const double r = t_stop - p->t;
    const double stop = (!bdf && options_.split_last_step && h_next_known && r > h_next &&
                         r < 2.0 * h_next)
                            ? p->t + 0.5 * r
                            : t_stop;
    Check(CVodeSetStopTime(mem.get(), stop), "CVodeSetStopTime");
    double t_ret = p->t;
    const int flag = CVode(mem.get(), stop, yv.get(), &t_ret, CV_ONE_STEP);
    if (flag < 0) {
      p->Fail(error_.failed() ? error_.code() : ReturnCode::kIntegratorFailure,
              CvodeStepFailure(p->t, flag, error_, cvode_message));
      break;
    }
    p->Accept(t_ret);
    double h_used = 0.0;
    int q = 0;
    CVodeGetLastStep(mem.get(), &h_used);
    CVodeGetLastOrder(mem.get(), &q);
    CVodeGetCurrentStep(mem.get(), &h_next);
    h_next_known = flag == CV_SUCCESS;
    stats_.max_order_used = std::max(stats_.max_order_used, q);
    stats_.min_step = stats_.cvode_steps == 0 ? h_used : std::min(stats_.min_step, h_used);
    stats_.max_step = std::max(stats_.max_step, h_used);
    ++stats_.cvode_steps;
    // y_{n+1} = zn[0] is the start of the next step. CVODE calls no RHS between this return
    // and the next step's corrector, so the record is in time; each call corrects h.
    if (!bdf) rhs_->BeginStep(p->t, y_data, h_next > 0.0 ? h_next : h_used);
    if (*p->output && p->output_every == 0.0) (*p->output)(p->steps, p->t, y_data);
    if (flag == CV_TSTOP_RETURN && p->t == t_stop) {
      if (*p->output && p->output_every > 0.0) (*p->output)(p->steps, p->t, y_data);
      if (t_stop == p->t_end) break;
      t_stop = p->OutputTime(++p->next_k);
    }
  }
  std::copy(y_data, y_data + n, p->y.begin());
  long netf = 0, ncfn = 0;
  CVodeGetNumErrTestFails(mem.get(), &netf);
  CVodeGetNumNonlinSolvConvFails(mem.get(), &ncfn);
  stats_.error_test_failures = netf;
  stats_.corrector_failures = ncfn;
  if (bdf && !A) CVodeGetNumLinIters(mem.get(), &stats_.linear_iters);
  p->summary->rejected_steps = netf + ncfn;
  cvode_mem_ = nullptr;
}

RunSummary CvodeAdamsDriver::Integrate(double t0, ConstVectorRef state0, double t_end,
                                       double output_every, const OutputFn& output) {
  const int n = rhs_->state_size();
  if (state0.size() != n) {
    std::ostringstream os;
    os << "the start state has " << state0.size() << " components, the model expects " << n;
    throw Error(ReturnCode::kIllInput, os.str());
  }
  if (!std::isfinite(t0) || !std::isfinite(t_end) || !(t_end > t0) || !(output_every >= 0.0) ||
      !std::isfinite(output_every)) {
    throw Error(ReturnCode::kIllInput,
                "expected finite t0 < t_end and a finite output_every >= 0 (0: every step)");
  }
  RunSummary summary;
  summary.t_final = t0;
  stats_ = CvodeAdamsStats();
  error_.Clear();
  rhs_->ResetCounters();
  f_on_.assign(n, 0.0);
  f_off_.assign(n, 0.0);
  delta_.assign(n, 0.0);

  Progress p;
  p.t = t0;
  p.y.assign(state0.data(), state0.data() + n);
  p.t0 = t0;
  p.t_end = t_end;
  p.output_every = output_every;
  // Every output goes through the clock (run_clock.h): its time is left out of wall_seconds.
  RunClock clock;
  OutputFn timed_output;
  if (output) {
    timed_output = [&](long step, double t, const double* y) {
      clock.Excluding([&] { output(step, t, y); });
    };
  }
  p.output = &timed_output;
  p.summary = &summary;
  clock.Start();
  try {
    if (output) timed_output(0, t0, p.y.data());
    stats_.start_pull_back = PullBack(p.t, p.y);
    stats_.cvode_pull_back = stats_.start_pull_back;
    if (options_.pull_back_start && stats_.start_pull_back > options_.start_threshold) {
      StartPhase(&p);
    }
    stats_.cvode_t0 = p.t;
    if (summary.ok()) CvodePhase(&p);
  } catch (const Error& e) {
    cvode_mem_ = nullptr;
    p.Fail(e.code(), e.what());
  }

  summary.TakeCounters(rhs_->counters());
  summary.wall_seconds = clock.Seconds();
  return summary;
}

StepperPromises CvodeAdamsDriver::promises() const {
  StepperPromises p;
  if (options_.bdf) {
    // Every step ends on the constraints to the nonlinear solver's tolerance (docs/method.md
    // "At an implicit corrector"; cvode_plugin_levels measures 0.3 … 20 rtol, so 100 rtol
    // here); no step starts; CVODE's difference-quotient Jacobian allocates.
    p.step_end_violation = 100.0 * options_.rtol;
    p.pulls_back_inconsistent_start = true;
    return p;
  }
  // Every corrector call sees the recorded step start (t_n, y_n) with CVODE's current h; the
  // initial and step-estimate calls serve no step (compensation suspended). Not one-step exact:
  // the Nordsieck history carries earlier compensation terms (see the top of the header).
  p.stages_see_their_step_start = true;
  p.pulls_back_inconsistent_start = true;
  return p;
}

}  // namespace dlm
