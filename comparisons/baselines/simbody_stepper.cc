// SPDX-License-Identifier: BSD-3-Clause
// Simbody's integrators behind the stepper seam (simbody_stepper.h).
#include "baselines/simbody_stepper.h"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <fstream>
#include <sstream>

#include "baselines/simbody_model.h"
#include "dlm/constrained_rhs.h"
#include "dlm/error.h"
#include "dlm/internal/run_clock.h"

namespace dlm {
namespace {

class SimbodyStepper final : public Stepper {
 public:
  SimbodyStepper(const MechanicalSystem& system, const SimbodyOptions& options)
      : options_(options),
        model_(system, options.solver == "simbody-pin" ? SimbodyModel::Form::kPin
                                                       : SimbodyModel::Form::kCartesian),
        n_(system.nq()),
        state_(2 * system.nq()),
        P_(system.nc()),
        V_(system.nc() + system.nv()) {
    // The classical multiplier's RHS, for the violations P and V only.
    MultiplierOptions classical;
    classical.formulation = Formulation::kClassical;
    violations_ = MakeConstrainedRhs(system, classical);
  }

  StepperPromises promises() const override {
    StepperPromises p;
    // Integrator::initialize projects the Cartesian form's start onto the constraints; the pin
    // form refuses a start off them.
    p.pulls_back_inconsistent_start = model_.form() == SimbodyModel::Form::kCartesian;
    p.reports_callback_failures = false;  // no model callback: Simbody evaluates its own model
    return p;
  }
  void set_observer(StageObserver*) override {}

 protected:
  RunSummary Integrate(double t0, ConstVectorRef state0, double t_end, double output_every,
                       const OutputFn& output) override;

 private:
  std::unique_ptr<SimTK::Integrator> MakeIntegrator() const;
  // state_ = dlm's (x, y) of `s` (realized to Velocity here when it is not yet).
  void ReadState(const SimTK::State& s);

