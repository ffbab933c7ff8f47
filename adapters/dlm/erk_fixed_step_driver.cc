// SPDX-License-Identifier: BSD-3-Clause
// ERKStep in fixed-step mode, one step per ERKStepEvolve call.
#include "dlm/internal/erk_fixed_step_driver.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dlm/internal/butcher_tables.h"
#include "dlm/internal/erk_setup.h"
#include "dlm/internal/run_clock.h"
#include "dlm/internal/sundials_compat.h"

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
  return growth.IsValid(why);
}

ErkFixedStepDriver::ErkFixedStepDriver(SteppedRhs* rhs, const FixedStepOptions& options)
    : rhs_(rhs), options_(options), hook_(rhs) {
  std::string why;
  if (!options_.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
}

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

  // Records each step start and, in 6.4.1, keeps ERKStep from copying the last stage into
  // stage 0 of the next step (see step_hook.h).
  internal::ErkStepMemory erk = internal::CreateFixedStepErk(
      options_.method, &StepHook::Rhs, &StepHook::PostprocessStep, &hook_, t0, state0, options_.h);
  void* mem = erk.mem.get();
  N_Vector y = erk.y.get();
  double* y_data = N_VGetArrayPointer(y);

  RunClock clock;
  clock.Start();
  try {
    hook_.Start(t0, y_data, options_.h);
  } catch (const Error& e) {
    summary.status = e.code();
    summary.message = e.what();
    summary.wall_seconds = clock.Seconds();
    return summary;
  }
  if (output) clock.Excluding([&] { output(0, t0, y_data); });
  GrowthMonitor monitor(options_.growth);
  monitor.Start(rhs_->counters(), t0);

  const double t_stop = t0 + static_cast<double>(num_steps) * options_.h;
  for (long step = 1; step <= num_steps; ++step) {
    double t = 0.0;
    const int flag = sun::erk::Evolve(mem, t_stop, y, &t, ARK_ONE_STEP);
    if (flag < 0) {
      std::ostringstream what;
      what << "step " << step << " from t = " << summary.t_final;
      internal::ReportFailedStep(what.str(), hook_.error(), flag, &summary);
      break;
    }
    summary.steps = step;
    summary.t_final = t;
    try {
      internal::RestartStageZero(erk, t);  // SUNDIALS 7, stiffly accurate tables (erk_setup.h)
    } catch (const Error& e) {
      summary.status = e.code();
      summary.message = e.what();
      break;
    }
    std::string growth = monitor.Check(rhs_->counters(), t, step, options_.h);
    if (!growth.empty()) {
      summary.status = ReturnCode::kUnstable;
      summary.message = std::move(growth);
      break;
    }
    if (output && (step % output_every == 0 || step == num_steps)) {
      clock.Excluding([&] { output(step, t, y_data); });
    }
  }
  summary.wall_seconds = clock.Seconds();

  long attempts = 0;
  sun::erk::GetNumStepAttempts(mem, &attempts);
  summary.rejected_steps = attempts - summary.steps;
  summary.TakeCounters(rhs_->counters());
  return summary;
}

RunSummary ErkFixedStepDriver::Integrate(double t0, ConstVectorRef state0, double t_end,
                                         double output_every, const OutputFn& output) {
  if (!(output_every >= 0.0)) {
    throw Error(ReturnCode::kIllInput, "output_every must be 0 (every step) or positive");
  }
  const long num_steps = WholeMultiple(t_end - t0, options_.h, "t_end - t0", "the step size h");
  const long every = output_every > 0.0 ? WholeMultiple(output_every, options_.h, "output_every",
                                                        "the step size h")
                                        : 1;
  return Run(t0, state0, num_steps, every, output);
}

StepperPromises ErkFixedStepDriver::promises() const {
  StepperPromises p;
  p.stages_see_their_step_start = true;
  p.one_step_exact_for_linear_constraints = true;
  p.violation_order = MakeButcherTable(options_.method)->q + 1;
  p.pulls_back_inconsistent_start = true;
  p.allocation_free_steps = true;
  return p;
}

}  // namespace dlm
