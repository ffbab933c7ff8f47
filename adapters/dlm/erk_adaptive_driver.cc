// SPDX-License-Identifier: BSD-3-Clause
// ERKStep in fixed-step mode with the step size chosen by the driver, one step per
// ERKStepEvolve call; see erk_adaptive_driver.h for the design.
#include "dlm/internal/erk_adaptive_driver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "dlm/internal/butcher_tables.h"
#include "dlm/internal/erk_setup.h"
#include "dlm/internal/option_checks.h"
#include "dlm/internal/run_clock.h"
#include "dlm/internal/sundials_compat.h"

namespace dlm {
namespace {

std::string Joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += ' ' + n;
  return s;
}

}  // namespace

std::vector<std::string> EmbeddedMethodNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> result;
    for (const std::string& name : MethodNames()) {
      internal::ButcherTableHandle table = MakeButcherTable(name);
      if (table->d != nullptr && table->p > 0) result.push_back(name);
    }
    return result;
  }();
  return names;
}

bool AdaptiveStepOptions::IsValid(std::string* why) const {
  std::ostringstream os;
  const std::vector<std::string> all = MethodNames();
  const std::vector<std::string> embedded = EmbeddedMethodNames();
  if (std::find(all.begin(), all.end(), method) == all.end()) {
    os << "unknown method '" << method
       << "'; methods with an embedded error estimate:" << Joined(embedded);
  } else if (std::find(embedded.begin(), embedded.end(), method) == embedded.end()) {
    os << "method '" << method << "' has no embedded error estimate, which adaptive steps "
       << "need; methods with one:" << Joined(embedded);
  } else if (const std::string tolerances = internal::ToleranceProblem(rtol, atol);
             !tolerances.empty()) {
    os << tolerances;
  } else if (!(initial_step >= 0.0) || !std::isfinite(initial_step)) {
    os << "initial_step = " << initial_step << ": expected 0 (estimate) or a positive number";
  } else if (!(min_step >= 0.0) || !std::isfinite(min_step)) {
    os << "min_step = " << min_step << ": expected a finite number >= 0";
  } else if (!(max_step > 0.0) || !(max_step >= min_step)) {
    os << "max_step = " << max_step << ": expected a number > 0 and >= min_step = " << min_step;
  } else if (max_steps <= 0) {
    os << "max_steps = " << max_steps << ": expected a positive count";
  } else if (!(safety > 0.0 && safety < 1.0)) {
    os << "safety = " << safety << ": expected a number in (0, 1)";
  } else if (!(max_growth > 1.0) || !std::isfinite(max_growth)) {
    os << "max_growth = " << max_growth << ": expected a finite number > 1";
  } else if (!(pi_beta >= 0.0 && pi_beta <= 0.2)) {
    os << "pi_beta = " << pi_beta << ": expected a number in [0, 0.2] (0: I controller)";
  } else if (!(min_shrink > 0.0 && min_shrink < 1.0)) {
    os << "min_shrink = " << min_shrink << ": expected a number in (0, 1)";
  } else if (!(restoration_ratio > 0.0 && restoration_ratio <= 1.0)) {
    os << "restoration_ratio = " << restoration_ratio << ": expected a number in (0, 1]";
  } else {
    return true;
  }
  *why = os.str();
  return false;
}

ErkAdaptiveDriver::ErkAdaptiveDriver(SteppedRhs* rhs, const AdaptiveStepOptions& options)
    : rhs_(rhs), options_(options), hook_(rhs), collector_(this) {
  std::string why;
  if (!options_.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  hook_.set_observer(&collector_);
  hook_.set_allow_retry(true);  // a non-finite stage rejects the attempt (see Rhs)
}

void ErkAdaptiveDriver::StageCollector::OnStage(double t, const double* state,
                                                const double* state_dot, const StepStart& start) {
  ErkAdaptiveDriver& d = *driver_;
  // More evaluations than stages are caught by JudgeAttempt; nothing may throw here.
  if (d.next_stage_ < d.stages_) {
    std::copy(state_dot, state_dot + d.n_, d.k_.data() + d.next_stage_ * d.n_);
  }
  ++d.next_stage_;
  if (d.observer_ != nullptr) d.observer_->OnStage(t, state, state_dot, start);
}

int ErkAdaptiveDriver::Rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* driver = static_cast<ErkAdaptiveDriver*>(user_data);
  const int flag = StepHook::Rhs(t, y, ydot, &driver->hook_);
  if (flag <= 0) return flag;
  // A recoverable failure (the model produced NaN or Inf in this stage): the stage becomes
  // NaN, so the attempt's error estimate is NaN and JudgeAttempt rejects it and cuts h; the
  // message stays in hook_.error() for the report when h cannot be cut further.
  N_VConst(std::numeric_limits<double>::quiet_NaN(), ydot);
  driver->collector_.OnStage(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot),
                             driver->rhs_->step_start());
  return 0;
}

