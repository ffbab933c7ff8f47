// SPDX-License-Identifier: BSD-3-Clause
// The registered steppers (one line each in RegisteredSteppers) and the test's own ERKStep
// program that the ErkPlugin attaches to.
#include "support/stepper_registry.h"

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>

#include <sstream>

#include "baselines/baseline_stepper.h"
#include "dlm/internal/butcher_tables.h"
#include "dlm/constrained_rhs.h"
#include "dlm/internal/dense_cholesky.h"
#include "dlm/erk_plugin.h"
#include "dlm/internal/run_clock.h"
#include "dlm/internal/step_hook.h"
#include "dlm/internal/sundials_handles.h"
#include "support/plugin_programs.h"

namespace dlm {
namespace testing {

StepperFactory DlmStepper(const StepperOptions& options) {
  return [options](const MechanicalSystem& model, const MultiplierOptions& multipliers, double h) {
    StepperSetup setup;
    setup.rhs = MakeConstrainedRhs(model, multipliers);
    StepperOptions o = options;
    if (o.kind == StepperKind::kErkFixed) o.h = h;
    setup.stepper = MakeStepper(setup.rhs.get(), o);
    return setup;
  };
}

namespace {

// A user's ERKStep program with the ErkPlugin attached: ERKStepCreate with the user's RHS (the
// free motion y, M⁻¹ (B + F) of the model), a table, fixed steps, Attach, then the user's own
// loop of ERKStepEvolve(…, ARK_ONE_STEP). With an observer the user's RHS reports every
// evaluation with the plugin's step start; without one, f = NULL (dlm computes the free motion).
class ErkPluginStepper : public Stepper {
 public:
  ErkPluginStepper(const MechanicalSystem& model, const MultiplierOptions& options,
                   std::string method, double h)
      : model_(model),
        plugin_(model, options),
        method_(std::move(method)),
        h_(h),
        M_(model.nq(), model.nq()),
        f_(model.nq()),
        chol_(model.nq()) {}

  RunSummary Integrate(double t0, ConstVectorRef state0, double t_end, double output_every,
                       const OutputFn& output) override {
    const long steps = WholeMultiple(t_end - t0, h_, "t_end - t0", "h");
    const long every =
        output_every > 0.0 ? WholeMultiple(output_every, h_, "output_every", "h") : 1;
    internal::ContextHandle ctx = internal::MakeContext();
    const int n = static_cast<int>(state0.size());
    internal::NVectorHandle y(N_VNew_Serial(n, ctx.get()));
    double* s = N_VGetArrayPointer(y.get());
    std::copy(state0.data(), state0.data() + n, s);
    internal::ErkStepHandle mem(ERKStepCreate(UserRhs, t0, y.get(), ctx.get()));
    internal::ButcherTableHandle table = MakeButcherTable(method_);
    ERKStepSetTable(mem.get(), table.get());
    ERKStepSetFixedStep(mem.get(), h_);
    RunSummary summary;
    summary.t_final = t0;
    if (plugin_.Attach(mem.get(), observer_ ? UserRhs : nullptr, this, nullptr, t0, y.get(), h_) !=
        0) {
      summary.status = plugin_.last_error_code();
      summary.message = plugin_.last_error();
      return summary;
    }
    RunClock clock;
    clock.Start();
    if (output) clock.Excluding([&] { output(0, t0, s); });
    for (long step = 1; step <= steps; ++step) {
      double t = 0.0;
      if (ERKStepEvolve(mem.get(), t_end, y.get(), &t, ARK_ONE_STEP) < 0) {
        summary.status = plugin_.last_error_code() == ReturnCode::kSuccess
                             ? ReturnCode::kIntegratorFailure
                             : plugin_.last_error_code();
        summary.message = plugin_.last_error();
        break;
      }
      summary.steps = step;
      summary.t_final = t;
      if (output && (step % every == 0 || step == steps)) {
        clock.Excluding([&] { output(step, t, s); });
      }
    }
    summary.wall_seconds = clock.Seconds();
    summary.TakeCounters(plugin_.counters());
    return summary;
  }