  SimbodyOptions options_;
  SimbodyModel model_;
  int n_;
  Vector state_, P_, V_;
  std::unique_ptr<SteppedRhs> violations_;
};

std::unique_ptr<SimTK::Integrator> SimbodyStepper::MakeIntegrator() const {
  std::unique_ptr<SimTK::Integrator> integ;
  if (options_.integrator == "cpodes") {
    integ = std::make_unique<SimTK::CPodesIntegrator>(model_.system());
  } else {
    integ = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(model_.system());
  }
  integ->setAccuracy(options_.accuracy);
  integ->setConstraintTolerance(options_.constraint_tolerance > 0.0 ? options_.constraint_tolerance
                                                                    : options_.accuracy);
  return integ;
}

void SimbodyStepper::ReadState(const SimTK::State& s) {
  auto x = state_.head(n_);
  auto y = state_.tail(n_);
  if (s.getSystemStage() >= SimTK::Stage::Velocity) {
    model_.ToCartesian(s, x, y);
    return;
  }
  SimTK::State copy = s;
  model_.system().realize(copy, SimTK::Stage::Velocity);
  model_.ToCartesian(copy, x, y);
}

RunSummary SimbodyStepper::Integrate(double t0, ConstVectorRef state0, double t_end,
                                     double output_every, const OutputFn& output) {
  if (state0.size() != 2 * n_) {
    std::ostringstream os;
    os << "the start state has " << state0.size() << " components, the model expects " << 2 * n_
       << " (x then y)";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  if (!std::isfinite(t0) || !std::isfinite(t_end) || !(t_end > t0) || !(output_every >= 0.0)) {
    throw Error(ReturnCode::kIllInput,
                "expected finite t0 < t_end and output_every >= 0 (0: every step)");
  }
  const SimTK::State start = model_.StateFrom(t0, state0.head(n_), state0.tail(n_));
  std::unique_ptr<SimTK::Integrator> integ = MakeIntegrator();
  integ->setFinalTime(t_end);
  // Control back after every step, for the violations at step ends; the steps are unchanged.
  integ->setReturnEveryInternalStep(true);

  RunSummary summary;
  summary.t_final = t0;
  RunClock clock;
  long step = 0;
  double t_last = t0;  // the last step end
  // Violations of the state just read (at step ends and outputs), outside the clock.
  auto measure = [&](double t) {
    violations_->Violations(t, state_.data(), P_, V_);
    if (P_.size()) summary.max_abs_P = std::max(summary.max_abs_P, P_.cwiseAbs().maxCoeff());
    if (V_.size()) summary.max_abs_V = std::max(summary.max_abs_V, V_.cwiseAbs().maxCoeff());
  };
  auto output_time = [&](long k) {
    if (output_every == 0.0) return t_end;
    const double t = t0 + static_cast<double>(k) * output_every;
    return (t >= t_end - 1e-12 * std::max(1.0, std::abs(t_end))) ? t_end : t;
  };
  try {
    integ->initialize(start);
    clock.Excluding([&] {
      ReadState(integ->getState());
      measure(t0);
      if (output) output(step, t0, state_.data());
    });
    long next_k = 1;
    double t_report = output_time(next_k);
    clock.Start();
    for (;;) {
      const SimTK::Integrator::SuccessfulStepStatus status = integ->stepTo(t_report);
      if (status == SimTK::Integrator::EndOfSimulation) break;
      if (status != SimTK::Integrator::TimeHasAdvanced &&
          status != SimTK::Integrator::ReachedReportTime) {
        continue;  // StartOfContinuousInterval (no events, no scheduled times here)
      }
      const SimTK::State& s = integ->getState();
      const bool report = status == SimTK::Integrator::ReachedReportTime;
      bool done = false;
      clock.Excluding([&] {
        ReadState(s);
        if (!integ->isStateInterpolated()) {
          measure(s.getTime());
          t_last = s.getTime();
        }
        if (report || output_every == 0.0) {
          ++step;
          if (output) output(step, s.getTime(), state_.data());
        }
        if (report) {
          done = t_report >= t_end;
          t_report = output_time(++next_k);
        }
      });
      if (done) break;
    }
    summary.wall_seconds = clock.Seconds();
  } catch (const std::exception& e) {
    summary.status = ReturnCode::kIntegratorFailure;
    summary.message = std::string("Simbody: ") + e.what();
  }
  summary.t_final = t_last;
  summary.steps = integ->getNumStepsTaken();
  summary.rejected_steps = integ->getNumStepsAttempted() - integ->getNumStepsTaken();
  summary.rhs_evals = integ->getNumRealizations();
  std::ostringstream os;
  os << "Simbody " << integ->getMethodName() << ", accuracy " << integ->getAccuracyInUse()
     << ", constraint tolerance " << integ->getConstraintToleranceInUse() << ", "
     << (model_.form() == SimbodyModel::Form::kPin
             ? "pin-joint tree (no constraints)"
             : "particles and rods (" + std::to_string(integ->getNumQProjections()) +
                   " position and " + std::to_string(integ->getNumUProjections()) +
                   " velocity projections)");
  summary.linear_solver = os.str();
  return summary;
}

// PREFIX of the loaded libSimTKsimbody (PREFIX/lib/libSimTKsimbody.so.3.7), or "".
std::string SimbodyPrefix() {
  Dl_info dl{};
  if (dladdr(reinterpret_cast<void*>(&SimTK_version_simbody), &dl) == 0 || !dl.dli_fname) {
    return "";
  }
  std::string path = dl.dli_fname;
  for (int up = 0; up < 2; ++up) {
    const std::size_t slash = path.rfind('/');
    path = slash == std::string::npos ? std::string() : path.substr(0, slash);
  }
  return path;
}

}  // namespace

bool SimbodyOptions::IsValid(std::string* why) const {
  std::ostringstream os;
  const std::vector<std::string> solvers = SimbodySolverNames();
  const std::vector<std::string> integrators = SimbodyIntegratorNames();
  if (std::find(solvers.begin(), solvers.end(), solver) == solvers.end()) {
    os << "unknown Simbody solver '" << solver << "'; valid: simbody-cartesian, simbody-pin";
  } else if (std::find(integrators.begin(), integrators.end(), integrator) == integrators.end()) {
    os << "--simbody-integrator '" << integrator << "': expected merson or cpodes";
  } else if (integrator == "cpodes") {
    os << "--simbody-integrator cpodes is unavailable: libSimTKmath exports the N_V* functions "
          "of the old SUNDIALS it bundles for CPodes, and in one process with dlm's SUNDIALS "
          "they bind to dlm's, whose vectors differ (docs/notes/simbody.md)";
  } else if (!(accuracy > 0.0 && accuracy <= 1.0)) {
    os << "the Simbody accuracy (--rtol) must lie in (0, 1]; got " << accuracy;
  } else if (!(constraint_tolerance >= 0.0 && constraint_tolerance <= 1.0)) {
    os << "the Simbody constraint tolerance must lie in (0, 1] (0: the accuracy); got "
       << constraint_tolerance;
  } else {
    return true;
  }
  if (why) *why = os.str();
  return false;
}

std::vector<std::string> SimbodySolverNames() { return {"simbody-cartesian", "simbody-pin"}; }

std::vector<std::string> SimbodyIntegratorNames() { return {"merson", "cpodes"}; }

bool IsSimbodySolver(const std::string& solver) {
  return solver == "simbody-cartesian" || solver == "simbody-pin";
}

std::string SimbodyBuildInfo() {
  int major = 0, minor = 0, build = 0;
  SimTK_version_simbody(&major, &minor, &build);
  std::ostringstream os;
  os << "Simbody " << major << '.' << minor;
  const std::string prefix = SimbodyPrefix();
  std::ifstream marker(prefix + "/share/dlm/simbody-build.txt");
  std::string line, flags;
  bool optimised = false;
  while (std::getline(marker, line)) {
    if (line == "optimised=yes") optimised = true;
    if (line.rfind("cxx_flags_release=", 0) == 0) flags = line.substr(18);
  }
  if (optimised) {
    os << ", " << prefix << " (optimised build: " << flags << ")";
  } else {
    os << ", " << (prefix.empty() ? std::string("library path unknown") : prefix)
       << " (no optimisation marker: not the build of scripts/build_simbody.sh)";
  }
  return os.str();
}

std::unique_ptr<Stepper> MakeSimbodyStepper(const MechanicalSystem& system,
                                            const SimbodyOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  return std::make_unique<SimbodyStepper>(system, options);
}

}  // namespace dlm
