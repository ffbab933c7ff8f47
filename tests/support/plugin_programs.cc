// SPDX-License-Identifier: BSD-3-Clause
// The user programs of plugin_programs.h.
#include "support/plugin_programs.h"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dlm/arkstep_plugin.h"
#include "dlm/internal/butcher_tables.h"
#include "dlm/internal/plugin_access.h"
#include "dlm/cvode_plugin.h"
#include "dlm/erk_plugin.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/internal/sundials_handles.h"

namespace dlm {
namespace testing {
namespace {

// The user's own free-motion RHS: ẋ = y, ẏ = M⁻¹ (B + F), storage sized once.
struct FreeMotion {
  explicit FreeMotion(const MechanicalSystem& m) : model(m), n(m.nq()), M(n, n), f(n), llt(n) {}
  static int Rhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<FreeMotion*>(user_data);
    const int n = self->n;
    const double* s = N_VGetArrayPointer(y);
    double* d = N_VGetArrayPointer(ydot);
    Eigen::Map<const Vector> x(s, n), v(s + n, n);
    self->model.Mass(t, x, self->M);
    self->model.Forces(t, x, v, self->f);
    self->llt.compute(self->M);
    self->llt.solveInPlace(self->f);
    for (int i = 0; i < n; ++i) {
      d[i] = s[n + i];
      d[n + i] = self->f[i];
    }
    return 0;
  }
  const MechanicalSystem& model;
  const int n;
  Matrix M;
  Vector f;
  Eigen::LLT<Matrix> llt;
};

// Fills the end of a summary from a plugin's failure (or the integrator's flag) and counters.
template <typename Plugin>
void Finish(Plugin& plugin, int flag, const char* integrator, RunSummary* summary) {
  if (flag < 0) {
    summary->status = plugin.last_error_code() != ReturnCode::kSuccess
                          ? plugin.last_error_code()
                          : ReturnCode::kIntegratorFailure;
    std::ostringstream os;
    os << integrator << " returned " << flag << " after t = " << summary->t_final;
    if (!plugin.last_error().empty()) os << ": " << plugin.last_error();
    summary->message = os.str();
  }
  summary->TakeCounters(plugin.counters());
  summary->linear_solver = plugin.rhs().LinearSolverDescription();
}

// The output times t0 + k·output_every, hit by the program's own loop: `advance(tout, &t,
// one_step)` takes the integrator to tout, or one step towards it (output_every = 0: an output
// after every step), and returns its flag.
template <typename Advance>
int OutputLoop(double t0, double t_end, double output_every, N_Vector y,
               const ProgramOutputFn& output, RunSummary* summary, Advance&& advance) {
  if (output) output(0, t0, N_VGetArrayPointer(y));
  summary->t_final = t0;
  const bool every_step = output_every == 0.0;
  for (long k = 1;; ++k) {
    double tout = every_step ? t_end : t0 + static_cast<double>(k) * output_every;
    if (tout > t_end - 1e-12 * std::abs(t_end)) tout = t_end;
    double t = summary->t_final;
    const int flag = advance(tout, &t, every_step);
    if (flag < 0) return flag;
    summary->t_final = t;
    if (output) output(k, t, N_VGetArrayPointer(y));
    if (every_step ? t >= t_end : tout == t_end) return 0;
  }
}

// ERKStep or ARKStep: fixed steps advance with ARK_ONE_STEP (whole numbers of steps per output),
// adaptive ones with ARK_NORMAL to each output time (ARK_ONE_STEP for an output every step).
template <typename Evolve>
int ArkodeLoop(double h, double t0, double t_end, double output_every, N_Vector y,
               const ProgramOutputFn& output, RunSummary* summary, Evolve&& evolve) {
  return OutputLoop(t0, t_end, output_every, y, output, summary,
                    [&](double tout, double* t, bool one_step) {
                      if (h == 0.0) return evolve(tout, t, one_step ? ARK_ONE_STEP : ARK_NORMAL);
                      const long steps = one_step ? 1 : std::lround((tout - *t) / h);
                      for (long i = 0; i < steps; ++i) {
                        const int flag = evolve(t_end + h, t, ARK_ONE_STEP);
                        if (flag < 0) return flag;
                      }
                      return 0;
                    });
}

// What every program holds: its options, its own free-motion RHS and the plugin.
template <typename Plugin>
class ProgramBase : public PluginProgram {
 public:
  ProgramBase(const MechanicalSystem& model, const ProgramOptions& options)
      : options_(options), free_(model), plugin_(model, options.multiplier) {}
  ProgramBase(const MechanicalSystem& model, const ProgramOptions& options,
              const CvodePluginOptions& plugin_options)
      : options_(options), free_(model), plugin_(model, options.multiplier, plugin_options) {}
  void set_observer(StageObserver* observer) override { internal::PluginAccess::SetObserver(plugin_, observer); }