  StepperPromises promises() const override {  // fixed steps: those of the stepping layer
    StepperPromises p;
    p.stages_see_their_step_start = true;
    p.one_step_exact_for_linear_constraints = true;
    p.violation_order = MakeButcherTable(method_)->q + 1;
    p.pulls_back_inconsistent_start = true;
    p.allocation_free_steps = true;
    return p;
  }

  void set_observer(StageObserver* observer) override { observer_ = observer; }

 private:
  // The user's RHS: the free motion, and the evaluation reported with the plugin's step start.
  static int UserRhs(double t, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<ErkPluginStepper*>(user_data);
    const int n = self->model_.nq();
    const double* s = N_VGetArrayPointer(y);
    double* d = N_VGetArrayPointer(ydot);
    Eigen::Map<const Vector> x(s, n), v(s + n, n);
    self->model_.Mass(t, x, self->M_);
    self->model_.Forces(t, x, v, self->f_);  // models of the suite do not throw here
    if (!self->chol_.Factorize(self->M_)) return -1;
    self->chol_.SolveInPlace(self->f_);
    Eigen::Map<Vector>(d, n) = v;
    Eigen::Map<Vector>(d + n, n) = self->f_;
    if (self->observer_) self->observer_->OnStage(t, s, d, self->plugin_.rhs().step_start());
    return 0;
  }

  const MechanicalSystem& model_;
  ErkPlugin plugin_;
  const std::string method_;
  const double h_;
  StageObserver* observer_ = nullptr;
  Matrix M_;
  Vector f_;
  DenseCholesky chol_;
};

}  // namespace

StepperFactory ErkPluginProgram(const std::string& method) {
  return [method](const MechanicalSystem& model, const MultiplierOptions& multipliers, double h) {
    StepperSetup setup;
    setup.stepper = std::make_unique<ErkPluginStepper>(model, multipliers, method, h);
    return setup;
  };
}

namespace {

// A plugin's user program of plugin_programs.h behind the seam (f = NULL: dlm computes the
// free motion, so a failing model callback is caught by the plugin), with the promises the
// plugin's header states; wall_seconds around the program's loop, outputs left out.
class PluginProgramStepper : public Stepper {
 public:
  PluginProgramStepper(std::unique_ptr<PluginProgram> program, const StepperPromises& promises)
      : program_(std::move(program)), promises_(promises) {}
  RunSummary Integrate(double t0, ConstVectorRef state0, double t_end, double output_every,
                       const OutputFn& output) override {
    RunClock clock;
    clock.Start();
    RunSummary summary = program_->Run(t0, state0, t_end, output_every,
                                       [&](long step, double t, const double* state) {
                                         if (output)
                                           clock.Excluding([&] { output(step, t, state); });
                                       });
    summary.wall_seconds = clock.Seconds();
    return summary;
  }
  StepperPromises promises() const override { return promises_; }
  void set_observer(StageObserver* observer) override { program_->set_observer(observer); }

