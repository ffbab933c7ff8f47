// SPDX-License-Identifier: BSD-3-Clause
// dlm bench experts: the IDA baselines' credentials. The experts' hand-written IDA programs
// (comparisons/experts/expert_ida_{andrews,pendulum}.c: idaSlCrank's conventions, an analytic
// Jacobian) and the project's IDA baseline (every variant of its error weights, exactly the rows
// of `dlm compare`: RunOnce) are swept over the same tolerances on the pendulum and Andrews'
// mechanism, index 2 and GGL:
//
//   dlm bench experts [--problem andrews|pendulum|all] [--formulation index2|ggl|all]
//                     [--loose R] [--tight R] [--per-decade N] [--repeats N] [--out DIR]
//
// Error: the end-point position error against `dlm compare`'s reference (compare_runs.h, the
// last grid point), max_i |x_i − x_ref,i| / max(1, max_i |x_ref,i|). Time: the fastest of
// --repeats runs — the experts' around their IDASolve loop (as they print it), the baseline's
// RunSummary::wall_seconds. At each target error 1e-4 … 1e-8 each side is read off the lower
// envelope of its sweeps (compare_ratios.h, LowerEnvelopeAt; the baseline's fastest variant),
// steps interpolated between the same two runs. DIR/experts_runs.csv holds every run,
// DIR/experts.csv the targets: baseline_over_expert is the time ratio. The figures and the
// command that produced them: docs/notes/baseline_credentials.md.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cli/csv_file.h"
#include "dlm/error.h"
#include "drivers/commands.h"
#include "drivers/compare_ratios.h"
#include "drivers/compare_runs.h"
#include "drivers/compare_setup.h"
#include "drivers/machine_info.h"

