// The user programs of plugin_programs.h.
#include "support/plugin_programs.h"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <sstream>

#include "dlm/arkstep_plugin.h"
#include "dlm/butcher_tables.h"
#include "dlm/cvode_plugin.h"
#include "dlm/erk_plugin.h"
#include "dlm/sundials_handles.h"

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
  summary->linear_solver = plugin.link().rhs().LinearSolverDescription();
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

class ErkStepProgram : public PluginProgram {
 public:
  ErkStepProgram(const MechanicalSystem& model, const ProgramOptions& options)
      : options_(options), free_(model), plugin_(model, options.multiplier) {}
  void set_observer(StageObserver* observer) override { plugin_.set_observer(observer); }
  RunSummary Run(double t0, ConstVectorRef state0, double t_end, double output_every,
                 const ProgramOutputFn& output) override {
    internal::ContextHandle ctx = internal::MakeContext();
    internal::NVectorHandle y(N_VNew_Serial(state0.size(), ctx.get()));
    std::copy(state0.data(), state0.data() + state0.size(), N_VGetArrayPointer(y.get()));
    internal::ErkStepHandle mem(ERKStepCreate(FreeMotion::Rhs, t0, y.get(), ctx.get()));
    internal::ButcherTableHandle table = MakeButcherTable(options_.method);
    ERKStepSetTable(mem.get(), table.get());
    if (options_.h > 0.0) {
      ERKStepSetFixedStep(mem.get(), options_.h);
    } else {
      ERKStepSStolerances(mem.get(), options_.rtol, options_.atol);
    }
    ERKStepSetMaxNumSteps(mem.get(), 10000000);
    RunSummary summary;
    const int attach = plugin_.Attach(mem.get(), options_.own_rhs ? FreeMotion::Rhs : nullptr,
                                      &free_, nullptr, t0, y.get(), options_.h);
    if (attach != 0) {
      summary.status = plugin_.last_error_code();
      summary.message = plugin_.last_error();
      return summary;
    }
    const int flag = ArkodeLoop(options_.h, t0, t_end, output_every, y.get(), output, &summary,
                                [&](double tout, double* t, int task) {
                                  return ERKStepEvolve(mem.get(), tout, y.get(), t, task);
                                });
    long steps = 0, attempts = 0;
    ERKStepGetNumSteps(mem.get(), &steps);
    ERKStepGetNumStepAttempts(mem.get(), &attempts);
    summary.steps = steps;
    summary.rejected_steps = attempts - steps;
    Finish(plugin_, flag, "ERKStepEvolve", &summary);
    return summary;
  }

 private:
  ProgramOptions options_;
  FreeMotion free_;
  ErkPlugin plugin_;
};

class ArkStepProgram : public PluginProgram {
 public:
  ArkStepProgram(const MechanicalSystem& model, const ProgramOptions& options)
      : options_(options), free_(model), plugin_(model, options.multiplier) {}
  void set_observer(StageObserver* observer) override { plugin_.set_observer(observer); }
  RunSummary Run(double t0, ConstVectorRef state0, double t_end, double output_every,
                 const ProgramOutputFn& output) override {
    internal::ContextHandle ctx = internal::MakeContext();
    internal::NVectorHandle y(N_VNew_Serial(state0.size(), ctx.get()));
    std::copy(state0.data(), state0.data() + state0.size(), N_VGetArrayPointer(y.get()));
    void* mem = ARKStepCreate(FreeMotion::Rhs, nullptr, t0, y.get(), ctx.get());
    internal::ButcherTableHandle table = MakeButcherTable(options_.method);
    ARKStepSetTables(mem, table->q, table->p, nullptr, table.get());
    if (options_.h > 0.0) {
      ARKStepSetFixedStep(mem, options_.h);
    } else {
      ARKStepSStolerances(mem, options_.rtol, options_.atol);
    }
    ARKStepSetMaxNumSteps(mem, 10000000);
    RunSummary summary;
    const int attach = plugin_.Attach(mem, options_.own_rhs ? FreeMotion::Rhs : nullptr, &free_,
                                      nullptr, t0, y.get(), options_.h);
    int flag = 0;
    if (attach != 0) {
      summary.status = plugin_.last_error_code();
      summary.message = plugin_.last_error();
    } else {
      flag = ArkodeLoop(options_.h, t0, t_end, output_every, y.get(), output, &summary,
                        [&](double tout, double* t, int task) {
                          return ARKStepEvolve(mem, tout, y.get(), t, task);
                        });
      long steps = 0, attempts = 0;
      ARKStepGetNumSteps(mem, &steps);
      ARKStepGetNumStepAttempts(mem, &attempts);
      summary.steps = steps;
      summary.rejected_steps = attempts - steps;
      Finish(plugin_, flag, "ARKStepEvolve", &summary);
    }
    ARKStepFree(&mem);
    return summary;
  }
  ArkStepPlugin& plugin() { return plugin_; }

