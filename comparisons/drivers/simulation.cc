// Simulations of the benchmark problems with the standard output record.
#include "drivers/simulation.h"

#include <cmath>
#include <sstream>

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

RunSummary Simulate(const SimulationRequest& request, const RecordFn& record) {
  const ProblemSpec& spec = FindProblem(request.problem);
  const ProblemInstance problem = MakeProblem(spec, request.parameters);
  const Vector state = problem.StartState(request.x0 ? *request.x0 : problem.x0,
                                          request.y0 ? *request.y0 : problem.y0);
  std::string why;
  if (!request.stepping.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  const double h = request.stepping.h;
  const long num_steps = WholeMultiple(request.t_end, h, "--t-end");
  const double dt_out = request.output_every > 0.0 ? request.output_every : h;
  const long every = request.output_every > 0.0
                         ? WholeMultiple(request.output_every, h, "--output-every")
                         : 1;

  std::unique_ptr<SteppedRhs> rhs = problem.MakeRhs(request.multipliers);
  ErkFixedStepDriver driver(rhs.get(), request.stepping);
  const Sizes n = SizesOf(problem);
  Vector P(n.nP), V(n.nV);
  auto output = [&](long step, double t, const double* s) {
    rhs->Violations(t, s, P, V);
    rhs->EvaluateForOutput(t, s);
    const double t_row =
        step == num_steps ? request.t_end : static_cast<double>(step / every) * dt_out;
    record(OutputRecord{t_row, Eigen::Map<const Vector>(s, n.nx),
                        Eigen::Map<const Vector>(s + n.nx, n.ny), P, V, rhs->lambda(),
                        rhs->mu()});
  };
  try {
    return driver.Run(0.0, state, num_steps, every, output);
  } catch (const Error& e) {
    if (e.code() == ReturnCode::kIllInput) throw;
    RunSummary failed;
    failed.status = e.code();
    failed.message = e.what();
    return failed;
  }
}

RunSummary SimulateToCsv(const SimulationRequest& request, const std::string& path) {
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
  });
  if (summary.ok()) csv.Commit();
  return summary;
}

}  // namespace dlm
