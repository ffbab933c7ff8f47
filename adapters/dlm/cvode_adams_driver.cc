// CVODE Adams–Moulton with the fixed-point corrector, one step per CVode(…, CV_ONE_STEP) call,
// the step start recorded after each return, stop times at the output times, and an explicit
// start phase for inconsistent start values (see cvode_adams_driver.h).
#include "dlm/cvode_adams_driver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <vector>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "dlm/butcher_tables.h"
#include "dlm/sundials_handles.h"

namespace dlm {

bool CvodeAdamsOptions::IsValid(std::string* why) const {
  std::ostringstream os;
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  auto non_negative = [](double v) { return v >= 0.0 && std::isfinite(v); };
  if (!positive(rtol)) {
    os << "rtol = " << rtol << ": expected a positive finite number";
  } else if (!positive(atol)) {
    os << "atol = " << atol << ": expected a positive finite number";
  } else if (max_order < 1 || max_order > 12) {
    os << "max_order = " << max_order << ": expected 1 … 12 (Adams orders of CVODE)";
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
  } else if (!positive(start_threshold)) {
    os << "start_threshold = " << start_threshold << ": expected a positive finite number";
  } else if (!non_negative(start_step)) {
    os << "start_step = " << start_step << ": expected 0 (automatic) or a positive number";
  } else if (max_start_steps < 1) {
    os << "max_start_steps = " << max_start_steps << ": expected at least 1";
  } else {
    return true;
  }
  *why = os.str();
  return false;
}

CvodeAdamsDriver::CvodeAdamsDriver(SteppedRhs* rhs, const CvodeAdamsOptions& options)
    : rhs_(rhs), options_(options) {
  if (rhs_ == nullptr) throw Error(ReturnCode::kIllInput, "CvodeAdamsDriver: rhs is null");
  std::string why;
  if (!options_.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
}

CvodeAdamsDriver::~CvodeAdamsDriver() = default;

namespace {

struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
struct NonlinearSolverDeleter {
  void operator()(SUNNonlinearSolver nls) const { SUNNonlinSolFree(nls); }
};
using CvodeHandle = std::unique_ptr<void, CvodeDeleter>;
using NonlinearSolverHandle =
    std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinearSolverDeleter>;

// Throws Error(kInternal) naming the CVODE call that failed.
void Check(int flag, const char* call) {
  if (flag < 0) {
    std::ostringstream os;
    os << call << " failed: " << CVodeGetReturnFlagName(flag);
    throw Error(ReturnCode::kInternal, os.str());
  }
}

// CVErrHandlerFn: keeps CVODE's last error message (warnings are dropped) instead of printing
// it; eh_data is a std::string.
void KeepCvodeMessage(int error_code, const char* /*module*/, const char* function, char* msg,
                      void* eh_data) {
  if (error_code == CV_WARNING) return;
  CallbackError ignored;
  GuardCallback(&ignored, [&] {
    auto* text = static_cast<std::string*>(eh_data);
    *text = std::string(function) + ": " + msg;
  });
}

// Weighted RMS norm of v with CVODE's weights 1/(rtol |y_i| + atol).
double WeightedRms(const std::vector<double>& v, const double* y, double rtol, double atol) {
  double sum = 0.0;
  for (size_t i = 0; i < v.size(); ++i) {
    const double w = v[i] / (rtol * std::abs(y[i]) + atol);
    sum += w * w;
  }
  return v.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(v.size()));
}

}  // namespace

void CvodeAdamsDriver::EvaluateRhs(double t, const double* state, double* state_dot) {
  double h = 0.0;
  Check(CVodeGetCurrentStep(cvode_mem_, &h), "CVodeGetCurrentStep");
  if (h == 0.0) {
    // CVode's derivative at (t0, y0) and cvHin's step-size estimate: no step exists yet.
    ++stats_.initial_calls;
    rhs_->SuspendCompensation();
  } else {
    const double t_n = rhs_->step_start().t;
    // t = t_n + h rounded, or = tstop after CVODE's clamp (then h = (tstop − t_n)(1 − 4u)).
    const double tol =
        16.0 * std::numeric_limits<double>::epsilon() * (std::abs(t) + std::abs(h));
    const double mismatch = std::abs((t - h) - t_n);
    if (mismatch <= tol) {
      ++stats_.corrector_calls;
      stats_.max_time_mismatch = std::max(stats_.max_time_mismatch, mismatch);
    } else if (std::abs(t - t_n) <= tol) {
      // cvDoErrorTest after repeated failures at order 1: zn[1] = h f(t_n, y_n) is reloaded
      // with the new h. It is the derivative at the start of the retried step: same P_n, V_n.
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
    driver->EvaluateRhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  });
}

RunSummary CvodeAdamsDriver::Run(double t0, ConstVectorRef state0, double t_end,
                                 double output_every, const OutputFn& output) {
  const int n = rhs_->state_size();
  if (state0.size() != n) {
    std::ostringstream os;
    os << "the start state has " << state0.size() << " components, the model expects " << n;
    throw Error(ReturnCode::kIllInput, os.str());
  }
  if (!std::isfinite(t0) || !std::isfinite(t_end) || !(t_end > t0) ||
      !(output_every >= 0.0) || !std::isfinite(output_every)) {
    throw Error(ReturnCode::kIllInput,
                "expected finite t0 < t_end and output_every >= 0 (0: every step)");
  }
  RunSummary summary;
  summary.t_final = t0;
  stats_ = CvodeAdamsStats();
  error_.Clear();
  rhs_->ResetCounters();
  std::string cvode_message;

  // The output times t0 + k·output_every as products, the last one t_end.
  long next_k = 1;
  auto output_time = [&](long k) {
    if (output_every == 0.0) return t_end;
    const double t = t0 + static_cast<double>(k) * output_every;
    return (t >= t_end - 1e-12 * std::max(1.0, std::abs(t_end))) ? t_end : t;
  };
  double t_stop = output_time(next_k);

  std::vector<double> y(state0.data(), state0.data() + n);
  std::vector<double> f_on(n), f_off(n), delta(n);
  double t = t0;
  long steps = 0;

  auto fail = [&](ReturnCode code, const std::string& message) {
    summary.status = code;
    summary.message = message;
  };

  try {
    if (output) output(0, t0, y.data());

    // The pull-back Δ = h (f_on − f_off) of the compensation terms at (t, y); it does not
    // depend on h (the terms are P_n/h and V_n/h), so h = 1 is used.
    auto pull_back = [&]() {
      rhs_->BeginStep(t, y.data(), 1.0);
      rhs_->Evaluate(t, y.data(), f_on.data());
      rhs_->SuspendCompensation();
      rhs_->Evaluate(t, y.data(), f_off.data());
      for (int i = 0; i < n; ++i) delta[i] = f_on[i] - f_off[i];
      return WeightedRms(delta, y.data(), options_.rtol, options_.atol);
    };
    stats_.start_pull_back = pull_back();
    double current = stats_.start_pull_back;

    // Start phase: explicit merson steps of the method until Δ is within tolerance.
    if (options_.pull_back_start && current > options_.start_threshold) {
      double hs = options_.start_step;
      if (hs == 0.0) {
        const double y_norm = WeightedRms(y, y.data(), options_.rtol, options_.atol);
        const double f_norm = WeightedRms(f_off, y.data(), options_.rtol, options_.atol);
        hs = (f_norm > 0.0 && y_norm > 0.0) ? 0.01 * y_norm / f_norm : 1e-6 * (t_end - t0);
      }
      // The start phase must end before the first stop time.
      hs = std::min(hs, (t_stop - t0) / (2.0 * options_.max_start_steps));
      internal::ButcherTableHandle table = MakeButcherTable("merson");
      const int s = table->stages;
      std::vector<std::vector<double>> k(s, std::vector<double>(n));
      std::vector<double> stage(n);
      while (current > options_.start_threshold) {
        if (stats_.start_steps >= options_.max_start_steps) {
          std::ostringstream os;
          os << "the start values are inconsistent and " << stats_.start_steps
             << " start steps of size " << hs << " left a pull-back of " << current
             << " (weighted RMS; at most " << options_.start_threshold << " needed)";
          fail(ReturnCode::kIntegratorFailure, os.str());
          break;
        }
        rhs_->BeginStep(t, y.data(), hs);
        for (int i = 0; i < s; ++i) {
          for (int j = 0; j < n; ++j) {
            double sum = 0.0;
            for (int l = 0; l < i; ++l) sum += table->A[i][l] * k[l][j];
            stage[j] = y[j] + hs * sum;
          }
          const double t_stage = t + table->c[i] * hs;
          rhs_->Evaluate(t_stage, stage.data(), k[i].data());
          if (observer_ != nullptr) observer_->OnStage(t_stage, stage.data(), k[i].data(), rhs_->step_start());
        }
        for (int j = 0; j < n; ++j) {
          double sum = 0.0;
          for (int i = 0; i < s; ++i) sum += table->b[i] * k[i][j];
          y[j] += hs * sum;
        }
        t = t0 + static_cast<double>(++stats_.start_steps) * hs;
        ++steps;
        summary.steps = steps;
        summary.t_final = t;
        if (output && output_every == 0.0) output(steps, t, y.data());
        current = pull_back();
      }
    }
    stats_.cvode_t0 = t;
    stats_.cvode_pull_back = current;
    if (!summary.ok()) {
      summary.steps = steps;
    } else {
      internal::ContextHandle ctx = internal::MakeContext();
      internal::NVectorHandle yv(N_VNew_Serial(n, ctx.get()));
      if (!yv) throw Error(ReturnCode::kInternal, "N_VNew_Serial failed");
      double* y_data = N_VGetArrayPointer(yv.get());
      std::copy(y.begin(), y.end(), y_data);

      CvodeHandle mem(CVodeCreate(CV_ADAMS, ctx.get()));
      if (!mem) throw Error(ReturnCode::kInternal, "CVodeCreate failed");
      cvode_mem_ = mem.get();
      Check(CVodeSetErrHandlerFn(mem.get(), &KeepCvodeMessage, &cvode_message),
            "CVodeSetErrHandlerFn");
      Check(CVodeInit(mem.get(), &CvodeAdamsDriver::Rhs, t, yv.get()), "CVodeInit");
      Check(CVodeSetUserData(mem.get(), this), "CVodeSetUserData");
      Check(CVodeSStolerances(mem.get(), options_.rtol, options_.atol), "CVodeSStolerances");
      NonlinearSolverHandle nls(SUNNonlinSol_FixedPoint(yv.get(), options_.anderson_vectors,
                                                        ctx.get()));
      if (!nls) throw Error(ReturnCode::kInternal, "SUNNonlinSol_FixedPoint failed");
      Check(CVodeSetNonlinearSolver(mem.get(), nls.get()), "CVodeSetNonlinearSolver");
      Check(CVodeSetMaxNonlinIters(mem.get(), options_.max_corrector_iters),
            "CVodeSetMaxNonlinIters");
      Check(CVodeSetMaxOrd(mem.get(), options_.max_order), "CVodeSetMaxOrd");
      if (options_.initial_step > 0.0) {
        Check(CVodeSetInitStep(mem.get(), options_.initial_step), "CVodeSetInitStep");
      }
      if (options_.max_step > 0.0) {
        Check(CVodeSetMaxStep(mem.get(), options_.max_step), "CVodeSetMaxStep");
      }
      Check(CVodeSetStopTime(mem.get(), t_stop), "CVodeSetStopTime");

      // The step start of CVODE's first step; its h is set by the first corrector call.
      rhs_->BeginStep(t, y_data, options_.initial_step > 0.0 ? options_.initial_step : 1.0);
      for (;;) {
        if (steps >= options_.max_steps) {
          std::ostringstream os;
          os << "max_steps = " << options_.max_steps << " steps taken before t = " << t_end;
          fail(ReturnCode::kIntegratorFailure, os.str());
          break;
        }
        double t_ret = t;
        const int flag = CVode(mem.get(), t_stop, yv.get(), &t_ret, CV_ONE_STEP);
        if (flag < 0) {
          std::ostringstream os;
          os << "CVODE step from t = " << t << " failed";
          if (error_.failed()) {
            os << ": " << error_.message();
          } else {
            os << ": " << CVodeGetReturnFlagName(flag);
            if (!cvode_message.empty()) os << " (" << cvode_message << ")";
          }
          fail(error_.failed() ? error_.code() : ReturnCode::kIntegratorFailure, os.str());
          break;
        }
        ++steps;
        t = t_ret;
        summary.steps = steps;
        summary.t_final = t;
        double h_used = 0.0, h_next = 0.0;
        int q = 0;
        CVodeGetLastStep(mem.get(), &h_used);
        CVodeGetLastOrder(mem.get(), &q);
        CVodeGetCurrentStep(mem.get(), &h_next);
        stats_.max_order_used = std::max(stats_.max_order_used, q);
        stats_.min_step = stats_.cvode_steps == 0 ? h_used : std::min(stats_.min_step, h_used);
        stats_.max_step = std::max(stats_.max_step, h_used);
        ++stats_.cvode_steps;
        // y_{n+1} is the start of the next step. No RHS call happens between this return and
        // the next step's predictor, so the record is in time; h is corrected per call.
        rhs_->BeginStep(t, y_data, h_next > 0.0 ? h_next : h_used);
        if (output && output_every == 0.0) output(steps, t, y_data);
        if (flag == CV_TSTOP_RETURN) {
          if (output && output_every > 0.0) output(steps, t, y_data);
          if (t_stop == t_end) break;
          t_stop = output_time(++next_k);
          Check(CVodeSetStopTime(mem.get(), t_stop), "CVodeSetStopTime");
        }
      }
      long netf = 0, ncfn = 0;
      CVodeGetNumErrTestFails(mem.get(), &netf);
      CVodeGetNumNonlinSolvConvFails(mem.get(), &ncfn);
      stats_.error_test_failures = netf;
      stats_.corrector_failures = ncfn;
      summary.rejected_steps = netf + ncfn;
      cvode_mem_ = nullptr;
    }
  } catch (const Error& e) {
    cvode_mem_ = nullptr;
    fail(e.code(), e.what());
  }

  const RhsCounters& counters = rhs_->counters();
  summary.rhs_evals = counters.rhs_evals;
  summary.factorizations = counters.factorizations;
  summary.max_abs_P = counters.max_abs_P;
  summary.max_abs_V = counters.max_abs_V;
  return summary;
}

}  // namespace dlm
