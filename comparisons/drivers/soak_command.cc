// SPDX-License-Identifier: BSD-3-Clause
// dlm bench soak: long fixed-step runs that show memory staying flat and the constraint
// violations staying bounded. A benchmark, not a test: it prints what it measured
// and asserts nothing.
//
// Each case integrates one problem with fixed rk4 steps through the same ErkFixedStepDriver as
// `dlm run`, and at `--samples` evenly spaced steps records
//
//   case, problem, size, sample, step, t, vmrss_bytes, abs_P, abs_V, max_abs_P, max_abs_V,
//   wall_seconds, linear_solver
//
// with abs_P = ‖P(x_k, t_k)‖∞ and abs_V = ‖V_k‖∞ at the sample, max_abs_P / max_abs_V the
// largest over all step starts so far (the RHS counters), and vmrss_bytes the resident set
// (VmRSS of /proc/self/status) at the sample.
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "apps/cli/csv_file.h"
#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/error.h"
#include "drivers/commands.h"
#include "problems/problem_registry.h"

namespace dlm {
namespace {

struct SoakFlags {
  long pendulum_steps = 10000000;
  double pendulum_step = 0.01;
  long chain_links = 100000;
  long chain_steps = 10000;
  int samples = 20;
  std::string cases = "pendulum,chain";
  std::string csv = "-";
};

// VmRSS of this process in bytes (0 when /proc is unavailable).
double ResidentBytes() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return 1024.0 * std::stod(line.substr(6));
  }
  return 0.0;
}

// One soak case: `steps` fixed rk4 steps of `h` from the problem's default start.
struct SoakCase {
  std::string name;
  std::string problem;
  ParameterValues parameters;
  long size;
  long steps;
  double h;
};

// Runs one case, writing `samples` + 1 rows; returns false (with the message on stderr) when
// the run failed.
bool RunCase(const SoakCase& c, int samples, CsvFile& csv) {
  const ProblemInstance problem = MakeProblem(FindProblem(c.problem), c.parameters);
  const Vector state = problem.StartState(problem.x0, problem.y0);
  MultiplierOptions options;  // discrete, M⁻¹ weightings, automatic back end
  std::unique_ptr<SteppedRhs> rhs = problem.MakeRhs(options);
  FixedStepOptions stepping;
  stepping.method = "rk4";
  stepping.h = c.h;
  ErkFixedStepDriver driver(rhs.get(), stepping);
  Vector P(rhs->num_position_residuals()), V(rhs->num_velocity_residuals());
  const long every = std::max(1L, c.steps / samples);
  const std::string solver = rhs->LinearSolverDescription();
  const auto start = std::chrono::steady_clock::now();
  long sample = 0;
  auto record = [&](long step, double t, const double* s) {
    rhs->Violations(t, s, P, V);
    const RhsCounters& k = rhs->counters();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::ostringstream row;
    row.precision(10);
    const double abs_P = P.size() ? P.lpNorm<Eigen::Infinity>() : 0.0;
    const double abs_V = V.size() ? V.lpNorm<Eigen::Infinity>() : 0.0;
    row << c.name << ',' << c.problem << ',' << c.size << ',' << sample++ << ',' << step << ','
        << t << ',' << ResidentBytes() << ',' << abs_P << ',' << abs_V << ','
        << std::max(k.max_abs_P, abs_P) << ',' << std::max(k.max_abs_V, abs_V) << ','
        << seconds << ",\"" << solver << "\"";
    csv.WriteLine(row.str());
    std::cerr << "dlm bench soak: " << c.name << " step " << step << "/" << c.steps
              << "  VmRSS " << ResidentBytes() / 1048576.0 << " MiB  max|P| "
              << std::max(k.max_abs_P, abs_P) << "  max|V| " << std::max(k.max_abs_V, abs_V)
              << "  " << seconds << " s\n";
  };
  const RunSummary summary = driver.Run(0.0, state, c.steps, every, record);
  if (!summary.ok()) {
    std::cerr << "dlm bench soak: " << c.name << " failed (" << ToString(summary.status)
              << "): " << summary.message << "\n";
    return false;
  }
  return true;
}

int Soak(const SoakFlags& flags) {
  if (flags.samples < 1 || flags.pendulum_steps < 1 || flags.chain_steps < 1 ||
      flags.chain_links < 1 || !(flags.pendulum_step > 0.0)) {
    throw Error(ReturnCode::kIllInput,
                "dlm bench soak: --samples, --pendulum-steps, --chain-steps, --chain-links and "
                "--pendulum-step must all be positive");
  }
  std::vector<SoakCase> cases;
  std::stringstream names(flags.cases);
  for (std::string name; std::getline(names, name, ',');) {
    if (name == "pendulum") {
      cases.push_back({"pendulum", "pendulum", {}, 1, flags.pendulum_steps, flags.pendulum_step});
    } else if (name == "chain") {
      // The largest stable rk4 step of the chain is about 0.54/√N (docs/notes/bench_scaling.md); half of it.
      const double N = static_cast<double>(flags.chain_links);
      cases.push_back({"chain", "chain", {{"links", N}}, flags.chain_links, flags.chain_steps,
                       0.27 / std::sqrt(N)});
    } else {
      throw Error(ReturnCode::kIllInput,
                  "dlm bench soak --cases: unknown case '" + name + "'; valid: pendulum, chain");
    }
  }
  CsvFile csv(flags.csv);
  csv.WriteLine(
      "case,problem,size,sample,step,t,vmrss_bytes,abs_P,abs_V,max_abs_P,max_abs_V,"
      "wall_seconds,linear_solver");
  bool ok = true;
  for (const SoakCase& c : cases) ok = RunCase(c, flags.samples, csv) && ok;
  if (!ok) return kExitRunFailed;
  csv.Commit();
  return kExitOk;
}

}  // namespace

CommandFn AddSoakCommand(CLI::App& bench) {
  auto flags = std::make_shared<SoakFlags>();
  CLI::App* cmd = bench.add_subcommand(
      "soak", "Long rk4 runs (10^7 pendulum steps, 10^4 steps of a 10^5-link chain): resident "
              "memory and constraint violations sampled over the run");
  cmd->add_option("--cases", flags->cases, "Comma-separated cases: pendulum, chain")
      ->capture_default_str();
  cmd->add_option("--pendulum-steps", flags->pendulum_steps, "Steps of the pendulum case")
      ->capture_default_str();
  cmd->add_option("--pendulum-step", flags->pendulum_step, "Step size h of the pendulum case")
      ->capture_default_str();
  cmd->add_option("--chain-links", flags->chain_links, "Links N of the chain (h = 0.27/sqrt(N))")
      ->capture_default_str();
  cmd->add_option("--chain-steps", flags->chain_steps, "Steps of the chain case")
      ->capture_default_str();
  cmd->add_option("--samples", flags->samples, "Samples per case (plus the start)")
      ->capture_default_str();
  cmd->add_option("--csv", flags->csv, "Result CSV file, or - for standard output")
      ->capture_default_str();
  return [flags] { return Soak(*flags); };
}

}  // namespace dlm