int ErkAdaptiveDriver::EndOfAttempt(double t, N_Vector y, void* user_data) {
  auto* driver = static_cast<ErkAdaptiveDriver*>(user_data);
  return GuardCallback(&driver->error_, [&] { driver->JudgeAttempt(t, y); });
}

void ErkAdaptiveDriver::EvaluateAuxiliary(double t, const double* state, double* state_dot) {
  rhs_->SuspendCompensation();
  rhs_->Evaluate(t, state, state_dot);
  if (observer_ != nullptr) observer_->OnStage(t, state, state_dot, rhs_->step_start());
}

double ErkAdaptiveDriver::WeightedNorm(const double* v) const {
  double sum = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double scaled = v[i] * weights_[i];
    sum += scaled * scaled;
  }
  return std::sqrt(sum / n_);
}

double ErkAdaptiveDriver::Target(double t) const {
  if (output_every_ <= 0.0) return t_end_;
  // Output times are computed as t0 + k·Δ, always by the same expression, so a step that
  // landed on one compares equal to it.
  double k = std::floor((t - t0_) / output_every_);
  double t_k = t0_ + k * output_every_;
  while (t_k <= t) {
    k += 1.0;
    t_k = t0_ + k * output_every_;
  }
  // No output sliver just before t_end (t_end not a whole multiple of Δ up to round-off).
  if (t_k >= t_end_ || t_end_ - t_k <= 1e-9 * output_every_) return t_end_;
  return t_k;
}

double ErkAdaptiveDriver::ClipStep(double t, double h, bool* lands) const {
  *lands = false;
  if (t >= t_end_) return h;  // the step after the last one is never taken
  const double target = Target(t);
  const double remaining = target - t;
  if (h >= remaining) {
    // ERKStep ends the step at t + h (arkCompleteStep: tcur = tn + h): make that the target.
    double landing = remaining;
    for (int i = 0; i < 8 && t + landing != target; ++i) {
      landing = std::nextafter(landing, t + landing < target ? 2.0 * landing : 0.0);
    }
    *lands = (t + landing == target);
    return landing;
  }
  if (h > 0.5 * remaining) return 0.5 * remaining;
  return h;
}

double ErkAdaptiveDriver::MinimumStep(double t) const {
  const double eps = std::numeric_limits<double>::epsilon();
  return std::max(options_.min_step, 64.0 * eps * std::max(std::abs(t), std::abs(t_end_)));
}

double ErkAdaptiveDriver::EstimateInitialStep(double t0, const double* state0) {
  // f0 and f1 with compensation suspended, in rows 0 and 1 of k_ (free before the first step;
  // a method with an embedding has at least two stages).
  double* f0 = k_.data();
  double* f1 = k_.data() + n_;
  EvaluateAuxiliary(t0, state0, f0);
  const double d0 = WeightedNorm(state0);
  const double d1 = WeightedNorm(f0);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  h0 = std::min(h0, t_end_ - t0);
  for (int i = 0; i < n_; ++i) scratch_[i] = state0[i] + h0 * f0[i];
  EvaluateAuxiliary(t0 + h0, scratch_.data(), f1);
  for (int i = 0; i < n_; ++i) scratch_[i] = (f1[i] - f0[i]) / h0;
  const double d2 = WeightedNorm(scratch_.data());
  const double d = std::max(d1, d2);
  const double h1 =
      d <= 1e-15 ? std::max(1e-6, 1e-3 * h0) : std::pow(0.01 / d, 1.0 / (method_order_ + 1));
  return std::min(100.0 * h0, h1);
}

