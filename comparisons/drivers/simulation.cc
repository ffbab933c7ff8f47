// Simulations of the benchmark problems with the standard output record.
#include "drivers/simulation.h"

#include <cmath>
#include <sstream>

#include "baselines/baseline_setup.h"
#include "baselines/cvode_projection.h"
#include "baselines/ida_baseline.h"
#include "dlm/cvode_adams_driver.h"
#include "dlm/erk_adaptive_driver.h"
#include "drivers/csv_file.h"
#include "problems/problem_registry.h"

namespace dlm {

long WholeMultiple(double value, double h, const char* flag) {
  const double ratio = value / h;
  const double rounded = std::round(ratio);
  if (!std::isfinite(ratio) || rounded < 1.0 ||
      std::abs(ratio - rounded) > 1e-9 * std::max(1.0, rounded)) {
    std::ostringstream os;
    os.precision(17);
    os << flag << " " << value << " is not a positive whole multiple of --step " << h
       << " (ratio " << ratio << "); choose " << flag << " = k * step for an integer k >= 1";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  return static_cast<long>(rounded);
}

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

namespace {

// The stepping mode of a request, checked: exactly one of a fixed step or tolerances.
enum class Stepping { kFixed, kAdaptive, kCvodeAdams };

Stepping CheckStepping(const SimulationRequest& r) {
  const bool cvode = r.stepping.method == kCvodeAdamsMethod;
  if (r.stepping.h > 0.0 && r.rtol > 0.0) {
    throw Error(ReturnCode::kIllInput,
                "--step and --rtol/--atol exclude each other: --step H for fixed steps, "
                "--rtol R --atol A for error control");
  }
  if (cvode || r.rtol > 0.0) {
    if (!(r.rtol > 0.0) || !(r.atol > 0.0)) {
      throw Error(ReturnCode::kIllInput, std::string(cvode ? "--method cvode-adams" : "--rtol") +
                                             " needs --rtol R and --atol A, both > 0");
    }
    if (cvode) return Stepping::kCvodeAdams;
    AdaptiveStepOptions o;
    o.method = r.stepping.method;
    o.rtol = r.rtol;
    o.atol = r.atol;
    std::string why;
    if (!o.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
    return Stepping::kAdaptive;
  }
  if (!(r.stepping.h > 0.0)) {
    throw Error(ReturnCode::kIllInput,
                "either --step H (fixed steps) or --rtol R --atol A (error control) is required");
  }
  std::string why;
  if (!r.stepping.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  return Stepping::kFixed;
}

}  // namespace

std::vector<std::string> SolverNames() {
  return {"dlm", "ida-index3", "ida-index2", "ida-ggl", "cvode-projection"};
}

namespace {

// A baseline run (IDA or CVODE with projection) of a mechanical problem, with the same output
// record as dlm's (P and V from the model, multipliers in docs/method.md's signs).
RunSummary SimulateBaseline(const SimulationRequest& request, const ProblemInstance& problem,
                            const RecordFn& record) {
  if (!problem.is_mechanical()) {
    throw Error(ReturnCode::kIllInput, "--solver " + request.solver +
                                           ": the baselines take mechanical problems only");
  }
  if (!(request.rtol > 0.0) || !(request.atol > 0.0)) {
    throw Error(ReturnCode::kIllInput,
                "--solver " + request.solver + " needs --rtol R and --atol A, both > 0");
  }
  const Vector x0 = request.x0 ? *request.x0 : problem.x0;
  const Vector y0 = request.y0 ? *request.y0 : problem.y0;
  problem.StartState(x0, y0);  // checks sizes and finiteness
  const MechanicalSystem& system = *problem.mechanical;
  MultiplierOptions classical;
  classical.formulation = Formulation::kClassical;
  std::unique_ptr<SteppedRhs> residuals = problem.MakeRhs(classical);
  Vector P(residuals->num_position_residuals()), V(residuals->num_velocity_residuals());
  Vector state(2 * system.nq());
  const Vector no_mu = Vector::Zero(system.nc());
  auto output = [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda,
                    ConstVectorRef mu) {
    state << x, y;
    residuals->Violations(t, state.data(), P, V);
    const double t_row =
        std::abs(t - request.t_end) <= 1e-12 * request.t_end ? request.t_end
        : request.output_every > 0.0 ? std::round(t / request.output_every) * request.output_every
                                     : t;
    record(OutputRecord{t_row, x, y, P, V, lambda, mu});
  };
  BaselineLinearSolver linear_solver = BaselineLinearSolver::kAuto;
  if (!FromString(request.baseline_linear_solver, &linear_solver)) {
    throw Error(ReturnCode::kIllInput, "--baseline-linear-solver '" +
                                           request.baseline_linear_solver +
                                           "': expected auto, dense or klu");
  }
  const BaselineTolerances tolerances =
      StartScaledTolerances(system, request.rtol, request.atol, 0.0, x0, y0);
  if (request.solver == "cvode-projection") {
    CvodeProjection solver(system,
                           ExpertCvodeProjectionOptions(system, tolerances, CvodeIteration::kNewton));
    return solver.Run(0.0, x0, y0, request.t_end, request.output_every,
                      [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda) {
                        output(t, x, y, lambda, no_mu);
                      });
  }
  IdaFormulation formulation = IdaFormulation::kGgl;
  if (!FromString(request.solver, &formulation)) {
    std::ostringstream os;
    os << "unknown --solver '" << request.solver << "'; valid solvers:";
    for (const std::string& n : SolverNames()) os << ' ' << n;
    throw Error(ReturnCode::kIllInput, os.str());
  }
  const IdaOptions o = ExpertIdaOptions(system, formulation, tolerances, linear_solver);
  IdaBaseline solver(system, o);
  RunSummary summary = solver.Run(0.0, x0, y0, request.t_end, request.output_every, output);
  summary.linear_solver =
      o.linear_solver + " (IDA Newton matrix " + std::to_string(solver.state_size()) + "^2, " +
      (o.linear_solver == "klu" ? "declared sparsity or --baseline-linear-solver klu"
                                : "no declared sparsity") +
      ", generated Jacobian with " + std::to_string(solver.stats().jacobian_groups) +
      " column groups)";
  return summary;
}

}  // namespace

RunSummary Simulate(const SimulationRequest& request, const RecordFn& record) {
  const ProblemSpec& spec = FindProblem(request.problem);
  if (request.solver != "dlm") {
    const ProblemInstance problem = MakeProblem(spec, request.parameters);
    return SimulateBaseline(request, problem, record);
  }
  const ProblemInstance problem = MakeProblem(spec, request.parameters);
  const Vector state = problem.StartState(request.x0 ? *request.x0 : problem.x0,
                                          request.y0 ? *request.y0 : problem.y0);
  const Stepping stepping = CheckStepping(request);
  if (!(request.t_end > 0.0) || !std::isfinite(request.t_end)) {
    throw Error(ReturnCode::kIllInput, "--t-end must be a positive finite time");
  }
  if (request.output_every < 0.0) {
    throw Error(ReturnCode::kIllInput, "--output-every must be positive");
  }
  const double h = request.stepping.h;
  long num_steps = 0, every = 1;
  if (stepping == Stepping::kFixed) {
    num_steps = WholeMultiple(request.t_end, h, "--t-end");
    if (request.output_every > 0.0) {
      every = WholeMultiple(request.output_every, h, "--output-every");
    }
  }

  std::unique_ptr<SteppedRhs> rhs = problem.MakeRhs(request.multipliers);
  const Sizes n = SizesOf(problem);
  Vector P(n.nP), V(n.nV);
  // The t column: k · output interval as a product (fixed steps: k steps of h), t_end exactly
  // at the end, the step's own time when every step is output.
  auto row_time = [&](long step, double t) {
    if (stepping == Stepping::kFixed) {
      if (step == num_steps) return request.t_end;
      return request.output_every > 0.0 ? static_cast<double>(step / every) * request.output_every
                                        : static_cast<double>(step) * h;
    }
    if (std::abs(t - request.t_end) <= 1e-12 * request.t_end) return request.t_end;
    if (request.output_every > 0.0) return std::round(t / request.output_every) * request.output_every;
    return t;
  };
  auto output = [&](long step, double t, const double* s) {
    rhs->Violations(t, s, P, V);
    rhs->EvaluateForOutput(t, s);
    record(OutputRecord{row_time(step, t), Eigen::Map<const Vector>(s, n.nx),
                        Eigen::Map<const Vector>(s + n.nx, n.ny), P, V, rhs->lambda(),
                        rhs->mu()});
  };
  auto with_solver = [&](RunSummary summary) {
    summary.linear_solver = rhs->LinearSolverDescription();
    return summary;
  };
  try {
    switch (stepping) {
      case Stepping::kFixed: {
        ErkFixedStepDriver driver(rhs.get(), request.stepping);
        return with_solver(driver.Run(0.0, state, num_steps, every, output));
      }
      case Stepping::kAdaptive: {
        AdaptiveStepOptions o;
        o.method = request.stepping.method;
        o.rtol = request.rtol;
        o.atol = request.atol;
        ErkAdaptiveDriver driver(rhs.get(), o);
        return with_solver(driver.Run(0.0, state, request.t_end, request.output_every, output));
      }
      case Stepping::kCvodeAdams: {
        CvodeAdamsOptions o;
        o.rtol = request.rtol;
        o.atol = request.atol;
        CvodeAdamsDriver driver(rhs.get(), o);
        return with_solver(driver.Run(0.0, state, request.t_end, request.output_every, output));
      }
    }
  } catch (const Error& e) {
    if (e.code() == ReturnCode::kIllInput) throw;
    RunSummary failed;
    failed.status = e.code();
    failed.message = e.what();
    return failed;
  }
  return RunSummary();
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
