// ERKStep in fixed-step mode, one step per ERKStepEvolve call.
#include "dlm/erk_fixed_step_driver.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dlm/butcher_tables.h"
#include "dlm/sundials_handles.h"

namespace dlm {

bool FixedStepOptions::IsValid(std::string* why) const {
  if (!(h > 0.0) || !std::isfinite(h)) {
    std::ostringstream os;
    os << "step size h = " << h << ": expected a positive finite number";
    *why = os.str();
    return false;
  }
  const std::vector<std::string> names = MethodNames();
  if (std::find(names.begin(), names.end(), method) == names.end()) {
    std::ostringstream os;
    os << "unknown method '" << method << "'; valid methods:";
    for (const std::string& n : names) os << ' ' << n;
    *why = os.str();
    return false;
  }
  return true;
}

ErkFixedStepDriver::ErkFixedStepDriver(SteppedRhs* rhs, const FixedStepOptions& options)
    : rhs_(rhs), options_(options), hook_(rhs) {
  std::string why;
  if (!options_.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
}

namespace {

// Throws Error(kInternal) naming the SUNDIALS call that failed.
void Check(int flag, const char* call) {
  if (flag != ARK_SUCCESS) {
    std::ostringstream os;
    os << call << " failed: " << ERKStepGetReturnFlagName(flag);
    throw Error(ReturnCode::kInternal, os.str());
  }
}

}  // namespace

RunSummary ErkFixedStepDriver::Run(double t0, ConstVectorRef state0, long num_steps,
                                   long output_every, const OutputFn& output) {
  if (state0.size() != rhs_->state_size()) {
    std::ostringstream os;
    os << "the start state has " << state0.size() << " components, the model expects "
       << rhs_->state_size() << " (x then y)";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  if (num_steps < 0 || output_every <= 0) {
    throw Error(ReturnCode::kIllInput, "num_steps must be >= 0 and output_every > 0");
  }
  RunSummary summary;
  summary.t_final = t0;
  rhs_->ResetCounters();

  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y(N_VNew_Serial(rhs_->state_size(), ctx.get()));
  double* y_data = N_VGetArrayPointer(y.get());
  std::copy(state0.data(), state0.data() + state0.size(), y_data);

  internal::ErkStepHandle mem(ERKStepCreate(&StepHook::Rhs, t0, y.get(), ctx.get()));
  if (!mem) throw Error(ReturnCode::kInternal, "ERKStepCreate failed");
  internal::ButcherTableHandle table = MakeButcherTable(options_.method);
  Check(ERKStepSetTable(mem.get(), table.get()), "ERKStepSetTable");
  Check(ERKStepSetUserData(mem.get(), &hook_), "ERKStepSetUserData");
  Check(ERKStepSetFixedStep(mem.get(), options_.h), "ERKStepSetFixedStep");
  // Records each step start and, in 6.4.1, keeps ERKStep from copying the last stage into
  // stage 0 of the next step (see step_hook.h).
  Check(ERKStepSetPostprocessStepFn(mem.get(), &StepHook::PostprocessStep),
        "ERKStepSetPostprocessStepFn");

  try {
    hook_.Start(t0, y_data, options_.h);
  } catch (const Error& e) {
    summary.status = e.code();
    summary.message = e.what();
    return summary;
  }
  if (output) output(0, t0, y_data);

  const double t_stop = t0 + static_cast<double>(num_steps) * options_.h;
  for (long step = 1; step <= num_steps; ++step) {
    double t = 0.0;
    const int flag = ERKStepEvolve(mem.get(), t_stop, y.get(), &t, ARK_ONE_STEP);
    if (flag < 0) {
      const CallbackError& error = hook_.error();
      summary.status = error.failed() ? error.code() : ReturnCode::kIntegratorFailure;
      std::ostringstream os;
      os << "step " << step << " from t = " << summary.t_final << " failed";
      if (error.failed()) {
        os << ": " << error.message();
      } else {
        os << ": ERKStepEvolve returned " << ERKStepGetReturnFlagName(flag);
      }
      summary.message = os.str();
      break;
    }
    summary.steps = step;
    summary.t_final = t;
    if (output && (step % output_every == 0 || step == num_steps)) output(step, t, y_data);
  }

  long attempts = 0;
  ERKStepGetNumStepAttempts(mem.get(), &attempts);
  summary.rejected_steps = attempts - summary.steps;
  const RhsCounters& counters = rhs_->counters();
  summary.rhs_evals = counters.rhs_evals;
  summary.factorizations = counters.factorizations;
  summary.max_abs_P = counters.max_abs_P;
  summary.max_abs_V = counters.max_abs_V;
  return summary;
}

}  // namespace dlm