void ErkAdaptiveDriver::JudgeAttempt(double t, N_Vector y) {
  if (next_stage_ != stages_) {
    std::ostringstream os;
    os << "internal: the step from t = " << t_n_ << " with h = " << h_ << " saw " << next_stage_
       << " RHS evaluations for a method of " << stages_ << " stages";
    throw Error(ReturnCode::kInternal, os.str());
  }
  // est = h Σ (b_i − d_i) k_i, into scratch_.
  for (int i = 0; i < n_; ++i) {
    double sum = 0.0;
    for (int j = 0; j < stages_; ++j) sum += e_[j] * k_[j * n_ + i];
    scratch_[i] = h_ * sum;
  }
  err_ = WeightedNorm(scratch_.data());
  // `control`: the part of err that the step size controls (all of it but on restoration).
  double control = err_;
  correction_ = uncontrolled_ = 0.0;
  bool accepted = err_ <= 1.0;  // false for NaN
  bool restoration = false;
  if (!accepted && after_rejection_ && std::isfinite(err_)) {
    // k_0 = f + D_n/h at (t_n, y_n): this attempt's and the rejected one's give D_n.
    const double scale = 1.0 / (1.0 / h_ - 1.0 / h_ref_);
    for (int i = 0; i < n_; ++i) scratch_[i] = (k_[i] - k0_ref_[i]) * scale;
    correction_ = WeightedNorm(scratch_.data());
    const double r = std::pow(h_ / h_ref_, embedded_order_ + 1);
    const double controlled = std::max(0.0, (err_ref_ - err_) * r / (1.0 - r));
    uncontrolled_ = std::max(0.0, err_ - controlled);
    if (uncontrolled_ <= options_.restoration_ratio * correction_) {
      control = controlled;
      accepted = restoration = controlled <= 1.0;
    }
  }
  // The I-controller's factor safety · control^(−1/(p+1)); the PI factor on acceptance.
  const double k = embedded_order_ + 1;
  double factor = options_.min_shrink;
  double pi_factor = options_.max_growth;
  if (control == 0.0) {
    factor = options_.max_growth;
  } else if (std::isfinite(control)) {
    factor = options_.safety * std::pow(control, -1.0 / k);
    pi_factor = options_.safety * std::pow(control, -(1.0 / k - 0.75 * options_.pi_beta)) *
                std::pow(err_previous_, options_.pi_beta);
  }

  if (accepted) {
    factor =
        std::clamp(pi_factor, options_.min_shrink, after_rejection_ ? 1.0 : options_.max_growth);
    err_previous_ = std::max(control, 1e-4);
    double h_new = h_ * factor;
    // A step clipped to land on an output time says nothing against the size it replaced.
    if (lands_ && !after_rejection_) h_new = std::max(h_new, h_proposed_);
    h_new = std::min(h_new, options_.max_step);
    h_proposed_next_ = h_new;
    h_next_ = ClipStep(t, h_new, &lands_next_);
    verdict_ = Verdict::kAccepted;
    if (restoration) ++restoration_steps_;
    // The next step start, with its h, before ERKStep evaluates its stage 0.
    hook_.SetStepSize(h_next_);
    if (StepHook::PostprocessStep(t, y, &hook_) != 0) {
      throw Error(hook_.error().code(), hook_.error().message());
    }
  } else {
    factor = std::clamp(factor, options_.min_shrink, options_.safety);
    h_next_ = h_ * factor;
    h_proposed_next_ = h_next_;
    lands_next_ = false;
    verdict_ = h_next_ < MinimumStep(t_n_) ? Verdict::kStepTooSmall : Verdict::kRejected;
    // Keep this attempt's stage 0 and err for the retry; the stage 0 that ERKStep evaluates
    // next (at the rejected end point) serves no step.
    std::copy(k_.begin(), k_.begin() + n_, k0_ref_.begin());
    h_ref_ = h_;
    err_ref_ = err_;
    rhs_->SuspendCompensation();
  }
  next_stage_ = 0;
}

