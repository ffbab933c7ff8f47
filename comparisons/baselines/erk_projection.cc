// SPDX-License-Identifier: BSD-3-Clause
// ERKStep on the classical mechanical ODE with a projection after every step in the
// post-process-step function (erk_projection.h): the set-up, the C callbacks (through
// GuardCallback), the one-step loop with its stop times, and the counters of the extra f
// evaluations the post-process function causes.
#include "baselines/erk_projection.h"

#include <arkode/arkode_erkstep.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dlm/constrained_rhs.h"
#include "dlm/error.h"
#include "dlm/internal/butcher_tables.h"
#include "dlm/internal/erk_adaptive_driver.h"
#include "dlm/internal/erk_setup.h"
#include "dlm/internal/option_checks.h"
#include "dlm/internal/run_clock.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/stepper.h"

namespace dlm {
namespace {

using internal::CheckArk;

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// First-same-as-last: the last node is 1 and the last row of A is b, so that the last stage is
// f at the step's result (ARKODE 7's ARKodeButcherTable_IsStifflyAccurate).
bool IsFsal(const std::string& method) {
  const internal::ButcherTableHandle table = MakeButcherTable(method);
  const int s = table->stages;
  if (std::abs(table->c[s - 1] - 1.0) > 1e-14) return false;
  for (int j = 0; j < s; ++j) {
    if (std::abs(table->A[s - 1][j] - table->b[j]) > 1e-14) return false;
  }
  return true;
}

const ErkProjectionOptions& Validated(const ErkProjectionOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(ReturnCode::kIllInput, "ErkProjection: " + why);
  return options;
}

MultiplierOptions ClassicalOptions(const ErkProjectionOptions& options) {
  MultiplierOptions o;
  o.formulation = Formulation::kClassical;
  o.y_weight = Weighting::kInverseMass;
  o.linear_solver = options.linear_solver;
  return o;
}

}  // namespace

bool ErkProjectionOptions::IsValid(std::string* why) const {
  std::ostringstream os;
  if (!Contains(MethodNames(), method)) {
    os << "method = '" << method << "': not an ERK table (MethodNames())";
  } else if (!(h >= 0.0) || !std::isfinite(h)) {
    os << "h = " << h << ": expected a step size > 0, or 0 for ERKStep's own step control";
  } else if (h == 0.0 && !Contains(EmbeddedMethodNames(), method)) {
    os << "method = '" << method << "' has no embedding: adaptive steps (h = 0) need one";
  } else if (const std::string t = internal::ToleranceProblem(rtol, atol); h == 0.0 && !t.empty()) {
    os << t;
  } else if (!internal::PositiveFinite(projection_tolerance)) {
    os << "projection_tolerance = " << projection_tolerance << ": expected a positive number";
  } else if (max_projection_iters < 1) {
    os << "max_projection_iters = " << max_projection_iters << ": expected at least 1";
  } else if (metric != ProjectionMetric::kInverseMass && metric != ProjectionMetric::kIdentity) {
    os << "metric = " << ToString(metric) << ": expected inverse-mass or identity";
  } else if (max_steps <= 0) {
    os << "max_steps = " << max_steps << ": expected a positive number";
  } else {
    return true;
  }
  if (why != nullptr) *why = os.str();
  return false;
}

ErkProjection::ErkProjection(const MechanicalSystem& system, const ErkProjectionOptions& options)
    : system_(system),
      options_(Validated(options)),
      rhs_(MakeConstrainedRhs(system, ClassicalOptions(options_))),
      projection_(MakeProjection(system, options_.metric, options_.linear_solver)),
      nq_(system.nq()),
      nc_(system.nc()),
      nk_(system.nc() + system.nv()) {
  stop_.residual_tolerance = options_.projection_tolerance;
  stop_.max_iterations = options_.max_projection_iters;
  before_ = Vector::Zero(2 * nq_);
  viol_P_ = Vector::Zero(nc_);
  viol_V_ = Vector::Zero(nk_);
  stats_.fsal = IsFsal(options_.method);
}

void ErkProjection::Project(double t, double* state) {
  double* x = state;
  double* y = state + nq_;
  if (!options_.project) {
    rhs_->Violations(t, state, viol_P_, viol_V_);
    step_P_ = nc_ > 0 ? viol_P_.cwiseAbs().maxCoeff() : 0.0;
    step_V_ = nk_ > 0 ? viol_V_.cwiseAbs().maxCoeff() : 0.0;
    return;
  }
  std::copy(state, state + 2 * nq_, before_.data());
  const int updates = projection_->ProjectPositions(t, x, y, stop_);
  projection_->ProjectVelocities(t, x, y);
  ++stats_.projections;
  stats_.max_gauss_newton_updates = std::max(stats_.max_gauss_newton_updates, updates);
  double dx = 0.0, dy = 0.0;
  for (int i = 0; i < nq_; ++i) {
    dx = std::max(dx, std::abs(x[i] - before_[i]));
    dy = std::max(dy, std::abs(y[i] - before_[nq_ + i]));
  }
  stats_.max_position_correction = std::max(stats_.max_position_correction, dx);
  stats_.max_velocity_correction = std::max(stats_.max_velocity_correction, dy);
  if (first_projection_) {
    stats_.first_position_correction = dx;
    first_projection_ = false;
  }
  step_P_ =
      nc_ > 0
          ? Eigen::Map<const Vector>(projection_->position_residual(), nc_).cwiseAbs().maxCoeff()
          : 0.0;
  step_V_ =
      nk_ > 0
          ? Eigen::Map<const Vector>(projection_->velocity_residual(), nk_).cwiseAbs().maxCoeff()
          : 0.0;
}

int ErkProjection::RhsFn(double t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* self = static_cast<ErkProjection*>(user_data);
  return GuardCallback(&self->error_, [&] {
    if (self->after_projection_) {  // the first call after a post-process function
      if (t == self->t_projected_) ++self->stats_.fresh_stage0_evals;
      self->after_projection_ = false;
    }
    self->rhs_->Evaluate(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  });
}

int ErkProjection::PostprocessFn(double t, N_Vector y, void* user_data) {
  auto* self = static_cast<ErkProjection*>(user_data);
  return GuardCallback(&self->error_, [&] {
    self->Project(t, N_VGetArrayPointer(y));
    self->after_projection_ = true;
    self->t_projected_ = t;
  });
}

// Longer than ~80 lines: ERKStep's memory, the one-step loop with its stop times and the
// counters read from the same memory share one scope.
RunSummary ErkProjection::Run(double t0, ConstVectorRef x0, ConstVectorRef y0, double t_end,
                              double output_every, const OutputFn& output) {
  CheckState(system_, x0, y0, "start value");
  if (!std::isfinite(t0) || !std::isfinite(t_end) || !(t_end > t0) || !(output_every >= 0.0) ||
      !std::isfinite(output_every)) {
    throw Error(ReturnCode::kIllInput,
                "ErkProjection::Run: expected finite t0 < t_end and output_every >= 0 "
                "(0: every step)");
  }
  if (options_.h > 0.0) {
    WholeMultiple(t_end - t0, options_.h, "t_end - t0", "h");
    if (output_every > 0.0) WholeMultiple(output_every, options_.h, "output_every", "h");
  }
  const int n = nq_;
  RunSummary summary;
  summary.t_final = t0;
  stats_ = ErkProjectionStats();
  stats_.fsal = IsFsal(options_.method);
  error_.Clear();
  first_projection_ = true;
  after_projection_ = false;
  rhs_->ResetCounters();
  projection_->ResetCounters();

  long next_k = 1;
  auto output_time = [&](long k) {
    if (output_every == 0.0) return t_end;
    const double t = t0 + static_cast<double>(k) * output_every;
    return (t >= t_end - 1e-12 * std::max(1.0, std::abs(t_end))) ? t_end : t;
  };

  Vector state0(2 * n);
  state0 << x0, y0;
  RunClock clock;
  bool clock_started = false;
  internal::ErkStepMemory erk;
  try {
    // The classical multiplier uses no compensation terms; BeginStep sizes the step start.
    rhs_->BeginStep(t0, state0.data(), 1.0);
    rhs_->Violations(t0, state0.data(), viol_P_, viol_V_);
    if (nc_ > 0) summary.max_abs_P = viol_P_.cwiseAbs().maxCoeff();
    if (nk_ > 0) summary.max_abs_V = viol_V_.cwiseAbs().maxCoeff();
    const double* y = nullptr;
    auto emit = [&](double t) {
      if (!output) return;
      rhs_->EvaluateForOutput(t, y);
      output(t, Eigen::Map<const Vector>(y, n), Eigen::Map<const Vector>(y + n, n), rhs_->lambda());
    };
    erk = internal::CreateFixedStepErk(options_.method, &ErkProjection::RhsFn,
                                       &ErkProjection::PostprocessFn, this, t0, state0,
                                       options_.h);  // h = 0: ERKStep's own step control
    if (options_.h == 0.0) {
      CheckArk(sun::erk::SStolerances(erk.mem.get(), options_.rtol, options_.atol),
               "ERKStepSStolerances");
    }
    y = N_VGetArrayPointer(erk.y.get());
    emit(t0);
    double t_stop = output_time(next_k);
    CheckArk(sun::erk::SetStopTime(erk.mem.get(), t_stop), "ERKStepSetStopTime");

    clock.Start();
    clock_started = true;
    for (;;) {
      if (summary.steps >= options_.max_steps) {
        std::ostringstream os;
        os << "max_steps = " << options_.max_steps << " steps taken before t = " << t_end;
        summary.status = ReturnCode::kIntegratorFailure;
        summary.message = os.str();
        break;
      }
      double t_ret = summary.t_final;
      const int flag = sun::erk::Evolve(erk.mem.get(), t_stop, erk.y.get(), &t_ret, ARK_ONE_STEP);
      if (flag < 0) {
        std::ostringstream what;
        what << "step from t = " << summary.t_final;
        internal::ReportFailedStep(what.str(), error_, flag, &summary);
        if (!erk.sundials_message->empty()) summary.message += " (" + *erk.sundials_message + ")";
        break;
      }
      ++summary.steps;
      summary.t_final = t_ret;
      summary.max_abs_P = std::max(summary.max_abs_P, step_P_);
      summary.max_abs_V = std::max(summary.max_abs_V, step_V_);
      if (flag == ARK_TSTOP_RETURN) {
        clock.Excluding([&] { emit(t_ret); });
        if (t_stop == t_end) break;
        t_stop = output_time(++next_k);
        CheckArk(sun::erk::SetStopTime(erk.mem.get(), t_stop), "ERKStepSetStopTime");
      } else if (output_every == 0.0) {
        clock.Excluding([&] { emit(t_ret); });
      }
    }
  } catch (const Error& e) {
    summary.status = e.code();
    summary.message = e.what();
  }
  if (clock_started) summary.wall_seconds = clock.Seconds();

  if (erk.mem) {
    long nst = 0, attempts = 0, netf = 0, nfe = 0;
    sun::erk::GetNumSteps(erk.mem.get(), &nst);
    sun::erk::GetNumStepAttempts(erk.mem.get(), &attempts);
    sun::erk::GetNumErrTestFails(erk.mem.get(), &netf);
    sun::erk::GetNumRhsEvals(erk.mem.get(), &nfe);
    stats_.attempts = attempts;
    stats_.error_test_failures = netf;
    stats_.arkode_rhs_evals = nfe;
    summary.rejected_steps = netf;
  }
  const ProjectionCounters& p = projection_->counters();
  stats_.gauss_newton_updates = p.updates;
  stats_.projection_factorizations = p.factorizations;
  stats_.projection_evaluations = p.evaluations;
  if (stats_.fsal) {
    stats_.extra_rhs_evals = stats_.fresh_stage0_evals;
    stats_.unprojected_stage0_reuses = stats_.projections - stats_.fresh_stage0_evals;
  }
  summary.rhs_evals = rhs_->counters().rhs_evals;
  summary.factorizations = rhs_->counters().factorizations + p.factorizations;
  summary.linear_solver =
      rhs_->LinearSolverDescription() + "; projection " + projection_->Description();
  return summary;
}

}  // namespace dlm
