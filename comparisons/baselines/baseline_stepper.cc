// SPDX-License-Identifier: BSD-3-Clause
// The baselines through the stepper seam: construct, forward Run, nothing else.
#include "baselines/baseline_stepper.h"

#include <sstream>

#include "dlm/internal/run_clock.h"

namespace dlm {

std::vector<std::string> BaselineNames() {
  std::vector<std::string> names = IdaFormulationNames();
  names.emplace_back("cvode-projection");
  names.emplace_back("erk-projection");
  return names;
}

BaselineStepper::BaselineStepper(const MechanicalSystem& system, const BaselineOptions& options)
    : system_(system) {
  if (options.solver == "cvode-projection") {
    cvode_ = std::make_unique<CvodeProjection>(system, options.cvode);
  } else if (options.solver == "erk-projection") {
    erk_ = std::make_unique<ErkProjection>(system, options.erk);
  } else {
    IdaOptions ida = options.ida;
    if (!FromString(options.solver, &ida.formulation)) {
      std::ostringstream os;
      os << "unknown baseline '" << options.solver << "'; valid baselines:";
      for (const std::string& n : BaselineNames()) os << ' ' << n;
      throw Error(ReturnCode::kIllInput, os.str());
    }
    ida_ = std::make_unique<IdaBaseline>(system, ida);
  }
  const int n = system.nq();
  state_ = Vector::Zero(2 * n);
  lambda_ = Vector::Zero(system.nc() + system.nv());
  mu_ = Vector::Zero(system.nc());
}

BaselineStepper::~BaselineStepper() = default;

RunSummary BaselineStepper::Integrate(double t0, ConstVectorRef state0, double t_end,
                                      double output_every, const OutputFn& output) {
  const int n = system_.nq();
  if (state0.size() != 2 * n) {
    std::ostringstream os;
    os << "the start state has " << state0.size() << " components, the model expects " << 2 * n
       << " (x then y)";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  RunClock clock;
  long step = 0;
  auto report = [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda,
                    ConstVectorRef mu) {
    clock.Excluding([&] {
      state_ << x, y;
      lambda_ = lambda;
      if (mu.size() == mu_.size()) mu_ = mu;
      if (output) output(step, t, state_.data());
      ++step;
    });
  };
  clock.Start();
  auto report_lambda = [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef l) {
    report(t, x, y, l, Vector::Zero(0));
  };
  RunSummary summary =
      ida_     ? ida_->Run(t0, state0.head(n), state0.tail(n), t_end, output_every, report)
      : cvode_ ? cvode_->Run(t0, state0.head(n), state0.tail(n), t_end, output_every,
                             report_lambda)
               : erk_->Run(t0, state0.head(n), state0.tail(n), t_end, output_every,
                           report_lambda);
  // The baselines time their integration themselves (set-up and pattern probe excluded).
  if (!(summary.wall_seconds > 0.0)) summary.wall_seconds = clock.Seconds();
  return summary;
}

StepperPromises BaselineStepper::promises() const {
  StepperPromises p;
  p.pulls_back_inconsistent_start = cvode_ != nullptr || (erk_ && erk_->options().project);
  return p;
}

}  // namespace dlm