void ErkAdaptiveDriver::SetErrorWeights() {
  for (int i = 0; i < n_; ++i) {
    weights_[i] = 1.0 / (options_.rtol * std::abs(y_n_[i]) + options_.atol);
  }
}

void ErkAdaptiveDriver::ReportStepTooSmall(RunSummary* summary) const {
  std::ostringstream os;
  os << "at t = " << t_n_ << " the error test needs a step size h = " << h_next_
     << " (error estimate " << err_ << " with h = " << h_ << "), below the minimum step "
     << MinimumStep(t_n_) << " (min_step = " << options_.min_step << ")";
  if (hook_.error().failed()) {
    // Cut to the minimum because a stage kept failing: report that failure.
    summary->status = hook_.error().code();
    os << "; the last attempt failed: " << hook_.error().message();
  } else {
    summary->status = ReturnCode::kIntegratorFailure;
  }
  if (correction_ > 0.0) {
    os << "; the part of the estimate that does not shrink with h is " << uncontrolled_
       << ", the correction of the inconsistent step start ‖D_n‖_w = " << correction_;
  }
  summary->message = os.str();
}

namespace {

// Throws Error(kIllInput) unless state0 has the model's `size`, [t0, t_end] is a finite forward
// interval and output_every is 0 or positive finite.
void CheckRunArguments(double t0, ConstVectorRef state0, long size, double t_end,
                       double output_every) {
  if (state0.size() != size) {
    std::ostringstream os;
    os << "the start state has " << state0.size() << " components, the model expects " << size;
    throw Error(ReturnCode::kIllInput, os.str());
  }
  if (!std::isfinite(t0) || !std::isfinite(t_end) || !(t_end >= t0)) {
    std::ostringstream os;
    os << "the run from t0 = " << t0 << " to t_end = " << t_end
       << " is not a finite forward interval";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  if (!(output_every >= 0.0) || !std::isfinite(output_every)) {
    std::ostringstream os;
    os << "output_every = " << output_every << ": expected 0 (every step) or a positive number";
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

}  // namespace

// Long (~130 lines): the set-up of one run and the loop over ERKStep attempts with the three
// verdicts of EndOfAttempt (accepted, rejected, step too small) acting on the same ERKStep
// memory, start copy and clock; the self-contained parts are the functions above.
RunSummary ErkAdaptiveDriver::Integrate(double t0, ConstVectorRef state0, double t_end,
                                        double output_every, const OutputFn& output) {
  CheckRunArguments(t0, state0, rhs_->state_size(), t_end, output_every);
  RunSummary summary;
  summary.t_final = t0;
  rhs_->ResetCounters();
  error_.Clear();
  t0_ = t0;
  t_end_ = t_end;
  output_every_ = output_every;
  n_ = rhs_->state_size();
  if (t_end == t0) {
    if (output) output(0, t0, state0.data());
    return summary;
  }
  RunClock clock;

  internal::ErkStepMemory erk;
  internal::NVectorHandle y_start;
  double* y_data = nullptr;
  try {
    const double h_placeholder = t_end - t0;  // replaced before the first step
    erk = internal::CreateFixedStepErk(options_.method, &ErkAdaptiveDriver::Rhs,
                                       &ErkAdaptiveDriver::EndOfAttempt, this, t0, state0,
                                       h_placeholder);
    y_start.reset(N_VClone(erk.y.get()));
    if (!y_start) throw Error(ReturnCode::kInternal, "N_VClone failed");
    y_data = N_VGetArrayPointer(erk.y.get());
    y_n_ = N_VGetArrayPointer(y_start.get());
    std::copy(state0.data(), state0.data() + n_, y_n_);

    const ARKodeButcherTable table = erk.table.get();
    stages_ = table->stages;
    method_order_ = table->q;
    embedded_order_ = table->p;
    e_.assign(stages_, 0.0);
    for (int j = 0; j < stages_; ++j) e_[j] = table->b[j] - table->d[j];
    k_.assign(static_cast<size_t>(stages_) * n_, 0.0);
    weights_.assign(n_, 0.0);
    k0_ref_.assign(n_, 0.0);
    scratch_.assign(n_, 0.0);
    SetErrorWeights();

    restoration_steps_ = 0;
    err_previous_ = 1.0;
    clock.Start();  // the initial-step estimate's evaluations count as integration
    double h0 = options_.initial_step > 0.0 ? options_.initial_step : EstimateInitialStep(t0, y_n_);
    h0 = std::min(std::max(h0, options_.min_step), options_.max_step);

    t_n_ = t0;
    h_proposed_ = h0;
    h_ = ClipStep(t0, h0, &lands_);
    after_rejection_ = false;
    next_stage_ = 0;
    verdict_ = Verdict::kNone;
    internal::CheckArk(sun::erk::SetFixedStep(erk.mem.get(), h_), "ERKStepSetFixedStep");
    hook_.Start(t0, y_n_, h_);
  } catch (const Error& e) {
    summary.status = e.code();
    summary.message = e.what();
    return summary;
  }
  if (output) clock.Excluding([&] { output(0, t0, y_n_); });

  long attempts = 0;
  bool done = false;
  while (!done) {
    if (attempts >= options_.max_steps) {
      std::ostringstream os;
      os << "reached max_steps = " << options_.max_steps << " step attempts at t = " << t_n_
         << " before t_end = " << t_end << " (" << summary.steps << " accepted, "
         << summary.rejected_steps << " rejected; last h = " << h_ << ")";
      summary.status = ReturnCode::kIntegratorFailure;
      summary.message = os.str();
      break;
    }
    ++attempts;
    verdict_ = Verdict::kNone;
    double t = t_n_;
    const int flag = sun::erk::Evolve(erk.mem.get(), t_end, erk.y.get(), &t, ARK_ONE_STEP);
    if (flag < 0) {
      std::ostringstream what;
      what << "the step from t = " << t_n_ << " with h = " << h_;
      internal::ReportFailedStep(what.str(), error_.failed() ? error_ : hook_.error(), flag,
                                 &summary);
      break;
    }
    try {
      if (verdict_ == Verdict::kAccepted) {
        const bool landed = lands_;
        ++summary.steps;
        summary.t_final = t;
        t_n_ = t;
        std::copy(y_data, y_data + n_, y_n_);
        SetErrorWeights();
        h_ = h_next_;
        h_proposed_ = h_proposed_next_;
        lands_ = lands_next_;
        after_rejection_ = false;
        internal::CheckArk(sun::erk::SetFixedStep(erk.mem.get(), h_), "ERKStepSetFixedStep");
        internal::RestartStageZero(erk, t);  // SUNDIALS 7, stiffly accurate tables (erk_setup.h)
        done = landed && t == t_end;
        if (output && (output_every == 0.0 || landed)) {
          clock.Excluding([&] { output(summary.steps, t, y_data); });
        }
      } else if (verdict_ == Verdict::kRejected) {
        ++summary.rejected_steps;
        internal::CheckArk(sun::erk::Reset(erk.mem.get(), t_n_, y_start.get()), "ERKStepReset");
        h_ = ClipStep(t_n_, h_next_, &lands_);
        h_proposed_ = h_proposed_next_;
        after_rejection_ = true;
        next_stage_ = 0;
        internal::CheckArk(sun::erk::SetFixedStep(erk.mem.get(), h_), "ERKStepSetFixedStep");
        hook_.Start(t_n_, y_n_, h_);
      } else if (verdict_ == Verdict::kStepTooSmall) {
        ++summary.rejected_steps;
        ReportStepTooSmall(&summary);
        break;
      } else {
        throw Error(ReturnCode::kInternal,
                    "internal: ERKStepEvolve returned without completing a step");
      }
    } catch (const Error& e) {
      summary.status = e.code();
      summary.message = e.what();
      break;
    }
  }

  summary.TakeCounters(rhs_->counters());
  summary.wall_seconds = clock.Seconds();
  return summary;
}

StepperPromises ErkAdaptiveDriver::promises() const {
  StepperPromises p;
  p.stages_see_their_step_start = true;
  p.one_step_exact_for_linear_constraints = true;  // after the first ACCEPTED step
  p.pulls_back_inconsistent_start = true;
  return p;
}

}  // namespace dlm
