// SPDX-License-Identifier: BSD-3-Clause
// Simulations of the benchmark problems with the standard output record.
#include "drivers/simulation.h"

#include <cmath>
#include <sstream>

#include <algorithm>

#include "apps/cli/csv_file.h"
#include "baselines/baseline_stepper.h"
#include "baselines/baseline_setup.h"
#include "problems/problem_registry.h"

namespace dlm {

namespace {

struct Sizes {
  int nx, ny, nP, nV, nlambda, nmu;
};

Sizes SizesOf(const ProblemInstance& problem) {
  if (problem.is_mechanical()) {
    const MechanicalSystem& s = *problem.mechanical;
    return {s.nq(), s.nq(), s.nc(), s.nc() + s.nv(), s.nc() + s.nv(), s.nc()};
  }
  const FirstOrderSystem& s = *problem.first_order;
  return {s.nx(), 0, s.nc(), 0, s.nc(), 0};
}

}  // namespace

std::vector<std::string> TrajectoryColumns(const ProblemInstance& problem) {
  const Sizes n = SizesOf(problem);
  std::vector<std::string> columns = {"t"};
  auto add = [&](const char* prefix, int count) {
    for (int i = 0; i < count; ++i) columns.push_back(prefix + std::to_string(i));
  };
  add("x", n.nx);
  add("y", n.ny);
  add("P", n.nP);
  add("V", n.nV);
  add("lambda", n.nlambda);
  add("mu", n.nmu);
  return columns;
}

std::vector<std::string> SolverNames() {
  std::vector<std::string> names = {"dlm"};
  for (const std::string& n : BaselineNames()) names.push_back(n);
  for (const std::string& n : SimbodySolverNames()) names.push_back(n);
  return names;
}

namespace {

void RequireTolerances(const SimulationRequest& r, const std::string& what) {
  if (!(r.rtol > 0.0) || !(r.atol > 0.0)) {
    throw Error(ReturnCode::kIllInput, what + " needs --rtol R and --atol A, both > 0");
  }
}

}  // namespace

SteppingPlan ParseStepping(const SimulationRequest& r) {
  SteppingPlan plan;
  if (IsSimbodySolver(r.solver)) {
    // Simbody has one accuracy, relative to its unit scales (docs/notes/simbody.md): no atol.
    if (!(r.rtol > 0.0)) {
      throw Error(ReturnCode::kIllInput, "--solver " + r.solver + " needs --rtol R > 0");
    }
    if (r.atol != 0.0) {
      throw Error(ReturnCode::kIllInput,
                  "--solver " + r.solver +
                      " takes --rtol only: Simbody's accuracy has no absolute tolerance");
    }
    plan.is_baseline = plan.is_simbody = true;
    plan.simbody.solver = r.solver;
    plan.simbody.integrator = r.simbody_integrator;
    plan.simbody.accuracy = r.rtol;
    std::string why;
    if (!plan.simbody.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
    return plan;
  }
  if (r.solver != "dlm") {
    const std::vector<std::string> baselines = BaselineNames();
    if (std::find(baselines.begin(), baselines.end(), r.solver) == baselines.end()) {
      std::ostringstream os;
      os << "unknown --solver '" << r.solver << "'; valid solvers:";
      for (const std::string& n : SolverNames()) os << ' ' << n;
      throw Error(ReturnCode::kIllInput, os.str());
    }
    plan.is_baseline = true;
    plan.baseline.solver = r.solver;
    if (r.solver == "erk-projection") {  // an ERK table with fixed steps or ERKStep's control
      ErkProjectionOptions& e = plan.baseline.erk;
      e.method = r.stepping.method;
      e.h = r.stepping.h;
      e.linear_solver = r.multipliers.linear_solver;
      if ((r.stepping.h > 0.0) == (r.rtol > 0.0)) {
        throw Error(ReturnCode::kIllInput,
                    "--solver erk-projection takes either --step H (fixed steps) or --rtol R "
                    "--atol A (ERKStep's own step control)");
      }
      if (r.rtol > 0.0) {
        RequireTolerances(r, "--solver erk-projection --rtol");
        e.rtol = r.rtol;
        e.atol = r.atol;
      }
      std::string why;
      if (!e.IsValid(&why)) throw Error(ReturnCode::kIllInput, "--solver erk-projection: " + why);
      return plan;
    }
    RequireTolerances(r, "--solver " + r.solver);
    plan.baseline.ida.rtol = r.rtol;
    plan.baseline.ida.atol = r.atol;
    plan.baseline.cvode.rtol = r.rtol;
    plan.baseline.cvode.atol = r.atol;
    plan.baseline.cvode.atol_velocity = r.atol;
    return plan;
  }
  StepperOptions& o = plan.dlm;
  o.method = r.stepping.method;
  o.h = r.stepping.h;
  o.growth = r.stepping.growth;
  o.rtol = r.rtol;
  o.atol = r.atol;
  const bool cvode = r.stepping.method == kCvodeAdamsMethod;
  if (r.stepping.h > 0.0 && r.rtol > 0.0) {
    throw Error(ReturnCode::kIllInput,
                "--step and --rtol/--atol exclude each other: --step H for fixed steps, "
                "--rtol R --atol A for error control");
  }
  if (cvode || r.rtol > 0.0) {
    RequireTolerances(r, cvode ? "--method cvode-adams" : "--rtol");
    o.kind = cvode ? StepperKind::kCvodeAdams : StepperKind::kErkAdaptive;
  } else if (r.stepping.h > 0.0) {
    o.kind = StepperKind::kErkFixed;
  } else {
    throw Error(ReturnCode::kIllInput,
                "either --step H (fixed steps) or --rtol R --atol A (error control) is required");
  }
  std::string why;
  if (!o.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  if (!(r.t_end > 0.0) || !std::isfinite(r.t_end)) {
    throw Error(ReturnCode::kIllInput, "--t-end must be a positive finite time");
  }
  if (r.output_every < 0.0) {
    throw Error(ReturnCode::kIllInput, "--output-every must be positive");
  }
  if (o.kind == StepperKind::kErkFixed) {  // the driver checks too; here with the flags' names
    WholeMultiple(r.t_end, o.h, "--t-end", "--step");
    if (r.output_every > 0.0) WholeMultiple(r.output_every, o.h, "--output-every", "--step");
  }
  return plan;
}

namespace {

// The expert settings of the baseline (baseline_setup.h: tolerances scaled at the start, the
// generated Jacobian, the Newton solver chosen from the model or by --baseline-linear-solver).
void ApplyExpertSettings(const SimulationRequest& request, const MechanicalSystem& system,
                         const Vector& x0, const Vector& y0, BaselineOptions* options) {
  if (options->solver == "erk-projection") return;  // set from the flags (ParseStepping)
  BaselineLinearSolver linear_solver = BaselineLinearSolver::kAuto;
  if (!FromString(request.baseline_linear_solver, &linear_solver)) {
    throw Error(ReturnCode::kIllInput, "--baseline-linear-solver '" +
                                           request.baseline_linear_solver +
                                           "': expected auto, dense or klu");
  }
  const BaselineTolerances tolerances =
      StartScaledTolerances(system, request.rtol, request.atol, 0.0, x0, y0);
  if (options->solver == "cvode-projection") {
    options->cvode = ExpertCvodeProjectionOptions(system, tolerances, CvodeIteration::kNewton);
    return;
  }
  IdaFormulation formulation = IdaFormulation::kGgl;
  IdaWeights weights = IdaWeights::kDefault;
  if (request.ida_weights != "auto" && !FromString(request.ida_weights, &weights)) {
    throw Error(ReturnCode::kIllInput,
                "--ida-weights '" + request.ida_weights + "': expected auto, default, "
                "scaled-algebraic, loose-algebraic or h-scaled");
  }
  if (FromString(options->solver, &formulation)) {
    if (request.ida_weights == "auto") weights = DefaultIdaWeights(formulation);
    options->ida = ExpertIdaOptions(system, formulation, tolerances, linear_solver, weights);
  }
}

// --stats' linear-solver line of an IDA baseline: the Newton matrix and its Jacobian.
std::string IdaLinearSolverDescription(const BaselineOptions& options, const IdaBaseline& ida) {
  const std::string& kind = options.ida.linear_solver;
  return kind + " (IDA Newton matrix " + std::to_string(ida.state_size()) + "^2, " +
         (kind == "klu" ? "declared sparsity or --baseline-linear-solver klu"
                        : "no declared sparsity") +
         ", generated Jacobian with " + std::to_string(ida.stats().jacobian_groups) +
         " column groups)";
}

}  // namespace

std::unique_ptr<Stepper> SetUpStepper(const SteppingPlan& plan, const ProblemInstance& problem,
                                      SteppedRhs* rhs) {
  if (!plan.is_baseline) return MakeStepper(rhs, plan.dlm);
  const std::string& solver = plan.is_simbody ? plan.simbody.solver : plan.baseline.solver;
  if (!problem.is_mechanical()) {
    throw Error(ReturnCode::kIllInput,
                "--solver " + solver + ": the baselines take mechanical problems only");
  }
  if (plan.is_simbody) return MakeSimbodyStepper(*problem.mechanical, plan.simbody);
  return std::make_unique<BaselineStepper>(*problem.mechanical, plan.baseline);
}

RunSummary Simulate(const SimulationRequest& request, const RecordFn& record) {
  const ProblemSpec& spec = FindProblem(request.problem);
  const ProblemInstance problem = MakeProblem(spec, request.parameters);
  const Vector state = problem.StartState(request.x0 ? *request.x0 : problem.x0,
                                          request.y0 ? *request.y0 : problem.y0);
  SteppingPlan plan = ParseStepping(request);
  if (plan.is_baseline && !plan.is_simbody && problem.is_mechanical()) {
    ApplyExpertSettings(request, *problem.mechanical, state.head(problem.x0.size()),
                        state.tail(problem.y0.size()), &plan.baseline);
  }
  // dlm's RHS; for a baseline the classical one, which gives the violations at the outputs
  // (and, for the Simbody solvers, which report no multipliers, λ at the output state).
  MultiplierOptions classical;
  classical.formulation = Formulation::kClassical;
  std::unique_ptr<SteppedRhs> rhs =
      problem.MakeRhs(plan.is_baseline ? classical : request.multipliers);
  std::unique_ptr<Stepper> stepper = SetUpStepper(plan, problem, rhs.get());
  const auto* baseline = dynamic_cast<const BaselineStepper*>(stepper.get());

  const Sizes n = SizesOf(problem);
  Vector P(n.nP), V(n.nV);
  const bool fixed = !plan.is_baseline && plan.dlm.kind == StepperKind::kErkFixed;
  const long last_step = fixed ? WholeMultiple(request.t_end, plan.dlm.h, "--t-end", "--step") : -1;
  // The t column: k · output interval as a product, t_end exactly at the end, the step's own
  // time (fixed steps: step · h) when every step is output.
  auto row_time = [&](long step, double t) {
    if (step == last_step || std::abs(t - request.t_end) <= 1e-12 * request.t_end) {
      return request.t_end;
    }
    if (request.output_every > 0.0) {
      return std::round(t / request.output_every) * request.output_every;
    }
    return fixed ? static_cast<double>(step) * plan.dlm.h : t;
  };
  auto output = [&](long step, double t, const double* s) {
    rhs->Violations(t, s, P, V);
    if (!baseline) rhs->EvaluateForOutput(t, s);
    record(OutputRecord{row_time(step, t), Eigen::Map<const Vector>(s, n.nx),
                        Eigen::Map<const Vector>(s + n.nx, n.ny), P, V,
                        baseline ? baseline->last_lambda() : rhs->lambda(),
                        baseline ? baseline->last_mu() : rhs->mu()});
  };
  try {
    RunSummary summary = stepper->Run(0.0, state, request.t_end, request.output_every, output);
    if (!plan.is_baseline) {
      summary.linear_solver = rhs->LinearSolverDescription();
    } else if (baseline != nullptr && baseline->ida() != nullptr) {
      summary.linear_solver = IdaLinearSolverDescription(plan.baseline, *baseline->ida());
    }
    return summary;
  } catch (const Error& e) {
    if (e.code() == ReturnCode::kIllInput) throw;
    RunSummary failed;
    failed.status = e.code();
    failed.message = e.what();
    return failed;
  }
}

RunSummary SimulateToCsv(const SimulationRequest& request, const std::string& path,
                         const RecordFn& also) {
  const ProblemInstance probe = MakeProblem(FindProblem(request.problem), request.parameters);
  const std::vector<std::string> columns = TrajectoryColumns(probe);
  CsvFile csv(path);
  csv.WriteHeader(columns);
  std::vector<double> row(columns.size());
  RunSummary summary = Simulate(request, [&](const OutputRecord& r) {
    double* p = row.data();
    *p++ = r.t;
    for (const OutputRecord::View* v : {&r.x, &r.y, &r.P, &r.V, &r.lambda, &r.mu}) {
      for (int i = 0; i < v->size(); ++i) *p++ = (*v)[i];
    }
    csv.WriteRow(row);
    if (also) also(r);
  });
  if (summary.ok()) csv.Commit();
  return summary;
}

}  // namespace dlm