namespace dlm {
namespace {

struct ExpertsFlags {
  std::string problem = "all";
  std::string formulation = "all";
  double loose = 1e-3, tight = 1e-10;
  int per_decade = 3;
  int repeats = 5;
  std::string out = "results/experts";
  std::string experts_dir;  // empty: beside this program
};

// One run of a sweep.
struct Point {
  std::string problem, program, formulation, variant;  // program: expert or baseline
  double rtol = 0.0;
  bool ok = false;
  std::string message;
  double error = NAN, seconds = NAN;
  long steps = 0, residuals = 0, jacobians = 0;
  int repeats = 0;
};

Point NewPoint(const std::string& problem, const std::string& program,
               const std::string& formulation, const std::string& variant, double rtol) {
  Point p;
  p.problem = problem;
  p.program = program;
  p.formulation = formulation;
  p.variant = variant;
  p.rtol = rtol;
  return p;
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string SelfDirectory() {
  char self[4096];
  const ssize_t len = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (len <= 0) throw Error(ReturnCode::kInternal, "cannot read /proc/self/exe");
  self[len] = '\0';
  const std::string path(self);
  return path.substr(0, path.rfind('/'));
}

// The end-point position error of the top of this file.
double EndError(const Vector& x, const Vector& ref) {
  if (x.size() != ref.size() || ref.size() == 0) return NAN;
  return (x - ref).cwiseAbs().maxCoeff() / std::max(1.0, ref.cwiseAbs().maxCoeff());
}

// One run of an expert program: its "key value" lines.
std::map<std::string, std::string> RunExpert(const std::string& command, std::string* failure) {
  std::map<std::string, std::string> fields;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) {
    *failure = "cannot start " + command;
    return fields;
  }
  std::string output;
  char buffer[1024];
  while (fgets(buffer, sizeof buffer, pipe)) output += buffer;
  const int status = pclose(pipe);
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    const size_t space = line.find(' ');
    if (space != std::string::npos) fields[line.substr(0, space)] = line.substr(space + 1);
  }
  if (status != 0 || fields["status"] != "ok") {
    *failure = "`" + command + "` failed: " + output.substr(0, 300);
  }
  return fields;
}

Point MeasureExpert(const ExpertsFlags& flags, const std::string& dir, const std::string& problem,
                    const std::string& formulation, double rtol, const Vector& ref_end) {
  Point p = NewPoint(problem, "expert", formulation,
                     formulation == "ggl" ? "mu-atol-1e3" : "default", rtol);
  char tol[64];
  std::snprintf(tol, sizeof tol, "%.17g", rtol);
  const std::string command = "'" + dir + "/expert_ida_" + problem + "' --rtol " + tol +
                              (formulation == "ggl" ? " --ggl --mu-atol 1e3" : "");
  for (int r = 0; r < flags.repeats; ++r) {
    std::string failure;
    std::map<std::string, std::string> f = RunExpert(command, &failure);
    if (!failure.empty()) {
      p.ok = false;
      p.message = failure;
      return p;
    }
    const double seconds = std::stod(f["seconds"]);
    p.seconds = r == 0 ? seconds : std::min(p.seconds, seconds);
    p.steps = std::stol(f["steps"]);
    p.residuals = std::stol(f["residuals"]);
    p.jacobians = std::stol(f["jacobians"]);
    std::istringstream values(f["x_end"]);
    std::vector<double> x;
    for (double v; values >> v;) x.push_back(v);
    p.error =
        EndError(Eigen::Map<const Vector>(x.data(), static_cast<Eigen::Index>(x.size())), ref_end);
    p.repeats = r + 1;
  }
  p.ok = std::isfinite(p.error);
  if (!p.ok) p.message = "no x_end of the reference's size";
  return p;
}

Point MeasureBaseline(const ExpertsFlags& flags, const ProblemSetup& setup, const Reference& ref,
                      const MethodSpec& spec, double rtol) {
  Point p = NewPoint(setup.name, "baseline", spec.formulation, spec.method, rtol);
  for (int r = 0; r < flags.repeats; ++r) {
    const RunResult run = RunOnce(setup, spec, rtol, ref.scales);
    if (!run.summary.ok()) {
      p.ok = false;
      p.message = run.summary.message;
      return p;
    }
    p.seconds = r == 0 ? run.wall : std::min(p.seconds, run.wall);
    p.steps = run.summary.steps;
    p.residuals = run.summary.rhs_evals;
    p.jacobians = run.jac_evals;
    p.error = EndError(run.grid.x.back(), ref.a.x.back());
    p.repeats = r + 1;
  }
  p.ok = std::isfinite(p.error);
  return p;
}

// The envelope over every sweep of `program` in `points` (of one problem and formulation) at
// `target`: its time, steps and the variant whose envelope is the fastest there.
struct AtTarget {
  double seconds = NAN, steps = NAN;
  std::string variant;
};

AtTarget Fastest(const std::vector<Point>& points, const std::string& program, double target) {
  std::map<std::string, std::vector<const Point*>> sweeps;
  for (const Point& p : points) {
    if (p.program == program && p.ok) sweeps[p.variant].push_back(&p);
  }
  AtTarget best;
  for (const auto& [variant, sweep] : sweeps) {
    std::vector<ErrorTime> et;
    for (const Point* p : sweep) et.push_back({p->error, p->seconds});
    const EnvelopeAt at = LowerEnvelopeAt(et, target);
    if (!std::isfinite(at.seconds) || (std::isfinite(best.seconds) && at.seconds >= best.seconds)) {
      continue;
    }
    best.seconds = at.seconds;
    best.variant = variant;
    const double above = at.above >= 0 ? static_cast<double>(sweep[at.above]->steps) : 0.0;
    best.steps = at.Interpolate(static_cast<double>(sweep[at.below]->steps), above);
  }
  return best;
}

int BenchExperts(const ExpertsFlags& flags) {
  if (flags.repeats < 1 || flags.per_decade < 1 || !(flags.loose > 0.0) || !(flags.tight > 0.0) ||
      !(flags.tight <= flags.loose)) {
    std::cerr << "dlm bench experts: error: expected --repeats >= 1, --per-decade >= 1 and "
                 "0 < --tight <= --loose\n";
    return kExitBadInput;
  }
  std::vector<std::string> problems = {"andrews", "pendulum"};
  std::vector<std::string> formulations = {"index2", "ggl"};
  auto pick = [](const std::string& value, std::vector<std::string>* all, const char* flag) {
    if (value == "all") return true;
    if (std::find(all->begin(), all->end(), value) == all->end()) {
      std::cerr << "dlm bench experts: error: " << flag << " " << value << " is not one of";
      for (const std::string& a : *all) std::cerr << ' ' << a;
      std::cerr << " all\n";
      return false;
    }
    *all = {value};
    return true;
  };
  if (!pick(flags.problem, &problems, "--problem") ||
      !pick(flags.formulation, &formulations, "--formulation")) {
    return kExitBadInput;
  }
  const std::string dir = flags.experts_dir.empty() ? SelfDirectory() : flags.experts_dir;
  std::vector<double> rtols;
  const int n =
      static_cast<int>(std::lround(std::log10(flags.loose / flags.tight) * flags.per_decade));
  for (int i = 0; i <= n; ++i)
    rtols.push_back(flags.loose * std::pow(10.0, -double(i) / flags.per_decade));
  MakeOutputDirectory(flags.out);
  const MachineInfo machine = GetMachineInfo();
  std::cout << "dlm bench experts: " << rtols.size() << " tolerances from " << Num(flags.loose)
            << " to " << Num(flags.tight) << ", fastest of " << flags.repeats
            << " runs each; machine " << machine.cpu << " (" << machine.cpus << " CPUs), load "
            << machine.load << " at the start\n";

  std::vector<Point> points;
  for (const std::string& problem : problems) {
    const ProblemSetup setup = SetupFor(problem, {}, false);
    const Reference ref = MakeReference(setup, false);
    for (const std::string& formulation : formulations) {
      for (double rtol : rtols) {
        points.push_back(MeasureExpert(flags, dir, problem, formulation, rtol, ref.a.x.back()));
      }
      for (const MethodSpec& spec : MethodsFor(setup)) {
        if (spec.solver != "ida-" + formulation) continue;
        for (double rtol : rtols) points.push_back(MeasureBaseline(flags, setup, ref, spec, rtol));
      }
    }
  }
  CsvFile runs(flags.out + "/experts_runs.csv");
  runs.WriteLine(
      "problem,program,formulation,variant,rtol,status,error_end_positions,steps,residual_evals,"
      "jacobian_evals,seconds_min,repeats,message");
  for (const Point& p : points) {
    std::ostringstream l;
    l << p.problem << ',' << p.program << ',' << p.formulation << ',' << p.variant << ','
      << Num(p.rtol) << ',' << (p.ok ? "ok" : "failed") << ',' << Num(p.error) << ',' << p.steps
      << ',' << p.residuals << ',' << p.jacobians << ',' << Num(p.seconds) << ',' << p.repeats
      << ",\"" << (p.ok ? "" : p.message.substr(0, p.message.find('\n'))) << '"';
    runs.WriteLine(l.str());
  }
  runs.Commit();

  CsvFile table(flags.out + "/experts.csv");
  table.WriteLine(
      "problem,formulation,target_error,expert_seconds,expert_steps,baseline_seconds,"
      "baseline_steps,baseline_variant,baseline_over_expert,load_at_start");
  std::printf("%-9s %-7s %-7s %12s %8s %12s %8s %-22s %8s\n", "problem", "form", "target",
              "expert_s", "steps", "baseline_s", "steps", "baseline variant", "ratio");
  for (const std::string& problem : problems) {
    for (const std::string& formulation : formulations) {
      std::vector<Point> mine;
      for (const Point& p : points) {
        if (p.problem == problem && p.formulation == formulation) mine.push_back(p);
      }
      for (double target : {1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) {
        const AtTarget expert = Fastest(mine, "expert", target);
        const AtTarget baseline = Fastest(mine, "baseline", target);
        const double ratio = baseline.seconds / expert.seconds;
        std::ostringstream l;
        l << problem << ',' << formulation << ',' << Num(target) << ',' << Num(expert.seconds)
          << ',' << Num(expert.steps) << ',' << Num(baseline.seconds) << ',' << Num(baseline.steps)
          << ',' << baseline.variant << ',' << Num(ratio) << ",\"" << machine.load << '"';
        table.WriteLine(l.str());
        std::printf("%-9s %-7s %-7.0e %12s %8s %12s %8s %-22s %8s\n", problem.c_str(),
                    formulation.c_str(), target, Num(expert.seconds).c_str(),
                    Num(expert.steps).c_str(), Num(baseline.seconds).c_str(),
                    Num(baseline.steps).c_str(), baseline.variant.c_str(), Num(ratio).c_str());
      }
    }
  }
  table.Commit();
  std::cout << "wrote " << flags.out << "/experts.csv and " << flags.out
            << "/experts_runs.csv; load at the end " << GetMachineInfo().load << "\n";
  return kExitOk;
}

}  // namespace

CommandFn AddBenchExpertsCommand(CLI::App& bench) {
  auto flags = std::make_shared<ExpertsFlags>();
  CLI::App* cmd = bench.add_subcommand(
      "experts",
      "The IDA baselines against the experts' hand-written IDA programs (comparisons/experts/) "
      "on the pendulum and Andrews' mechanism: time and steps at matched end-point error");
  cmd->add_option("--problem", flags->problem, "andrews, pendulum or all")->capture_default_str();
  cmd->add_option("--formulation", flags->formulation, "index2, ggl or all")->capture_default_str();
  cmd->add_option("--loose", flags->loose, "Loosest rtol of the sweep (atol = rtol)")
      ->capture_default_str();
  cmd->add_option("--tight", flags->tight, "Tightest rtol of the sweep")->capture_default_str();
  cmd->add_option("--per-decade", flags->per_decade, "Tolerances per decade")
      ->capture_default_str();
  cmd->add_option("--repeats", flags->repeats, "Runs per point; the fastest is kept")
      ->capture_default_str();
  cmd->add_option("--out", flags->out, "Directory for experts.csv and experts_runs.csv")
      ->capture_default_str();
  cmd->add_option("--experts-dir", flags->experts_dir,
                  "Directory of expert_ida_andrews and expert_ida_pendulum (default: beside dlm)");
  return [flags] { return BenchExperts(*flags); };
}

}  // namespace dlm
