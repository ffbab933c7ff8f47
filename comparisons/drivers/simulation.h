// SPDX-License-Identifier: BSD-3-Clause
// One simulation of a benchmark problem through dlm's stepping layer, as `dlm run` and
// `dlm paper` perform it: the request (problem, formulation, method, step, times), the output
// record at each output time, and the standard CSV columns
//
//   mechanical:  t, x0 … x{n−1}, y0 … y{n−1}, P0 … P{m−1}, V0 … V{m+nv−1},
//                lambda0 … lambda{m+nv−1}, mu0 … mu{m−1}
//   first-order: t, x0 … x{n−1}, P0 … P{m−1}, lambda0 … lambda{m−1}
//
// with P = P(x,t) and V = [C y − d; A y − b] signed, λ, μ in docs/method.md's signs (evaluated at
// the output point with the compensation terms of the step that starts there).
#ifndef DLM_COMPARISONS_DRIVERS_SIMULATION_H_
#define DLM_COMPARISONS_DRIVERS_SIMULATION_H_

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <memory>

#include "baselines/baseline_stepper.h"
#include "baselines/simbody_stepper.h"
#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/multiplier_options.h"
#include "dlm/stepper.h"
#include "dlm/run_summary.h"
#include "problems/problem.h"

namespace dlm {

struct SimulationRequest {
  std::string solver = "dlm";        // dlm, or a baseline of SolverNames()
  std::string simbody_integrator = "merson";  // the Simbody solvers' integrator: merson|cpodes
  std::string problem = "pendulum";  // a name of Problems()
  ParameterValues parameters;        // overrides of the problem's defaults
  std::optional<Vector> x0;          // start positions; the problem's default when empty
  std::optional<Vector> y0;          // start velocities; likewise
  MultiplierOptions multipliers;     // formulation, gains and weightings
  FixedStepOptions stepping;         // method and fixed step size h (h = 0: error control)
  double rtol = 0.0;                 // > 0: adaptive steps (ERKStep, or method cvode-adams)
  double atol = 0.0;                 // absolute tolerance of the adaptive modes
  double t_end = 1.0;                // end time (fixed steps: a whole multiple of h); start 0
  double output_every = 0.0;         // output interval (fixed steps: a whole multiple of h);
                                     // 0: every step
  std::string baseline_linear_solver = "auto";  // the baselines' Newton solver: auto|dense|klu
  std::string ida_weights = "auto";  // the IDA baselines' error weights (IdaWeightsNames)
};

// The method name of dlm's CVODE Adams stepping (not an ERK table).
constexpr const char* kCvodeAdamsMethod = "cvode-adams";

// "dlm" and the baselines: ida-index3, ida-index2, ida-ggl, cvode-projection, and
// simbody-cartesian, simbody-pin when built with Simbody (simbody_stepper.h).
std::vector<std::string> SolverNames();

// What is known at one output time. y, V and mu are empty for first-order systems.
struct OutputRecord {
  using View = Eigen::Ref<const Vector>;
  double t;     // k · output interval, computed as a product
  View x;       // positions (first-order: the state)
  View y;       // velocities
  View P;       // P(x, t)
  View V;       // [C y − d; A y − b]
  View lambda;  // λ at (t, x, y)
  View mu;      // μ at (t, x, y)
};

using RecordFn = std::function<void(const OutputRecord&)>;

// The request's stepping parsed once: dlm's StepperOptions, or a baseline's options.
struct SteppingPlan {
  bool is_baseline = false;  // any solver but dlm
  bool is_simbody = false;   // a Simbody solver (then is_baseline too)
  StepperOptions dlm;        // when !is_baseline
  BaselineOptions baseline;  // when is_baseline and !is_simbody
  SimbodyOptions simbody;    // when is_simbody
};

// The request's --solver, --method, --step, --rtol/--atol, --t-end and --output-every as a
// SteppingPlan. Throws Error(kIllInput) naming the flags for a bad combination (fixed steps:
// --t-end and --output-every whole multiples of --step).
SteppingPlan ParseStepping(const SimulationRequest& request);

// The one place a stepper is set up for a plan: MakeStepper on `rhs` for dlm, BaselineStepper
// or MakeSimbodyStepper on the problem's model for a baseline (mechanical problems only; rhs is
// then unused).
std::unique_ptr<Stepper> SetUpStepper(const SteppingPlan& plan, const ProblemInstance& problem,
                                      SteppedRhs* rhs);

// Runs the request, calling `record` at t = 0, every output interval and t_end (or every step).
// The stepper is the one ParseStepping and SetUpStepper choose: fixed steps when stepping.h > 0;
// ERKStep with dlm's own step-size control when rtol > 0; CVODE Adams when stepping.method is
// kCvodeAdamsMethod (rtol > 0); a baseline when solver is not "dlm". dlm's output times are
// step ends, never interpolated. Throws Error(kIllInput) for a bad request; run failures are
// reported in the summary.
RunSummary Simulate(const SimulationRequest& request, const RecordFn& record);

// The standard CSV column names for a problem instance (see the top of this file).
std::vector<std::string> TrajectoryColumns(const ProblemInstance& problem);

// Runs the request and writes its CSV to `path` ("-": standard output). The file appears only
// when the run succeeds. `also`, when set, sees every record after it is written (progress).
RunSummary SimulateToCsv(const SimulationRequest& request, const std::string& path,
                         const RecordFn& also = nullptr);

}  // namespace dlm

#endif  // DLM_COMPARISONS_DRIVERS_SIMULATION_H_
