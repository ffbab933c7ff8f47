// SPDX-License-Identifier: BSD-3-Clause
// dlm run: one simulation of a benchmark problem, written as CSV or summarised on stdout.
#include <unistd.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include "apps/cli/csv_file.h"
#include "apps/cli/progress.h"
#include "apps/dlm/commands.h"
#include "apps/dlm/simulation_flags.h"
#include "dlm/error.h"
#include "drivers/simulation.h"
#include "problems/problem_registry.h"

namespace dlm {
namespace {

struct RunFlags {
  SimulationFlags simulation;  // problem, start, solver, method, step, t_end (shared)
  bool stats = false;
  std::string stats_csv;
  double output_every = 0.0;
  std::string csv;
  bool list_problems = false;
  bool quiet = false;  // no progress line on a terminal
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

// The components of v for a terminal: all of them up to kShownInFull, otherwise the first and
// the last kShownAtEachEnd with how many there are ("1 2 3 … 8 9 10 (10000 components)").
constexpr Eigen::Index kShownInFull = 12;
constexpr Eigen::Index kShownAtEachEnd = 4;

std::string Components(const Vector& v) {
  std::ostringstream os;
  os.precision(10);
  if (v.size() <= kShownInFull) {
    os << v.transpose();
    return os.str();
  }
  os << v.head(kShownAtEachEnd).transpose() << " … " << v.tail(kShownAtEachEnd).transpose()
     << " (" << v.size() << " components; --csv FILE writes them all)";
  return os.str();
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
            << "  final x = (" << Components(x) << "), y = (" << Components(y) << ")\n"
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
          {"linear_solver", s.linear_solver.empty() ? "-" : s.linear_solver},
          {"min_rank", std::to_string(s.min_rank)},  // −1: C Z Cᵀ had full rank throughout
          {"min_rank_t", s.min_rank < 0 ? std::string("nan") : num(s.min_rank_t)},
          {"wall_seconds", num(s.wall_seconds)}};  // last column (see --help)
}

void PrintStats(const RunSummary& summary) {
  std::cerr << "run statistics\n";
  for (const auto& [name, value] : StatsFields(summary)) {
    if (name == "wall_seconds") {
      std::fprintf(stderr, "  wall seconds: %s\n", value.c_str());
    } else {
      std::fprintf(stderr, "  %-16s %s\n", name.c_str(), value.c_str());
    }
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

int Run(const RunFlags& flags, const CLI::App& cmd) {
  if (flags.list_problems) {
    ListProblems();
    return kExitOk;
  }
  SimulationRequest request = BuildSimulationRequest(flags.simulation, cmd);
  request.output_every = flags.output_every;

  RunSummary summary;
  // Progress in simulated time; not when the CSV itself goes to the terminal.
  ProgressReporter progress("dlm run", "t", request.t_end,
                            flags.quiet || (flags.csv == "-" && isatty(STDOUT_FILENO)));
  if (!flags.csv.empty()) {
    summary = SimulateToCsv(request, flags.csv,
                            [&](const OutputRecord& r) { progress.Update(r.t); });
    progress.Finish();
  } else {
    Vector x, y;
    summary = Simulate(request, [&](const OutputRecord& r) {
      x = r.x;
      y = r.y;
      progress.Update(r.t);
    });
    progress.Finish();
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
  AddSimulationFlags(cmd, &flags->simulation);
  cmd->add_flag("--stats", flags->stats,
                "Print run statistics (steps, RHS evaluations, factorizations, rejected steps, "
                "largest violations, wall seconds) as a table on stderr. wall seconds: the time "
                "of the integration itself, from just before the first step to the end of the "
                "last, measured the same way for every solver; model construction, symbolic "
                "analysis and writing the outputs are not in it");
  cmd->add_option("--stats-csv", flags->stats_csv,
                  "Write the run statistics as CSV (header and one row) to FILE; the last "
                  "column is wall_seconds (as in --stats)");
  cmd->add_option("--output-every", flags->output_every,
                  "Output interval DT, a whole multiple of --step (default: every step)");
  cmd->add_option("--csv", flags->csv,
                  "Write the trajectory CSV to FILE ('-' for stdout) instead of a summary");
  cmd->add_flag("--list-problems", flags->list_problems,
                "List the problems with their parameters and exit");
  cmd->add_flag("--quiet", flags->quiet, "No progress line on a terminal");
  return [flags, cmd] { return Run(*flags, *cmd); };
}

}  // namespace dlm
