// dlm run: one simulation of a benchmark problem, written as CSV or summarised on stdout.
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "dlm/butcher_tables.h"
#include "dlm/error.h"
#include "drivers/commands.h"
#include "drivers/csv_file.h"
#include "drivers/param_parse.h"
#include "drivers/simulation.h"
#include "problems/problem_registry.h"

namespace dlm {
namespace {

struct RunFlags {
  std::string solver = "dlm";
  std::vector<std::string> dlm_only_given;  // flags of --solver dlm that were given
  std::string problem = "pendulum";
  std::vector<std::string> params;
  std::vector<double> x0, y0;
  std::string formulation = "discrete";
  std::string x_weight = "inverse-mass";
  std::string y_weight = "inverse-mass";
  std::string z_weight = "inverse-mass";
  std::string linear_solver = "auto";
  std::optional<double> alpha, beta;
  bool stats = false;
  std::string stats_csv;
  std::string method = "merson";
  double step = 0.0;
  double rtol = 0.0;
  double atol = 0.0;
  double t_end = 0.0;
  double output_every = 0.0;
  std::string csv;
  bool list_problems = false;
};

void ListProblems() {
  for (const ProblemSpec& p : Problems()) {
    std::cout << p.name << "\n  " << p.description << "\n  parameters:";
    for (const ParameterSpec& s : p.parameters) {
      std::cout << "\n    " << s.name << " = " << s.default_value << "  (" << s.meaning << ")";
    }
    std::cout << "\n\n";
  }
}

void PrintSummary(const SimulationRequest& request, const RunSummary& summary,
                  const Vector& x, const Vector& y) {
  std::cout.precision(10);
  std::cout << request.problem << ", ";
  if (request.solver == "dlm") {
    std::cout << ToString(request.multipliers.formulation) << " multiplier, "
              << request.stepping.method;
  } else {
    std::cout << request.solver;
  }
  if (request.rtol > 0.0) {
    std::cout << ", rtol = " << request.rtol << ", atol = " << request.atol;
  } else {
    std::cout << ", h = " << request.stepping.h;
  }
  std::cout << ", t = 0 .. " << summary.t_final << "\n"
            << "  steps " << summary.steps << " (rejected " << summary.rejected_steps
            << "), RHS evaluations " << summary.rhs_evals << ", factorizations "
            << summary.factorizations << "\n"
            << "  final x = (" << x.transpose() << "), y = (" << y.transpose() << ")\n"
            << "  max |P| = " << summary.max_abs_P << ", max |V| = " << summary.max_abs_V
            << " (over all steps)\n";
}

// The run statistics, as the table of --stats and the row of --stats-csv.
std::vector<std::pair<std::string, std::string>> StatsFields(const RunSummary& s) {
  auto num = [](double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.17g", v);
    return std::string(buffer);
  };
  return {{"steps", std::to_string(s.steps)},
          {"rhs_evals", std::to_string(s.rhs_evals)},
          {"factorizations", std::to_string(s.factorizations)},
          {"rejected_steps", std::to_string(s.rejected_steps)},
          {"max_abs_P", num(s.max_abs_P)},
          {"max_abs_V", num(s.max_abs_V)},
          {"t_final", num(s.t_final)},
          {"status", ToString(s.status)},
          {"linear_solver", s.linear_solver.empty() ? "-" : s.linear_solver}};
}

void PrintStats(const RunSummary& summary) {
  std::cerr << "run statistics\n";
  for (const auto& [name, value] : StatsFields(summary)) {
    std::fprintf(stderr, "  %-16s %s\n", name.c_str(), value.c_str());
  }
}

void WriteStatsCsv(const RunSummary& summary, const std::string& path) {
  std::string header, row;
  for (const auto& [name, value] : StatsFields(summary)) {
    header += (header.empty() ? "" : ",") + name;
    // CSV quoting for the free-text fields (the linear solver's reason may hold commas).
    const bool quote = value.find_first_of(",\"") != std::string::npos;
    std::string cell = value;
    if (quote) {
      cell.clear();
      for (char ch : value) cell += ch == '"' ? std::string("\"\"") : std::string(1, ch);
      cell = "\"" + cell + "\"";
    }
    row += (row.empty() ? "" : ",") + cell;
  }
  CsvFile csv(path);
  csv.WriteLine(header);
  csv.WriteLine(row);
  csv.Commit();
}

int Run(const RunFlags& flags) {
  if (flags.list_problems) {
    ListProblems();
    return kExitOk;
  }
  SimulationRequest request;
  request.solver = flags.solver;
  if (flags.solver != "dlm" && !flags.dlm_only_given.empty()) {
    std::string given;
    for (const std::string& f : flags.dlm_only_given) given += (given.empty() ? "" : ", ") + f;
    throw Error(ReturnCode::kIllInput,
                given + ": belong(s) to --solver dlm; the baseline '" + flags.solver +
                    "' takes --rtol and --atol (and the problem, start and output flags)");
  }
  request.problem = flags.problem;
  FindProblem(request.problem);  // an unknown name fails here, listing the valid ones
  for (const std::string& p : flags.params) request.parameters.insert(ParseParam(p));
  if (!flags.x0.empty()) request.x0 = Eigen::Map<const Vector>(flags.x0.data(), flags.x0.size());
  if (!flags.y0.empty()) request.y0 = Eigen::Map<const Vector>(flags.y0.data(), flags.y0.size());
  MultiplierOptions& m = request.multipliers;
  FromString(flags.formulation, &m.formulation);
  FromString(flags.x_weight, &m.x_weight);
  FromString(flags.y_weight, &m.y_weight);
  FromString(flags.z_weight, &m.z_weight);
  FromString(flags.linear_solver, &m.linear_solver.kind);
  for (const auto& [flag, weight] : {std::pair<const char*, Weighting>{"--x-weight", m.x_weight},
                                     {"--y-weight", m.y_weight},
                                     {"--z-weight", m.z_weight}}) {
    if (weight == Weighting::kUser) {
      throw Error(ReturnCode::kIllInput, std::string(flag) +
                                             " user: a user-supplied weighting matrix is set "
                                             "through the C++ API (MultiplierOptions); on the "
                                             "command line choose identity or inverse-mass");
    }
  }
  if (m.formulation == Formulation::kBaumgarte) {
    if (!flags.alpha || !flags.beta) {
      throw Error(ReturnCode::kIllInput,
                  "--formulation baumgarte needs both gains: --alpha A --beta B (>= 0), for "
                  "P'' + 2 A P' + B^2 P = 0");
    }
    m.alpha = *flags.alpha;
    m.beta = *flags.beta;
    std::string why;
    if (!m.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  } else if (flags.alpha || flags.beta) {
    throw Error(ReturnCode::kIllInput,
                "--alpha and --beta are the gains of --formulation baumgarte; the formulation "
                "is '" + flags.formulation + "'");
  }
  request.stepping.method = flags.method;
  if (flags.step < 0.0) throw Error(ReturnCode::kIllInput, "--step H must be positive");
  if (!(flags.t_end > 0.0)) {
    throw Error(ReturnCode::kIllInput, "--t-end T is required: a positive end time");
  }
  request.stepping.h = flags.step;
  request.rtol = flags.rtol;
  request.atol = flags.atol;
  request.t_end = flags.t_end;
  request.output_every = flags.output_every;

  RunSummary summary;
  if (!flags.csv.empty()) {
    summary = SimulateToCsv(request, flags.csv);
  } else {
    Vector x, y;
    summary = Simulate(request, [&](const OutputRecord& r) {
      x = r.x;
      y = r.y;
    });
    if (summary.ok()) PrintSummary(request, summary, x, y);
  }
  if (flags.stats) PrintStats(summary);
  if (!flags.stats_csv.empty()) WriteStatsCsv(summary, flags.stats_csv);
  if (!summary.ok()) {
    std::cerr << "dlm run: the run failed (" << ToString(summary.status)
              << "): " << summary.message << "\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace

CommandFn AddRunCommand(CLI::App& app) {
  auto flags = std::make_shared<RunFlags>();
  CLI::App* cmd = app.add_subcommand(
      "run", "Integrate one problem with fixed steps and write its trajectory as CSV");
  std::vector<std::string> methods = MethodNames();
  methods.push_back(kCvodeAdamsMethod);
  std::vector<std::string> problem_names;
  for (const ProblemSpec& p : Problems()) problem_names.push_back(p.name);
  cmd->add_option("--problem", flags->problem, "Problem to integrate (see --list-problems)")
      ->check(CLI::IsMember(problem_names))
      ->capture_default_str();
  cmd->add_option("--param", flags->params, "Problem parameter NAME=VALUE (repeatable)");
  cmd->add_option("--x0", flags->x0, "Start positions v,v,... (default: the problem's)")
      ->delimiter(',');
  cmd->add_option("--y0", flags->y0, "Start velocities v,v,... (default: the problem's)")
      ->delimiter(',');
  cmd->add_option("--formulation", flags->formulation,
                  "Multiplier: discrete (the method), classical (formulation A) or baumgarte "
                  "(classical with P'' + 2 alpha P' + beta^2 P = 0)")
      ->check(CLI::IsMember(FormulationNames()))
      ->capture_default_str();
  cmd->add_option("--x-weight", flags->x_weight, "Weighting X of the position multiplier mu")
      ->check(CLI::IsMember(WeightingNames()))
      ->capture_default_str();
  cmd->add_option("--y-weight", flags->y_weight, "Weighting Y of the velocity multiplier lambda")
      ->check(CLI::IsMember(WeightingNames()))
      ->capture_default_str();
  cmd->add_option("--z-weight", flags->z_weight,
                  "Weighting Z of a first-order system (inverse-mass means G^-1)")
      ->check(CLI::IsMember(WeightingNames()))
      ->capture_default_str();
  cmd->add_option("--linear-solver", flags->linear_solver,
                  "Back end for C Z Cᵀ of models that declare their sparsity (dense, klu, "
                  "cholesky, banded, auto); --stats says which one auto picked and why")
      ->check(CLI::IsMember(LinearSolverNames()))
      ->capture_default_str();
  cmd->add_option("--alpha", flags->alpha, "Baumgarte damping A >= 0 (--formulation baumgarte)");
  cmd->add_option("--beta", flags->beta, "Baumgarte stiffness B >= 0 (--formulation baumgarte)");
  cmd->add_flag("--stats", flags->stats,
                "Print run statistics (steps, RHS evaluations, factorizations, rejected steps, "
                "largest violations) as a table on stderr");
  cmd->add_option("--stats-csv", flags->stats_csv,
                  "Write the run statistics as CSV (header and one row) to FILE");
  cmd->add_option("--method", flags->method,
                  "Explicit Runge-Kutta method: euler, heun, rk4, merson or an ARKODE ERK "
                  "table name such as ARKODE_DORMAND_PRINCE_7_4_5, or cvode-adams (CVODE's "
                  "Adams method, with --rtol/--atol)")
      ->check(CLI::IsMember(methods))
      ->capture_default_str();
  cmd->add_option("--step", flags->step, "Fixed step size H (> 0)");
  cmd->add_option("--rtol", flags->rtol,
                  "Relative tolerance R: adaptive steps with error control (instead of --step)");
  cmd->add_option("--atol", flags->atol, "Absolute tolerance A of the adaptive steps");
  cmd->add_option("--t-end", flags->t_end, "End time T, a whole multiple of --step");
  cmd->add_option("--output-every", flags->output_every,
                  "Output interval DT, a whole multiple of --step (default: every step)");
  cmd->add_option("--csv", flags->csv,
                  "Write the trajectory CSV to FILE ('-' for stdout) instead of a summary");
  cmd->add_flag("--list-problems", flags->list_problems,
                "List the problems with their parameters and exit");
  cmd->add_option("--solver", flags->solver,
                  "dlm (the discrete multiplier, default) or a baseline: ida-index3, ida-index2, "
                  "ida-ggl, cvode-projection (these take --rtol/--atol)")
      ->check(CLI::IsMember(SolverNames()))
      ->capture_default_str();
  return [flags, cmd] {
    for (const char* name : {"--formulation", "--method", "--step", "--x-weight", "--y-weight",
                             "--z-weight", "--alpha", "--beta", "--linear-solver"}) {
      if (cmd->count(name) > 0) flags->dlm_only_given.emplace_back(name);
    }
    return Run(*flags);
  };
}

}  // namespace dlm
