// SPDX-License-Identifier: BSD-3-Clause
// This file implements the construction of IdaBaseline (ida_baseline.h), the step-scaled error
// weights and the IDA run loop (one step per IDASolve call, t_end a stop time, outputs
// interpolated or at stop times). The residual, the pattern and the Jacobian are in
// ida_residual.cc, ida_pattern.cc and ida_jacobian.cc.
#include "baselines/ida_baseline.h"

#include <ida/ida.h>
#include <ida/ida_ls.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <sstream>
#include <utility>

#include "baselines/cvode_projection.h"
#include "baselines/ida_baseline_internal.h"
#include "dlm/error.h"
#include "dlm/internal/mechanical_rhs.h"
#include "dlm/multiplier_options.h"
#include "dlm/internal/serial_vector_ops.h"
#include "dlm/internal/sparse_mechanical_rhs.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/internal/sundials_flags.h"
#include "dlm/internal/sundials_handles.h"

namespace dlm {

using ida_internal::Check;
using ida_internal::FlagName;

namespace {

using IdaHandle = internal::MemoryHandle<IDAFree>;  // the deleters of sundials_handles.h
using internal::LinearSolverHandle;
using internal::MatrixHandle;

}  // namespace

IdaBaseline::IdaBaseline(const MechanicalSystem& system, const IdaOptions& options)
    : system_(system),
      options_(options),
      nq_(system.nq()),
      nc_(system.nc()),
      nv_(system.nv()),
      nk_(system.nc() + system.nv()),
      nu_(2 * system.nq() + system.nc() + system.nv() +
          (options.formulation == IdaFormulation::kGgl ? system.nc() : 0)),
      sparse_(options.use_declared_sparsity && system.HasSparseJacobian() &&
              system.MassBlockSize() > 0),
      rheonomic_(system.IsRheonomic()),
      analytic_(options.analytic_jacobian && !sparse_ && system.nv() == 0 &&
                system.HasTangents()),
      work_(std::make_unique<Workspace>()),
      pattern_(std::make_unique<SparsePattern>()) {
  std::string why;
  if (!options_.IsValid(&why)) throw Error(ReturnCode::kIllInput, "IdaOptions: " + why);
  if (nq_ <= 0 || nc_ < 0 || nv_ < 0 || nk_ > nq_) {
    std::ostringstream os;
    os << "the model has nq = " << nq_ << " positions, nc = " << nc_
       << " holonomic and nv = " << nv_
       << " velocity-level constraints; expected nq > 0 and nc + nv <= nq";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  Workspace& w = *work_;
  if (sparse_) {
    system_.JacobianPattern(&w.jac_entries);
    for (const auto& e : w.jac_entries) {
      if (e.first < 0 || e.first >= nk_ || e.second < 0 || e.second >= nq_) {
        std::ostringstream os;
        os << "the model's JacobianPattern has the entry (" << e.first << ", " << e.second
           << ") outside the " << nk_ << "x" << nq_ << " matrix J = [C; A]";
        throw Error(ReturnCode::kIllInput, os.str());
      }
    }
    w.jac_values.assign(w.jac_entries.size(), 0.0);
    w.block = system_.MassBlockSize();
    if (nq_ % w.block != 0) {
      throw Error(ReturnCode::kIllInput, "the model's MassBlockSize " + std::to_string(w.block) +
                                             " does not divide nq = " + std::to_string(nq_));
    }
    w.mass_blocks.assign(static_cast<size_t>(nq_) * w.block, 0.0);
  } else {
    w.M = Matrix::Zero(nq_, nq_);
    w.J = Matrix::Zero(nk_, nq_);
    w.x_evaluated = Vector::Zero(nq_);
  }
  if (analytic_) {
    w.K = Matrix::Zero(nq_, nq_);
    w.f_y = Matrix::Zero(nq_, nq_);
    w.H = Matrix::Zero(nq_, nq_);
    w.H_mu = Matrix::Zero(nq_, nq_);
    w.G = Matrix::Zero(nc_, nq_);
    if (options_.linear_solver == "klu") w.newton = Matrix::Zero(nu_, nu_);
  }
  w.f = Vector::Zero(nq_);
  w.P = Vector::Zero(nc_);
  w.d = Vector::Zero(nc_);
  w.b = Vector::Zero(nv_);
  w.V = Vector::Zero(nk_);
  w.u_pert.assign(nu_, 0.0);
  w.F_pert.assign(nu_, 0.0);
  w.inc.assign(nu_, 0.0);
  w.weights.assign(nu_, 0.0);
  const double multiplier_atol =
      options_.multiplier_atol > 0.0 ? options_.multiplier_atol : options_.atol;
  w.atol.assign(nu_, multiplier_atol);
  std::fill(w.atol.begin(), w.atol.begin() + 2 * nq_, options_.atol);
  if (options_.formulation == IdaFormulation::kGgl && options_.mu_atol > 0.0) {
    std::fill(w.atol.begin() + 2 * nq_ + nk_, w.atol.end(), options_.mu_atol);
  }
  w.scale.assign(nu_, 0);
  if (options_.scale_by_step) {
    if (options_.formulation == IdaFormulation::kIndex3) {
      std::fill(w.scale.begin() + nq_, w.scale.begin() + 2 * nq_, 1);  // y: index 2
      std::fill(w.scale.begin() + 2 * nq_, w.scale.end(), 2);          // λ: index 3
    } else {
      std::fill(w.scale.begin() + 2 * nq_, w.scale.end(), 1);  // λ, μ: index 2
    }
  }
}

IdaBaseline::~IdaBaseline() = default;

void IdaBaseline::Weights(const double* u, double* weights) {
  const Workspace& w = *work_;
  double h = 0.0;
  if (ida_mem_ != nullptr) IDAGetCurrentStep(ida_mem_, &h);
  // IDA sets the weights of the first step before it has chosen h: use the first-step guess.
  h = h != 0.0 ? std::abs(h) : first_step_guess_;
  // The factor h^scale_i for scale_i = 0, 1, 2 (no pow per component).
  const double factor[3] = {1.0, h > 0.0 ? h : 1.0, h > 0.0 ? h * h : 1.0};
  for (int i = 0; i < nu_; ++i) {
    weights[i] = factor[w.scale[i]] / (options_.rtol * std::abs(u[i]) + w.atol[i]);
  }
}

int IdaBaseline::ResidualFn(double t, N_Vector u, N_Vector u_dot, N_Vector F, void* user_data) {
  auto* self = static_cast<IdaBaseline*>(user_data);
  return GuardCallback(&self->error_, [&] {
    ++self->residual_evals_;
    self->Residual(t, N_VGetArrayPointer(u), N_VGetArrayPointer(u_dot), N_VGetArrayPointer(F));
  });
}

int IdaBaseline::WeightFn(N_Vector u, N_Vector weights, void* user_data) {
  auto* self = static_cast<IdaBaseline*>(user_data);
  return GuardCallback(&self->error_,
                       [&] { self->Weights(N_VGetArrayPointer(u), N_VGetArrayPointer(weights)); });
}

void IdaBaseline::ConsistentStart(double t0, VectorRef x, VectorRef y) {
  double max_P = 0.0, max_V = 0.0;
  Vector u(nu_);
  u.setZero();
  u.head(nq_) = x;
  u.segment(nq_, nq_) = y;
  Violations(t0, u.data(), &max_P, &max_V);
  const double scale = std::max(1.0, std::max(x.cwiseAbs().maxCoeff(), y.cwiseAbs().maxCoeff()));
  stats_.start_violation = std::max(max_P, max_V);
  if (!options_.project_start || !(stats_.start_violation > kConsistentStart * scale)) return;
  if (nq_ > kMaxStartProjectionSize) {
    std::ostringstream os;
    os << "the start violates the constraints by " << stats_.start_violation
       << " and its projection (dense, CvodeProjection::ProjectState) is limited to nq <= "
       << kMaxStartProjectionSize << " positions; the model has " << nq_
       << ": give a consistent start";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  // The Gauss–Newton projection of CVODE-projection (one function for both baselines), in the
  // metric of M: after it P = 0 and V = 0 to round-off, and StartValues' λ₀, ẏ₀ are exact.
  CvodeProjectionOptions o;
  o.rtol = options_.rtol;
  o.atol = options_.atol;
  o.atol_velocity = options_.atol;
  o.metric = ProjectionMetric::kInverseMass;
  o.max_projection_iters = 50;
  CvodeProjection projection(system_, o);
  const Vector x_before = x, y_before = y;
  projection.ProjectState(t0, x, y);
  stats_.start_correction =
      std::max((x - x_before).cwiseAbs().maxCoeff(), (y - y_before).cwiseAbs().maxCoeff());
}

void IdaBaseline::SetUpIda(void* mem, double t0, double t_stop, N_Vector uu, N_Vector up,
                           N_Vector id, N_Vector atol) {
  const double* u = N_VGetArrayPointer(uu);
  const double* u_dot = N_VGetArrayPointer(up);
  const double* id_data = N_VGetArrayPointer(id);
  Check(IDAInit(mem, &IdaBaseline::ResidualFn, t0, uu, up), "IDAInit");
  Check(IDASetUserData(mem, this), "IDASetUserData");
  if (options_.scale_by_step) {
    // The weights of the first step are set before IDA has chosen h. So choose it here with
    // IDA's own rule (ida.c, IDASolve): h₀ = min(0.001 (t_stop − t0), 0.5/‖u̇₀‖), the WRMS
    // norm over the components in the error test, with the unscaled weights.
    first_step_guess_ = options_.initial_step;
    if (first_step_guess_ == 0.0) {
      first_step_guess_ = 1e-3 * (t_stop - t0);
      double sum = 0.0;
      for (int i = 0; i < nu_; ++i) {
        if (options_.suppress_alg && id_data[i] == 0.0) continue;
        const double v = u_dot[i] / (options_.rtol * std::abs(u[i]) + work_->atol[i]);
        sum += v * v;
      }
      const double norm = std::sqrt(sum / nu_);  // N_VWrmsNormMask divides by all of N
      if (norm > 0.5 / first_step_guess_) first_step_guess_ = 0.5 / norm;
      Check(IDASetInitStep(mem, first_step_guess_), "IDASetInitStep");
    }
    Check(IDAWFtolerances(mem, &IdaBaseline::WeightFn), "IDAWFtolerances");
  } else {
    Check(IDASVtolerances(mem, options_.rtol, atol), "IDASVtolerances");
  }
  Check(IDASetId(mem, id), "IDASetId");
  Check(IDASetSuppressAlg(mem, options_.suppress_alg ? SUNTRUE : SUNFALSE), "IDASetSuppressAlg");
  Check(IDASetMaxOrd(mem, options_.max_order), "IDASetMaxOrd");
  Check(IDASetEtaFixedStepBounds(mem, 1.0, options_.fixed_step_max), "IDASetEtaFixedStepBounds");
  if (options_.initial_step > 0.0) {
    Check(IDASetInitStep(mem, options_.initial_step), "IDASetInitStep");
  }
  if (options_.max_step > 0.0) Check(IDASetMaxStep(mem, options_.max_step), "IDASetMaxStep");
}

// The Newton matrix and its linear solver, freed before IDA's memory is (declared after it).
struct IdaBaseline::LinearSolverParts {
  MatrixHandle A;
  LinearSolverHandle LS;
};

void IdaBaseline::AttachLinearSolver(void* mem, SUNContext ctx, N_Vector uu, N_Vector up, double t0,
                                     LinearSolverParts* parts) {
  // The pattern is probed at the start values (uu, up hold u₀, u̇₀ before the first step).
  const double* u = N_VGetArrayPointer(uu);
  const double* u_dot = N_VGetArrayPointer(up);
  MatrixHandle* A = &parts->A;
  LinearSolverHandle* LS = &parts->LS;
  if (options_.linear_solver == "klu") {
    ProbePattern(t0, u, u_dot);
    stats_.generated_jacobian = true;
    A->reset(SUNSparseMatrix(nu_, nu_, stats_.jacobian_nonzeros, CSC_MAT, ctx));
    if (!*A) throw Error(ReturnCode::kInternal, "SUNSparseMatrix failed");
    LS->reset(SUNLinSol_KLU(uu, A->get(), ctx));
    if (!*LS) throw Error(ReturnCode::kInternal, "SUNLinSol_KLU failed");
    // AMD: COLAMD gave 1.8× the fill and 3× the time (docs/sundials.md "KLU orderings").
    Check(SUNLinSol_KLUSetOrdering(LS->get(), 0), "SUNLinSol_KLUSetOrdering");
    Check(IDASetLinearSolver(mem, LS->get(), A->get()), "IDASetLinearSolver");
    Check(IDASetJacFn(mem, &IdaBaseline::JacobianFn), "IDASetJacFn");
  } else {
    A->reset(SUNDenseMatrix(nu_, nu_, ctx));
    if (!*A) throw Error(ReturnCode::kInternal, "SUNDenseMatrix failed");
    LS->reset(SUNLinSol_Dense(uu, A->get(), ctx));
    if (!*LS) throw Error(ReturnCode::kInternal, "SUNLinSol_Dense failed");
    Check(IDASetLinearSolver(mem, LS->get(), A->get()), "IDASetLinearSolver");
    if (options_.generated_jacobian) {
      // The same Jacobian as KLU's (exact blocks, grouped difference quotients), scattered
      // into the dense matrix: a few residuals per Jacobian instead of IDA's one per column.
      if (!analytic_) ProbePattern(t0, u, u_dot);  // the analytic one needs no pattern
      Check(IDASetJacFn(mem, &IdaBaseline::JacobianFn), "IDASetJacFn");
      stats_.generated_jacobian = true;
    }
  }
}

void IdaBaseline::ReadCounters(void* mem, RunSummary* summary) {
  long netf = 0, ncfn = 0, nni = 0, nje = 0, nsetups = 0, nre = 0, nre_ls = 0;
  IDAGetNumErrTestFails(mem, &netf);
  IDAGetNumNonlinSolvConvFails(mem, &ncfn);
  IDAGetNumNonlinSolvIters(mem, &nni);
  IDAGetNumJacEvals(mem, &nje);
  IDAGetNumLinSolvSetups(mem, &nsetups);
  IDAGetNumResEvals(mem, &nre);
  IDAGetNumLinResEvals(mem, &nre_ls);
  stats_.error_test_failures = netf;
  stats_.convergence_failures = ncfn;
  stats_.newton_iterations = nni;
  stats_.jacobian_evals = nje;
  stats_.linear_setups = nsetups;
  stats_.residual_evals_ida = nre;
  stats_.residual_evals_jacobian += nre_ls;  // IDA's dense difference quotients
  summary->rejected_steps = netf + ncfn;
  summary->factorizations = nsetups;
}

// Longer than ~80 lines: the handles (context, vectors, IDA memory, linear solver) live in one
// scope in the order of creation, and the one-step loop with its interpolated outputs, stop
// times and failure messages uses all of them; the set-up is in SetUpIda and
// AttachLinearSolver, the counters in ReadCounters.
RunSummary IdaBaseline::Run(double t0, ConstVectorRef x0, ConstVectorRef y0, double t_end,
                            double output_every, const OutputFn& output) {
  CheckState(system_, x0, y0, "IdaBaseline start value");
  if (!std::isfinite(t0) || !std::isfinite(t_end) || !(t_end > t0) || !(output_every >= 0.0) ||
      !std::isfinite(output_every)) {
    throw Error(ReturnCode::kIllInput,
                "expected finite t0 < t_end and output_every >= 0 (0: every step)");
  }
  const int n = nq_;
  RunSummary summary;
  summary.t_final = t0;
  stats_ = IdaStats();
  stats_.state_size = nu_;
  error_.Clear();
  residual_evals_ = 0;
  work_->mass_ready = false;
  work_->evaluated = false;
  std::string ida_message;

  long next_k = 1;
  auto output_time = [&](long k) {
    if (output_every == 0.0) return t_end;
    const double t = t0 + static_cast<double>(k) * output_every;
    return (t >= t_end - 1e-12 * std::max(1.0, std::abs(t_end))) ? t_end : t;
  };
  // With interpolated outputs IDA's only stop time is t_end; the output times in between are
  // read from its interpolating polynomial (IDAGetSolution).
  const bool interpolate = options_.interpolate_outputs && output_every > 0.0;
  double t_stop = interpolate ? t_end : output_time(next_k);

  // Violations at the start and at every accepted step end; output at the output times.
  auto record = [&](double t, const double* u) {
    double max_P = 0.0, max_V = 0.0;
    Violations(t, u, &max_P, &max_V);
    summary.max_abs_P = std::max(summary.max_abs_P, max_P);
    summary.max_abs_V = std::max(summary.max_abs_V, max_V);
  };
  const Vector zero_mu = Vector::Zero(nc_);
  auto write = [&](double t, const double* u) {
    if (!output) return;
    Eigen::Map<const Vector> x(u, n), y(u + n, n), lambda(u + 2 * n, nk_);
    if (options_.formulation == IdaFormulation::kGgl) {
      output(t, x, y, lambda, Eigen::Map<const Vector>(u + 2 * n + nk_, nc_));
    } else {
      output(t, x, y, lambda, zero_mu);
    }
  };

  try {
    internal::ContextHandle ctx = internal::MakeContext();
    internal::NVectorHandle uu(N_VNew_Serial(nu_, ctx.get()));
    internal::NVectorHandle up(N_VNew_Serial(nu_, ctx.get()));
    internal::NVectorHandle id(N_VNew_Serial(nu_, ctx.get()));
    internal::NVectorHandle atol(N_VNew_Serial(nu_, ctx.get()));
    internal::NVectorHandle u_out(N_VNew_Serial(nu_, ctx.get()));
    if (!uu || !up || !id || !atol || !u_out) {
      throw Error(ReturnCode::kInternal, "N_VNew_Serial failed");
    }
    // The same serial-vector operations as dlm's own drivers (serial_vector_ops.h: the build's
    // choice), so that the comparison is of the methods.
    internal::UseEigenSerialOps(uu.get());  // IDA's work vectors are clones of uu
    internal::UseEigenSerialOps(up.get());
    double* u = N_VGetArrayPointer(uu.get());
    double* u_dot = N_VGetArrayPointer(up.get());
    Eigen::Map<Vector> u_map(u, nu_), u_dot_map(u_dot, nu_);
    Vector x_start = x0, y_start = y0;
    ConsistentStart(t0, x_start, y_start);
    StartValues(t0, x_start, y_start, u_map, u_dot_map);
    {
      std::vector<double> F(nu_);
      Residual(t0, u, u_dot, F.data());
      for (double v : F) stats_.initial_residual = std::max(stats_.initial_residual, std::abs(v));
    }
    record(t0, u);
    write(t0, u);

    double* id_data = N_VGetArrayPointer(id.get());
    std::fill(id_data, id_data + nu_, 0.0);
    std::fill(id_data, id_data + 2 * n, 1.0);
    if (options_.formulation == IdaFormulation::kIndex3 && options_.exclude_index3_velocities) {
      std::fill(id_data + n, id_data + 2 * n, 0.0);  // error-test mask only (see the header)
    }
    std::copy(work_->atol.begin(), work_->atol.end(), N_VGetArrayPointer(atol.get()));

    IdaHandle mem(IDACreate(ctx.get()));
    if (!mem) throw Error(ReturnCode::kInternal, "IDACreate failed");
    ida_mem_ = mem.get();
    Check(sun::KeepIdaErrors(ctx.get(), mem.get(), &ida_message), "the error handler");
    SetUpIda(mem.get(), t0, t_stop, uu.get(), up.get(), id.get(), atol.get());

    LinearSolverParts linear_solver;
    AttachLinearSolver(mem.get(), ctx.get(), uu.get(), up.get(), t0, &linear_solver);
    Check(IDASetStopTime(mem.get(), t_stop), "IDASetStopTime");

    double t = t0;
    for (;;) {
      if (summary.steps >= options_.max_steps) {
        std::ostringstream os;
        os << "max_steps = " << options_.max_steps << " steps taken, reaching only t = " << t
           << " of t_end = " << t_end;
        summary.status = ReturnCode::kIntegratorFailure;
        summary.message = os.str();
        break;
      }
      double t_ret = t;
      const auto step_start = std::chrono::steady_clock::now();
      const int flag = IDASolve(mem.get(), t_stop, &t_ret, uu.get(), up.get(), IDA_ONE_STEP);
      summary.wall_seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - step_start).count();
      if (flag < 0) {
        std::ostringstream os;
        os << FlagName(flag) << " at t = " << t;
        if (error_.failed())
          os << ": " << error_.message();
        else if (!ida_message.empty())
          os << ": " << ida_message;
        summary.status = error_.failed() && error_.code() != ReturnCode::kRecoverable &&
                                 error_.code() != ReturnCode::kNonFinite
                             ? error_.code()
                             : ReturnCode::kIntegratorFailure;
        summary.message = os.str();
        break;
      }
      error_.Clear();  // a recoverable callback failure that IDA retried past
      ++summary.steps;
      t = t_ret;
      summary.t_final = t;
      double h_used = 0.0;
      int order = 0;
      IDAGetLastStep(mem.get(), &h_used);
      IDAGetLastOrder(mem.get(), &order);
      stats_.last_order = order;
      stats_.max_order_used = std::max(stats_.max_order_used, order);
      stats_.min_step = summary.steps == 1 ? h_used : std::min(stats_.min_step, h_used);
      stats_.max_step = std::max(stats_.max_step, h_used);
      record(t, u);
      if (interpolate) {
        for (double t_out = output_time(next_k); t_out < t_end && t_out <= t;
             t_out = output_time(++next_k)) {
          Check(IDAGetDky(mem.get(), t_out, 0, u_out.get()), "IDAGetDky");
          const double* u_at = N_VGetArrayPointer(u_out.get());
          record(t_out, u_at);
          write(t_out, u_at);
        }
      }
      if (output_every == 0.0 || flag == IDA_TSTOP_RETURN) write(t, u);
      if (flag == IDA_TSTOP_RETURN) {
        if (t_stop == t_end) break;
        t_stop = output_time(++next_k);
        Check(IDASetStopTime(mem.get(), t_stop), "IDASetStopTime");
      }
    }

    ReadCounters(mem.get(), &summary);
    ida_mem_ = nullptr;
  } catch (const Error& e) {
    ida_mem_ = nullptr;
    summary.status = e.code();
    summary.message = e.what();
  } catch (const std::exception& e) {
    ida_mem_ = nullptr;
    summary.status = ReturnCode::kInternal;
    summary.message = e.what();
  }
  summary.rhs_evals = residual_evals_;
  return summary;
}

}  // namespace dlm
