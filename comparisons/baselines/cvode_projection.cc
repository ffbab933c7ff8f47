// SPDX-License-Identifier: BSD-3-Clause
// CVODE BDF with Newton and a dense direct solver on the classical mechanical ODE, projected
// onto the constraint manifold after every step by CVodeSetProjFn (see cvode_projection.h):
// the set-up, the C callbacks (through GuardCallback) and the allocation-free projection.
#include "baselines/cvode_projection.h"

#include <cvode/cvode.h>
#include <cvode/cvode_proj.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <sstream>

#include "dlm/constrained_rhs.h"
#include "dlm/error.h"
#include "dlm/internal/finite_check.h"
#include "dlm/internal/option_checks.h"
#include "dlm/internal/run_clock.h"
#include "dlm/internal/serial_vector_ops.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/internal/sundials_flags.h"
#include "dlm/internal/sundials_handles.h"

namespace dlm {
namespace {

using internal::CvodeHandle;  // the deleters of sundials_handles.h
using internal::LinearSolverHandle;
using internal::MatrixHandle;
using internal::NonlinearSolverHandle;

// The package's flag names, through the shared helper (sundials_flags.h).
std::string FlagName(int flag) { return internal::FlagName(&CVodeGetReturnFlagName, flag); }
void Check(int flag, const char* call) { internal::CheckFlag(flag, call, &CVodeGetReturnFlagName); }

}  // namespace

const char* ToString(CvodeIteration iteration) {
  return iteration == CvodeIteration::kFixedPoint ? "fixed-point" : "newton";
}

bool CvodeProjectionOptions::IsValid(std::string* why) const {
  std::ostringstream os;
  auto positive = internal::PositiveFinite;
  if (const std::string tolerances = internal::ToleranceProblem(rtol, atol); !tolerances.empty()) {
    os << tolerances;
  } else if (!positive(atol_velocity)) {
    os << "atol_velocity = " << atol_velocity << ": expected a positive finite number";
  } else if (max_order < 1 || max_order > 5) {
    os << "max_order = " << max_order << ": expected 1 … 5 (BDF orders of CVODE)";
  } else if (max_steps <= 0) {
    os << "max_steps = " << max_steps << ": expected a positive number";
  } else if (metric != ProjectionMetric::kInverseMass && metric != ProjectionMetric::kIdentity &&
             metric != ProjectionMetric::kErrorWeights) {
    os << "metric = " << static_cast<int>(metric) << ": not a ProjectionMetric";
  } else if (!positive(projection_tolerance)) {
    os << "projection_tolerance = " << projection_tolerance
       << ": expected a positive finite number";
  } else if (max_projection_iters < 1) {
    os << "max_projection_iters = " << max_projection_iters << ": expected at least 1";
  } else {
    return true;
  }
  if (why != nullptr) *why = os.str();
  return false;
}

namespace {

MultiplierOptions ClassicalOptions() {
  MultiplierOptions o;
  o.formulation = Formulation::kClassical;
  o.y_weight = Weighting::kInverseMass;
  return o;
}

[[noreturn]] DLM_COLD void ThrowNotFinite(double t) {
  std::ostringstream os;
  os << "projection at t = " << t << ": the state to be projected is not finite";
  throw Error(ReturnCode::kNonFinite, os.str());
}

const CvodeProjectionOptions& Validated(const CvodeProjectionOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(ReturnCode::kIllInput, "CvodeProjection: " + why);
  return options;
}

}  // namespace

CvodeProjection::CvodeProjection(const MechanicalSystem& system,
                                 const CvodeProjectionOptions& options)
    : system_(system),
      options_(Validated(options)),
      rhs_(MakeConstrainedRhs(system, ClassicalOptions())),
      nq_(system.nq()),
      nc_(system.nc()),
      nv_(system.nv()),
      nk_(system.nc() + system.nv()),
      projection_(MakeDenseProjection(system, options_.metric)) {
  x_ = Vector::Zero(nq_);
  y_ = Vector::Zero(nq_);
  viol_P_ = Vector::Zero(nc_);
  viol_V_ = Vector::Zero(nk_);
}

void CvodeProjection::Project(double t, const double* ycur, double* corr, double eps_proj,
                              double* err) {
  const int n = nq_;
  if (!internal::AllFinite(ycur, 2 * n)) ThrowNotFinite(t);
  // The projected state is formed in corr, which then becomes the correction.
  std::copy(ycur, ycur + 2 * n, corr);
  Check(CVodeGetErrWeights(cvode_mem_, ewt_), "CVodeGetErrWeights");
  const double* ewt = N_VGetArrayPointer(ewt_);
  projection_->SetErrorWeights(ewt);
  // Gauss–Newton until the WRMS norm (CVODE's weights, all 2n components, the velocity slots
  // zero) of an update is ≤ eps_proj; a chord iteration while the updates are ≤ 1 there.
  GaussNewtonStop stop;
  stop.update_weights = ewt;
  stop.update_count = 2 * n;
  stop.update_tolerance = eps_proj;
  stop.max_iterations = options_.max_projection_iters;
  const int iter = projection_->ProjectPositions(t, corr, corr + n, stop);
  stats_.max_gauss_newton_iters = std::max(stats_.max_gauss_newton_iters, iter);
  projection_->ProjectVelocities(t, corr, corr + n);
  // The error estimate: the derivative of the projection at (x⁺, y⁺).
  if (err != nullptr) projection_->ProjectError(t, corr, corr + n, err, err + n);
  projected_P_ = nc_ > 0 ? Eigen::Map<const Vector>(projection_->position_residual(), nc_)
                               .cwiseAbs().maxCoeff() : 0.0;
  projected_V_ = nk_ > 0 ? Eigen::Map<const Vector>(projection_->velocity_residual(), nk_)
                               .cwiseAbs().maxCoeff() : 0.0;

  double dx_norm = 0.0, dy_norm = 0.0;
  for (int i = 0; i < n; ++i) {
    corr[i] -= ycur[i];
    corr[n + i] -= ycur[n + i];
    dx_norm = std::max(dx_norm, std::abs(corr[i]));
    dy_norm = std::max(dy_norm, std::abs(corr[n + i]));
  }
  stats_.max_position_correction = std::max(stats_.max_position_correction, dx_norm);
  stats_.max_velocity_correction = std::max(stats_.max_velocity_correction, dy_norm);
  if (first_projection_) {
    stats_.first_position_correction = dx_norm;
    first_projection_ = false;
  }
}

void CvodeProjection::ProjectState(double t, VectorRef x, VectorRef y) {
  CheckState(system_, x, y, "CvodeProjection::ProjectState");
  const int n = nq_;
  x_ = x;
  y_ = y;
  Vector ewt(2 * n);
  ewt.head(n) = (options_.rtol * x_.cwiseAbs().array() + options_.atol).inverse().matrix();
  ewt.tail(n) =
      (options_.rtol * y_.cwiseAbs().array() + options_.atol_velocity).inverse().matrix();
  projection_->SetErrorWeights(ewt.data());
  GaussNewtonStop stop;
  stop.update_weights = ewt.data();
  stop.update_count = 2 * n;
  stop.update_tolerance = 1e-3;
  stop.max_iterations = options_.max_projection_iters;
  projection_->ProjectPositions(t, x_.data(), y_.data(), stop);
  projection_->ProjectVelocities(t, x_.data(), y_.data());
  x = x_;
  y = y_;
}

int CvodeProjection::RhsFn(double t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* self = static_cast<CvodeProjection*>(user_data);
  return GuardCallback(&self->error_, [&] {
    self->rhs_->Evaluate(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  });
}

int CvodeProjection::ProjFn(double t, N_Vector ycur, N_Vector corr, double eps_proj, N_Vector err,
                            void* user_data) {
  auto* self = static_cast<CvodeProjection*>(user_data);
  return GuardCallback(&self->error_, [&] {
    self->Project(t, N_VGetArrayPointer(ycur), N_VGetArrayPointer(corr), eps_proj,
                  err != nullptr ? N_VGetArrayPointer(err) : nullptr);
  });
}

// Longer than ~80 lines: CVODE's handles must be declared in the order of creation in one scope
// (freed in reverse), and the set-up, the one-step loop with its stop times and the counters
// read from the same memory share them.
RunSummary CvodeProjection::Run(double t0, ConstVectorRef x0, ConstVectorRef y0, double t_end,
                                double output_every, const OutputFn& output) {
  CheckState(system_, x0, y0, "start value");
  if (!std::isfinite(t0) || !std::isfinite(t_end) || !(t_end > t0) || !(output_every >= 0.0) ||
      !std::isfinite(output_every)) {
    throw Error(ReturnCode::kIllInput,
                "CvodeProjection::Run: expected finite t0 < t_end and output_every >= 0 "
                "(0: every step)");
  }
  const int n = nq_;
  RunSummary summary;
  summary.t_final = t0;
  stats_ = CvodeProjectionStats();
  error_.Clear();
  first_projection_ = true;
  rhs_->ResetCounters();
  std::string cvode_message;

  // The output times t0 + k·output_every as products, the last one t_end.
  long next_k = 1;
  auto output_time = [&](long k) {
    if (output_every == 0.0) return t_end;
    const double t = t0 + static_cast<double>(k) * output_every;
    return (t >= t_end - 1e-12 * std::max(1.0, std::abs(t_end))) ? t_end : t;
  };

  RunClock clock;
  bool clock_started = false;
  // Declared in the order of creation, so that CVODE's memory is freed first, the context last.
  internal::ContextHandle ctx;
  internal::NVectorHandle yv, atol, ewt;
  MatrixHandle A;
  LinearSolverHandle LS;
  NonlinearSolverHandle NLS;
  CvodeHandle mem;
  try {
    ctx = internal::MakeContext();
    yv.reset(N_VNew_Serial(2 * n, ctx.get()));
    atol.reset(N_VNew_Serial(2 * n, ctx.get()));
    ewt.reset(N_VNew_Serial(2 * n, ctx.get()));
    if (!yv || !atol || !ewt) throw Error(ReturnCode::kInternal, "N_VNew_Serial failed");
    // Optimised vector operations, as in dlm's own drivers (serial_vector_ops.h).
    internal::UseEigenSerialOps(yv.get());  // CVODE's work vectors are clones of yv
    double* y = N_VGetArrayPointer(yv.get());
    Eigen::Map<Vector> state(y, 2 * n);
    state.head(n) = x0;
    state.tail(n) = y0;
    Eigen::Map<Vector> atol_values(N_VGetArrayPointer(atol.get()), 2 * n);
    atol_values.head(n).setConstant(options_.atol);
    atol_values.tail(n).setConstant(options_.atol_velocity);

    auto measure = [&](double t) {
      rhs_->Violations(t, y, viol_P_, viol_V_);
      if (nc_ > 0) summary.max_abs_P = std::max(summary.max_abs_P, viol_P_.cwiseAbs().maxCoeff());
      if (nk_ > 0) summary.max_abs_V = std::max(summary.max_abs_V, viol_V_.cwiseAbs().maxCoeff());
    };
    auto emit = [&](double t) {
      if (!output) return;
      rhs_->EvaluateForOutput(t, y);
      output(t, state.head(n), state.tail(n), rhs_->lambda());
    };

    // The classical multiplier uses no compensation terms; BeginStep sizes the step start.
    rhs_->BeginStep(t0, y, 1.0);
    measure(t0);
    emit(t0);

    mem.reset(CVodeCreate(CV_BDF, ctx.get()));
    if (!mem) throw Error(ReturnCode::kInternal, "CVodeCreate failed");
    cvode_mem_ = mem.get();
    ewt_ = ewt.get();
    Check(sun::KeepCvodeErrors(ctx.get(), mem.get(), &cvode_message), "the error handler");
    Check(CVodeInit(mem.get(), &CvodeProjection::RhsFn, t0, yv.get()), "CVodeInit");
    Check(CVodeSetUserData(mem.get(), this), "CVodeSetUserData");
    Check(CVodeSVtolerances(mem.get(), options_.rtol, atol.get()), "CVodeSVtolerances");
    if (options_.iteration == CvodeIteration::kFixedPoint) {
      // Plain fixed-point iteration (no Anderson acceleration: m = 0), as CV_FUNCTIONAL was.
      NLS.reset(SUNNonlinSol_FixedPoint(yv.get(), 0, ctx.get()));
      if (!NLS) throw Error(ReturnCode::kInternal, "SUNNonlinSol_FixedPoint failed");
      Check(CVodeSetNonlinearSolver(mem.get(), NLS.get()), "CVodeSetNonlinearSolver");
    } else {
      A.reset(SUNDenseMatrix(2 * n, 2 * n, ctx.get()));
      if (!A) throw Error(ReturnCode::kInternal, "SUNDenseMatrix failed");
      LS.reset(SUNLinSol_Dense(yv.get(), A.get(), ctx.get()));
      if (!LS) throw Error(ReturnCode::kInternal, "SUNLinSol_Dense failed");
      Check(CVodeSetLinearSolver(mem.get(), LS.get(), A.get()), "CVodeSetLinearSolver");
    }
    Check(CVodeSetMaxOrd(mem.get(), options_.max_order), "CVodeSetMaxOrd");
    Check(CVodeSetMaxNumSteps(mem.get(), options_.max_steps), "CVodeSetMaxNumSteps");
    if (options_.project) {
      Check(CVodeSetProjFn(mem.get(), &CvodeProjection::ProjFn), "CVodeSetProjFn");
      Check(CVodeSetEpsProj(mem.get(), options_.projection_tolerance), "CVodeSetEpsProj");
      Check(CVodeSetProjErrEst(mem.get(), options_.project_error ? SUNTRUE : SUNFALSE),
            "CVodeSetProjErrEst");
    }
    double t_stop = output_time(next_k);
    Check(CVodeSetStopTime(mem.get(), t_stop), "CVodeSetStopTime");

    // The stepping loop on one clock (RunClock: outputs excluded; two clock readings per step
    // would cost about as much as the projection of a small model on a virtual machine).
    clock.Start();
    clock_started = true;
    long steps = 0;
    for (;;) {
      if (steps >= options_.max_steps) {
        std::ostringstream os;
        os << "max_steps = " << options_.max_steps << " steps taken before t = " << t_end;
        summary.status = ReturnCode::kIntegratorFailure;
        summary.message = os.str();
        break;
      }
      double t_ret = summary.t_final;
      const int flag = CVode(mem.get(), t_stop, yv.get(), &t_ret, CV_ONE_STEP);
      if (flag < 0) {
        std::ostringstream os;
        os << "CVODE failed after t = " << summary.t_final << " with " << FlagName(flag);
        if (!cvode_message.empty()) os << " (" << cvode_message << ")";
        if (error_.failed()) os << "; callback: " << error_.message();
        summary.status = (error_.failed() && static_cast<int>(error_.code()) < 0)
                             ? error_.code()
                             : ReturnCode::kIntegratorFailure;
        summary.message = os.str();
        break;
      }
      ++steps;
      summary.t_final = t_ret;
      if (options_.project) {
        // The violations of the accepted step's projected state, from the projection's own
        // evaluation (the last projection of a CVode call is the accepted attempt's).
        summary.max_abs_P = std::max(summary.max_abs_P, projected_P_);
        summary.max_abs_V = std::max(summary.max_abs_V, projected_V_);
      } else {
        measure(t_ret);
      }
      if (flag == CV_TSTOP_RETURN) {
        clock.Excluding([&] { emit(t_ret); });
        if (t_stop == t_end) break;
        t_stop = output_time(++next_k);
        Check(CVodeSetStopTime(mem.get(), t_stop), "CVodeSetStopTime");
      } else if (output_every == 0.0) {
        clock.Excluding([&] { emit(t_ret); });
      }
    }
  } catch (const Error& e) {
    summary.status = e.code();
    summary.message = e.what();
  }
  if (clock_started) summary.wall_seconds = clock.Seconds();

  if (mem) {
    long nst = 0, nfe = 0, nfe_ls = 0, nsetups = 0, netf = 0, ncfn = 0, nje = 0;
    CVodeGetNumSteps(mem.get(), &nst);
    CVodeGetNumRhsEvals(mem.get(), &nfe);
    CVodeGetNumLinRhsEvals(mem.get(), &nfe_ls);
    CVodeGetNumLinSolvSetups(mem.get(), &nsetups);
    CVodeGetNumErrTestFails(mem.get(), &netf);
    CVodeGetNumNonlinSolvConvFails(mem.get(), &ncfn);
    CVodeGetNumJacEvals(mem.get(), &nje);
    if (options_.project) {
      CVodeGetNumProjEvals(mem.get(), &stats_.projections);
      CVodeGetNumProjFails(mem.get(), &stats_.projection_failures);
    }
    CVodeGetLastOrder(mem.get(), &stats_.last_order);
    CVodeGetLastStep(mem.get(), &stats_.last_step);
    stats_.error_test_failures = netf;
    stats_.convergence_failures = ncfn;
    stats_.jacobian_evals = nje;
    stats_.cvode_rhs_evals = nfe + nfe_ls;
    summary.steps = nst;
    summary.factorizations = nsetups;
    summary.rejected_steps = netf + ncfn + stats_.projection_failures;
  }
  summary.rhs_evals = rhs_->counters().rhs_evals;
  cvode_mem_ = nullptr;
  ewt_ = nullptr;
  return summary;
}

}  // namespace dlm