 private:
  std::unique_ptr<PluginProgram> program_;
  const StepperPromises promises_;
};

}  // namespace

StepperFactory ArkStepPluginProgram(const std::string& method) {
  return [method](const MechanicalSystem& model, const MultiplierOptions& multipliers, double h) {
    ProgramOptions o;
    o.method = method;
    o.h = h;
    o.own_rhs = false;
    o.multiplier = multipliers;
    StepperPromises p;  // fixed steps: those of the stepping layer (arkstep_plugin.h)
    p.stages_see_their_step_start = true;
    p.one_step_exact_for_linear_constraints = true;
    p.violation_order = MakeButcherTable(method)->q + 1;
    p.pulls_back_inconsistent_start = true;
    p.allocation_free_steps = true;
    StepperSetup setup;
    setup.stepper = std::make_unique<PluginProgramStepper>(MakeArkStepProgram(model, o), p);
    return setup;
  };
}

StepperFactory CvodePluginProgram() {
  return [](const MechanicalSystem& model, const MultiplierOptions& multipliers, double) {
    ProgramOptions o;
    o.own_rhs = false;
    o.multiplier = multipliers;
    // cvode_plugin.h: the step start is recovered from CVODE's history (to round-off, not bit
    // for bit), the violation contracts per step but is not removed in one; error control.
    StepperPromises p;
    p.pulls_back_inconsistent_start = true;
    p.allocation_free_steps = true;
    StepperSetup setup;
    setup.stepper = std::make_unique<PluginProgramStepper>(MakeCvodeProgram(model, o), p);
    return setup;
  };
}

StepperFactory CvodeBdfPluginProgram(bool newton) {
  return [newton](const MechanicalSystem& model, const MultiplierOptions& multipliers, double) {
    ProgramOptions o;
    o.own_rhs = false;
    o.multiplier = multipliers;
    o.cvode_bdf = true;
    o.cvode_newton = newton;
    // cvode_plugin.h: BDF ends every step on the constraints to the nonlinear solver's
    // tolerance; CVODE's difference-quotient Jacobian allocates, fixed point does not.
    StepperPromises p;
    p.step_end_violation = 100.0 * o.rtol;
    p.pulls_back_inconsistent_start = true;
    p.allocation_free_steps = !newton;
    StepperSetup setup;
    setup.stepper = std::make_unique<PluginProgramStepper>(MakeCvodeProgram(model, o), p);
    return setup;
  };
}

StepperFactory Baseline(const std::string& solver) {
  return [solver](const MechanicalSystem& model, const MultiplierOptions&, double) {
    BaselineOptions o;
    o.solver = solver;
    o.ida.rtol = o.cvode.rtol = 1e-8;
    o.ida.atol = o.cvode.atol = o.cvode.atol_velocity = 1e-10;
    StepperSetup setup;
    setup.stepper = std::make_unique<BaselineStepper>(model, o);
    return setup;
  };
}

namespace {

StepperOptions Fixed(const char* method) {
  StepperOptions o;
  o.kind = StepperKind::kErkFixed;
  o.method = method;
  return o;
}

StepperOptions Tolerances(StepperKind kind, const char* method) {
  StepperOptions o;
  o.kind = kind;
  o.method = method;
  o.rtol = 1e-8;
  o.atol = 1e-10;
  return o;
}

}  // namespace

const std::vector<StepperEntry>& RegisteredSteppers() {
  static const std::vector<StepperEntry> entries = {
      {"erk_fixed_euler", DlmStepper(Fixed("euler"))},
      {"erk_fixed_heun", DlmStepper(Fixed("heun"))},
      {"erk_fixed_rk4", DlmStepper(Fixed("rk4"))},
      {"erk_fixed_merson", DlmStepper(Fixed("merson"))},
      {"erk_fixed_bogacki_shampine", DlmStepper(Fixed("ARKODE_BOGACKI_SHAMPINE_4_2_3"))},
      {"erk_adaptive_merson", DlmStepper(Tolerances(StepperKind::kErkAdaptive, "merson"))},
      {"erk_adaptive_dormand_prince",
       DlmStepper(Tolerances(StepperKind::kErkAdaptive, "ARKODE_DORMAND_PRINCE_7_4_5"))},
      {"cvode_adams", DlmStepper(Tolerances(StepperKind::kCvodeAdams, "merson"))},
      {"cvode_bdf", DlmStepper(Tolerances(StepperKind::kCvodeBdf, "merson"))},
      {"erk_plugin_rk4", ErkPluginProgram("rk4")},
      {"erk_plugin_merson", ErkPluginProgram("merson")},
      {"arkstep_plugin_rk4", ArkStepPluginProgram("rk4")},
      {"arkstep_plugin_merson", ArkStepPluginProgram("merson")},
      {"cvode_plugin", CvodePluginProgram()},
      {"cvode_plugin_bdf_newton", CvodeBdfPluginProgram(true)},
      {"cvode_plugin_bdf_fixed_point", CvodeBdfPluginProgram(false)},
      {"ida_ggl", Baseline("ida-ggl")},
      {"ida_index3", Baseline("ida-index3")},
      {"cvode_projection", Baseline("cvode-projection")},
  };
  return entries;
}

}  // namespace testing
}  // namespace dlm