 protected:
  // The program's state vector, holding state0.
  static internal::NVectorHandle State(SUNContext ctx, ConstVectorRef state0) {
    internal::NVectorHandle y(N_VNew_Serial(state0.size(), ctx));
    std::copy(state0.data(), state0.data() + state0.size(), N_VGetArrayPointer(y.get()));
    return y;
  }
  // The RHS the program gives the plugin: its own, or none (dlm's free motion).
  UserRhsFn GivenRhs() const { return options_.own_rhs ? FreeMotion::Rhs : nullptr; }
  // The summary of a refused attachment.
  RunSummary Refused() const {
    RunSummary summary;
    summary.status = plugin_.last_error_code();
    summary.message = plugin_.last_error();
    return summary;
  }

  ProgramOptions options_;
  FreeMotion free_;
  Plugin plugin_;
};

// ERKStep's and ARKStep's calls, so that one program serves both.
struct ErkStepCalls {
  using Plugin = ErkPlugin;
  static constexpr const char* kEvolve = "ERKStepEvolve";
  static void* Create(N_Vector y, double t0, SUNContext ctx) {
    return ERKStepCreate(FreeMotion::Rhs, t0, y, ctx);
  }
  static void SetTable(void* mem, ARKodeButcherTable table) { ERKStepSetTable(mem, table); }
  static void SetFixedStep(void* mem, double h) { sun::erk::SetFixedStep(mem, h); }
  static void SetTolerances(void* mem, double r, double a) { sun::erk::SStolerances(mem, r, a); }
  static void SetMaxNumSteps(void* mem, long n) { sun::erk::SetMaxNumSteps(mem, n); }
  static int Evolve(void* mem, double tout, N_Vector y, double* t, int task) {
    return sun::erk::Evolve(mem, tout, y, t, task);
  }
  static void Counts(void* mem, long* steps, long* attempts) {
    sun::erk::GetNumSteps(mem, steps);
    sun::erk::GetNumStepAttempts(mem, attempts);
  }
  static void Free(void** mem) { sun::erk::Free(mem); }
};

struct ArkStepCalls {
  using Plugin = ArkStepPlugin;
  static constexpr const char* kEvolve = "ARKStepEvolve";
  static void* Create(N_Vector y, double t0, SUNContext ctx) {
    return ARKStepCreate(FreeMotion::Rhs, nullptr, t0, y, ctx);  // explicit: no fi
  }
  static void SetTable(void* mem, ARKodeButcherTable table) {
    ARKStepSetTables(mem, table->q, table->p, nullptr, table);
  }
  static void SetFixedStep(void* mem, double h) { sun::ark::SetFixedStep(mem, h); }
  static void SetTolerances(void* mem, double r, double a) { sun::ark::SStolerances(mem, r, a); }
  static void SetMaxNumSteps(void* mem, long n) { sun::ark::SetMaxNumSteps(mem, n); }
  static int Evolve(void* mem, double tout, N_Vector y, double* t, int task) {
    return sun::ark::Evolve(mem, tout, y, t, task);
  }
  static void Counts(void* mem, long* steps, long* attempts) {
    sun::ark::GetNumSteps(mem, steps);
    sun::ark::GetNumStepAttempts(mem, attempts);
  }
  static void Free(void** mem) { sun::ark::Free(mem); }
};

// A user's ERKStep or ARKStep program: table, fixed step or tolerances, the plugin attached.
template <typename Calls>
class ArkodeProgram : public ProgramBase<typename Calls::Plugin> {
 public:
  using ProgramBase<typename Calls::Plugin>::ProgramBase;
  RunSummary Run(double t0, ConstVectorRef state0, double t_end, double output_every,
                 const ProgramOutputFn& output) override {
    const ProgramOptions& options = this->options_;
    internal::ContextHandle ctx = internal::MakeContext();
    internal::NVectorHandle y = this->State(ctx.get(), state0);
    void* mem = Calls::Create(y.get(), t0, ctx.get());
    internal::ButcherTableHandle table = MakeButcherTable(options.method);
    Calls::SetTable(mem, table.get());
    if (options.h > 0.0) {
      Calls::SetFixedStep(mem, options.h);
    } else {
      Calls::SetTolerances(mem, options.rtol, options.atol);
    }
    Calls::SetMaxNumSteps(mem, 10000000);
    RunSummary summary;
    if (this->plugin_.Attach(mem, this->GivenRhs(), &this->free_, nullptr, t0, y.get(),
                             options.h) != 0) {
      summary = this->Refused();
    } else {
      const int flag = ArkodeLoop(options.h, t0, t_end, output_every, y.get(), output, &summary,
                                  [&](double tout, double* t, int task) {
                                    return Calls::Evolve(mem, tout, y.get(), t, task);
                                  });
      long steps = 0, attempts = 0;
      Calls::Counts(mem, &steps, &attempts);
      summary.steps = steps;
      summary.rejected_steps = attempts - steps;
      Finish(this->plugin_, flag, Calls::kEvolve, &summary);
    }
    Calls::Free(&mem);
    return summary;
  }
};

// The program's own Jacobian of its UNCONSTRAINED f (what a CVODE program that has one passes
// to CVodeSetJacFn), by forward differences of FreeMotion::Rhs.
int UnconstrainedJacobian(double t, N_Vector y, N_Vector, SUNMatrix J, void* user_data,
                          N_Vector tmp1, N_Vector tmp2, N_Vector) {
  // (CVODE's fy is dlm's constrained f: the program's Jacobian knows only its own.)
  const sunindextype n = N_VGetLength(y);
  double* yd = N_VGetArrayPointer(y);
  FreeMotion::Rhs(t, y, tmp2, user_data);
  for (sunindextype j = 0; j < n; ++j) {
    const double saved = yd[j];
    const double e = 1e-8 * std::max(1.0, std::abs(saved));
    yd[j] = saved + e;
    FreeMotion::Rhs(t, y, tmp1, user_data);
    yd[j] = saved;
    const double* f1 = N_VGetArrayPointer(tmp1);
    const double* f0 = N_VGetArrayPointer(tmp2);
    for (sunindextype i = 0; i < n; ++i) {
      const double v = (f1[i] - f0[i]) / e;
      if (SUNMatGetID(J) == SUNMATRIX_DENSE) {
        SM_ELEMENT_D(J, i, j) = v;
      } else {
        SM_ELEMENT_B(J, i, j) = v;
      }
    }
  }
  return 0;
}

class CvodeProgram : public ProgramBase<CvodePlugin> {
 public:
  CvodeProgram(const MechanicalSystem& model, const ProgramOptions& options)
      : ProgramBase<CvodePlugin>(model, options, options.cvode_plugin) {}
  RunSummary Run(double t0, ConstVectorRef state0, double t_end, double output_every,
                 const ProgramOutputFn& output) override {
    const ProgramOptions& o = options_;
    internal::ContextHandle ctx = internal::MakeContext();
    internal::NVectorHandle y = State(ctx.get(), state0);
    const sunindextype n = N_VGetLength(y.get());
    void* mem = CVodeCreate(o.cvode_bdf ? CV_BDF : CV_ADAMS, ctx.get());
    RunSummary summary;
    SUNNonlinearSolver nls = nullptr;
    SUNMatrix A = nullptr;
    SUNLinearSolver LS = nullptr;
    counts_ = CvodeProgramCounts();
    // In place of CVodeInit(mem, FreeMotion::Rhs, t0, y):
    if (plugin_.Init(mem, GivenRhs(), &free_, t0, y.get()) != 0) {
      summary = Refused();
    } else {
      CVodeSStolerances(mem, o.rtol, o.atol);
      if (o.cvode_newton) {
        if (o.cvode_linear_solver == "spgmr") {
          LS = SUNLinSol_SPGMR(y.get(), SUN_PREC_NONE, 0, ctx.get());
        } else if (o.cvode_linear_solver == "band") {
          A = SUNBandMatrix(n, n - 1, n - 1, ctx.get());
          LS = SUNLinSol_Band(y.get(), A, ctx.get());
        } else {
          A = SUNDenseMatrix(n, n, ctx.get());
          LS = SUNLinSol_Dense(y.get(), A, ctx.get());
        }
        CVodeSetLinearSolver(mem, LS, A);
        if (o.cvode_user_jacobian && A != nullptr) CVodeSetJacFn(mem, UnconstrainedJacobian);
        if (o.cvode_jac_eval_frequency > 0) {
          CVodeSetJacEvalFrequency(mem, o.cvode_jac_eval_frequency);
          CVodeSetLSetupFrequency(mem, 1);
        }
      } else {
        nls = SUNNonlinSol_FixedPoint(y.get(), 0, ctx.get());
        CVodeSetNonlinearSolver(mem, nls);
      }
      CVodeSetMaxNumSteps(mem, 10000000);
      const int flag = OutputLoop(
          t0, t_end, output_every, y.get(), output, &summary,
          [&](double tout, double* t, bool one_step) {
            if (o.cvode_stop_at_outputs) CVodeSetStopTime(mem, tout);  // one step: t_end
            return CVode(mem, tout, y.get(), t, one_step ? CV_ONE_STEP : CV_NORMAL);
          });
      CVodeGetNumSteps(mem, &counts_.steps);
      CVodeGetNumErrTestFails(mem, &counts_.error_test_failures);
      CVodeGetNumNonlinSolvConvFails(mem, &counts_.convergence_failures);
      CVodeGetNumNonlinSolvIters(mem, &counts_.nonlinear_iters);
      CVodeGetNumRhsEvals(mem, &counts_.rhs_calls);
      if (LS != nullptr) CVodeGetNumJacEvals(mem, &counts_.jacobian_evals);
      counts_.plugin = plugin_.stats();
      summary.steps = counts_.steps;
      summary.rejected_steps = counts_.error_test_failures + counts_.convergence_failures;
      Finish(plugin_, flag, "CVode", &summary);
    }
    CVodeFree(&mem);
    if (nls != nullptr) SUNNonlinSolFree(nls);
    if (LS != nullptr) SUNLinSolFree(LS);
    if (A != nullptr) SUNMatDestroy(A);
    return summary;
  }
  const CvodeProgramCounts& counts() const { return counts_; }

 private:
  CvodeProgramCounts counts_;
};

}  // namespace

std::unique_ptr<PluginProgram> MakeErkStepProgram(const MechanicalSystem& model,
                                                  const ProgramOptions& options) {
  return std::make_unique<ArkodeProgram<ErkStepCalls>>(model, options);
}

std::unique_ptr<PluginProgram> MakeArkStepProgram(const MechanicalSystem& model,
                                                  const ProgramOptions& options) {
  return std::make_unique<ArkodeProgram<ArkStepCalls>>(model, options);
}

std::unique_ptr<PluginProgram> MakeCvodeProgram(const MechanicalSystem& model,
                                                const ProgramOptions& options) {
  return std::make_unique<CvodeProgram>(model, options);
}

const CvodeProgramCounts& CvodeCounts(const PluginProgram& program) {
  return dynamic_cast<const CvodeProgram&>(program).counts();
}

}  // namespace testing
}  // namespace dlm