 private:
  ProgramOptions options_;
  FreeMotion free_;
  ArkStepPlugin plugin_;
};

class CvodeProgram : public PluginProgram {
 public:
  CvodeProgram(const MechanicalSystem& model, const ProgramOptions& options)
      : options_(options), free_(model), plugin_(model, options.multiplier) {}
  void set_observer(StageObserver* observer) override { plugin_.set_observer(observer); }
  RunSummary Run(double t0, ConstVectorRef state0, double t_end, double output_every,
                 const ProgramOutputFn& output) override {
    internal::ContextHandle ctx = internal::MakeContext();
    internal::NVectorHandle y(N_VNew_Serial(state0.size(), ctx.get()));
    std::copy(state0.data(), state0.data() + state0.size(), N_VGetArrayPointer(y.get()));
    void* mem = CVodeCreate(CV_ADAMS, ctx.get());
    RunSummary summary;
    // In place of CVodeInit(mem, FreeMotion::Rhs, t0, y):
    const int init =
        plugin_.Init(mem, options_.own_rhs ? FreeMotion::Rhs : nullptr, &free_, t0, y.get());
    SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(y.get(), 0, ctx.get());
    if (init != 0) {
      summary.status = plugin_.last_error_code();
      summary.message = plugin_.last_error();
    } else {
      CVodeSStolerances(mem, options_.rtol, options_.atol);
      CVodeSetNonlinearSolver(mem, nls);
      CVodeSetMaxNumSteps(mem, 10000000);
      const int flag =
          OutputLoop(t0, t_end, output_every, y.get(), output, &summary,
                     [&](double tout, double* t, bool one_step) {
                       return CVode(mem, tout, y.get(), t, one_step ? CV_ONE_STEP : CV_NORMAL);
                     });
      long steps = 0, netf = 0, ncf = 0;
      CVodeGetNumSteps(mem, &steps);
      CVodeGetNumErrTestFails(mem, &netf);
      CVodeGetNumNonlinSolvConvFails(mem, &ncf);
      summary.steps = steps;
      summary.rejected_steps = netf + ncf;
      Finish(plugin_, flag, "CVode", &summary);
    }
    CVodeFree(&mem);
    SUNNonlinSolFree(nls);
    return summary;
  }

 private:
  ProgramOptions options_;
  FreeMotion free_;
  CvodePlugin plugin_;
};

}  // namespace

std::unique_ptr<PluginProgram> MakeErkStepProgram(const MechanicalSystem& model,
                                                  const ProgramOptions& options) {
  return std::make_unique<ErkStepProgram>(model, options);
}

std::unique_ptr<PluginProgram> MakeArkStepProgram(const MechanicalSystem& model,
                                                  const ProgramOptions& options) {
  return std::make_unique<ArkStepProgram>(model, options);
}

std::unique_ptr<PluginProgram> MakeCvodeProgram(const MechanicalSystem& model,
                                                const ProgramOptions& options) {
  return std::make_unique<CvodeProgram>(model, options);
}

}  // namespace testing
}  // namespace dlm
