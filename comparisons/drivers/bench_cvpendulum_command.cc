// SPDX-License-Identifier: BSD-3-Clause
// dlm bench cvpendulum: the cvode-projection baseline against the SUNDIALS authors' own program
// on their problem, cvPendulum_dns (CVODE BDF, dense Newton, the example's projection function;
// the pendulum with g = 13.7503716…, m = l = 1, from x = (1, 0) at rest to t = 30,
// rtol = atol), built by scripts/build_cvpendulum.sh with a timer around its CVode call:
//
//   dlm bench cvpendulum [--program PATH] [--repeats N] [--csv FILE|-] [--ratios-csv FILE]
//
// Both run the same tolerances, 3 per decade from 1e-4 (the program's five decades from each of
// 1e-4, 10^-4.33, 10^-4.67: 1e-4 … 2.2e-9). Each run is scored by its end-point errors against
// the exact libration (PendulumExact): positions ‖x(30) − x_ex‖∞ and velocities; its time is the
// fastest of --repeats runs of the CVode calls alone (the program's timer; the baseline's
// RunSummary::wall_seconds), dlm's repeats in this process after a warm-up run, the program's
// in separate processes (each run follows the program's own reference integration, so it is
// warm too). The ratios compare the two at MATCHED ERROR, not matched tolerance: at each target
// (3 per decade) the time of each is interpolated in log-log along its lower envelope (the runs
// that no faster run beats in error), ratio = cvode-projection / cvPendulum_dns; steps likewise.
// CSV columns: runs program,tolerance,steps,rhs_evals,error_x,error_y,seconds,seconds_median;
// ratios match,target,cvode_projection_seconds,cvpendulum_seconds,ratio,
// cvode_projection_steps,cvpendulum_steps. Figures: docs/notes/baseline_credentials.md.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cli/csv_file.h"
#include "baselines/cvode_projection.h"
#include "dlm/error.h"
#include "dlm/internal/sundials_build_info.h"
#include "drivers/commands.h"
#include "drivers/compare_ratios.h"
#include "problems/pendulum.h"
#include "problems/pendulum_exact.h"

namespace dlm {
namespace {

// The example's GRAV (the pendulum has period 2) and end time.
constexpr double kGravity = 13.750371636040745654980191559621114395801712;
constexpr double kEndTime = 30.0;

struct CvPendulumFlags {
  std::string program;  // default: cvpendulum/cvPendulum_dns-VERSION beside the dlm program
  int repeats = 5;
  std::string csv = "-";
  std::string ratios_csv;
};

// One run at one tolerance: counters, errors, times of the repeats.
struct Run {
  std::string program;
  double tolerance = 0.0;
  long steps = 0, rhs_evals = 0;
  double error_x = NAN, error_y = NAN;
  std::vector<double> seconds;

  double Fastest() const { return *std::min_element(seconds.begin(), seconds.end()); }
  double Median() const {
    std::vector<double> s = seconds;
    std::sort(s.begin(), s.end());
    return s[s.size() / 2];
  }
};

// The tolerances: five decades from each of the program's three starting values.
std::vector<double> Starts() {
  return {1e-4, std::pow(10.0, -13.0 / 3.0), std::pow(10.0, -14.0 / 3.0)};
}

std::vector<double> Tolerances() {
  std::vector<double> t;
  for (double start : Starts()) {
    for (int i = 0; i < 5; ++i) t.push_back(start / std::pow(10.0, i));
  }
  std::sort(t.rbegin(), t.rend());
  return t;
}

// The end-point errors of the state (x, y) at t = 30.
void Score(const Eigen::Vector2d& x, const Eigen::Vector2d& y, Run* run) {
  static const PendulumExact exact(kGravity, 1.0, Eigen::Vector2d(1.0, 0.0),
                                   Eigen::Vector2d(0.0, 0.0));
  const PendulumExactState s = exact.At(kEndTime);
  run->error_x = (x - s.x).cwiseAbs().maxCoeff();
  run->error_y = (y - s.y).cwiseAbs().maxCoeff();
}

// The baseline as the comparison sets it up for this problem: rtol = atol for every component
// (as the program), the mass-orthogonal projection (= the program's Euclidean one, M = I),
// CVODE's default eps_proj, the error projected, Newton with the dense DQ Jacobian.
std::vector<Run> RunBaseline(const CvPendulumFlags& flags) {
  const Pendulum pendulum(1.0, 1.0, kGravity);
  std::vector<Run> runs;
  for (double tol : Tolerances()) {
    CvodeProjectionOptions o;
    o.rtol = o.atol = o.atol_velocity = tol;
    o.max_steps = 50000;  // the program's CVodeSetMaxNumSteps
    Run run;
    run.program = "cvode-projection";
    run.tolerance = tol;
    for (int r = 0; r <= flags.repeats; ++r) {  // r = 0: warm-up, not timed
      CvodeProjection solver(pendulum, o);
      Eigen::Vector2d x, y;
      const RunSummary s =
          solver.Run(0.0, Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.0, 0.0), kEndTime, kEndTime,
                     [&](double t, ConstVectorRef xt, ConstVectorRef yt, ConstVectorRef) {
                       if (t == kEndTime) x = xt, y = yt;
                     });
      if (!s.ok())
        throw Error(s.status,
                    "cvode-projection at tolerance " + std::to_string(tol) + ": " + s.message);
      if (r == 0) continue;
      run.steps = s.steps;
      run.rhs_evals = s.rhs_evals;
      run.seconds.push_back(s.wall_seconds);
      Score(x, y, &run);
    }
    runs.push_back(run);
  }
  return runs;
}

// The program beside this executable, for the SUNDIALS it is linked with.
std::string DefaultProgram() {
  char self[4096];
  const ssize_t len = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (len <= 0) return "";
  self[len] = '\0';
  std::string dir(self);
  dir = dir.substr(0, dir.rfind('/'));
  return dir + "/cvpendulum/cvPendulum_dns-" + GetSundialsBuildInfo().version;
}

std::string Slurp(FILE* pipe) {
  std::string text;
  char buffer[4096];
  for (size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) text.append(buffer, n);
  return text;
}

// The projected runs of one invocation `program --tol start start` in `dir`: per tolerance the
// statistics row (nst, nfe + nfeLS), the timer line, and the final state of the output file
// cvPendulum_dns_rtol_%03.2e_atol_%03.2e_proj.txt (its last line: t x y vx vy).
void RunProgramOnce(const std::string& program, const std::string& dir, double start,
                    std::vector<Run>* runs) {
  char tol[64];
  std::snprintf(tol, sizeof tol, "%.17g", start);
  const std::string command =
      "cd '" + dir + "' && '" + program + "' --tol " + tol + " " + tol + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) throw Error(ReturnCode::kIllInput, "cannot run " + program);
  const std::string output = Slurp(pipe);
  if (pclose(pipe) != 0) {
    throw Error(ReturnCode::kIllInput, "'" + command + "' failed:\n" + output);
  }
  std::istringstream in(output);
  double rtol = 0.0, atol = 0.0;
  bool projected = false;
  for (std::string line; std::getline(in, line);) {
    if (std::sscanf(line.c_str(), "rtol = %lf, atol = %lf", &rtol, &atol) == 2) continue;
    if (line.rfind("  YES", 0) == 0) {
      projected = true;
      // "  YES   ex ey evx evy  |  g  |  nst  nfe+nfeLS  nsetups (nje)  |  cf  ef"
      const size_t bar = line.find('|', line.find('|') + 1);
      long nst = 0, nfe = 0, nfe_ls = 0;
      if (bar == std::string::npos ||
          std::sscanf(line.c_str() + bar + 1, "%ld %ld+%ld", &nst, &nfe, &nfe_ls) != 3) {
        throw Error(ReturnCode::kIllInput, "unexpected statistics line: " + line);
      }
      // The tolerance of this run among ours (the program prints three digits).
      const std::vector<double> all = Tolerances();
      auto it = std::min_element(all.begin(), all.end(), [&](double p, double q) {
        return std::abs(std::log(p / rtol)) < std::abs(std::log(q / rtol));
      });
      Run* run = nullptr;
      for (Run& r : *runs) {
        if (r.tolerance == *it) run = &r;
      }
      if (run == nullptr) {
        runs->push_back(Run());
        run = &runs->back();
        run->program = "cvPendulum_dns";
        run->tolerance = *it;
      }
      run->steps = nst;
      run->rhs_evals = nfe + nfe_ls;
      char name[256];
      std::snprintf(name, sizeof name, "%s/cvPendulum_dns_rtol_%03.2e_atol_%03.2e_proj.txt",
                    dir.c_str(), rtol, atol);
      std::ifstream file(name);
      std::string last, row;
      while (std::getline(file, row)) {
        if (!row.empty()) last = row;
      }
      double t = 0.0;
      Eigen::Vector2d x, y;
      if (std::sscanf(last.c_str(), "%lf %lf %lf %lf %lf", &t, &x[0], &x[1], &y[0], &y[1]) != 5 ||
          std::abs(t - kEndTime) > 1e-9) {
        throw Error(ReturnCode::kIllInput, std::string("no final state in ") + name);
      }
      Score(x, y, run);
      continue;
    }
    double seconds = 0.0;
    if (projected && std::sscanf(line.c_str(), "cvode_seconds %lf", &seconds) == 1) {
      for (Run& r : *runs) {
        if (std::abs(std::log(r.tolerance / rtol)) < 0.01) r.seconds.push_back(seconds);
      }
      projected = false;
    }
  }
}

std::vector<Run> RunProgram(const CvPendulumFlags& flags) {
  const std::string program = flags.program.empty() ? DefaultProgram() : flags.program;
  if (access(program.c_str(), X_OK) != 0) {
    throw Error(ReturnCode::kIllInput,
                "the SUNDIALS program '" + program +
                    "' is missing: build it with scripts/build_cvpendulum.sh SUNDIALS_PREFIX "
                    "BUILD_DIR/cvpendulum (or the CMake target cvpendulum), or pass --program");
  }
  char dir[] = "/tmp/dlm-cvpendulum-XXXXXX";
  if (mkdtemp(dir) == nullptr) throw Error(ReturnCode::kInternal, "mkdtemp failed");
  std::vector<Run> runs;
  for (int r = 0; r < flags.repeats; ++r) {
    for (double start : Starts()) RunProgramOnce(program, dir, start, &runs);
  }
  std::system(("rm -rf '" + std::string(dir) + "'").c_str());
  std::sort(runs.begin(), runs.end(),
            [](const Run& a, const Run& b) { return a.tolerance > b.tolerance; });
  return runs;
}

// A sweep at `target` on its lower envelope (compare_ratios.h, LowerEnvelopeAt): the time and
// the steps interpolated between the same two runs; NaN unless the sweep has runs on both sides
// of the target (no run far below it is charged).
struct SweepAt {
  double seconds = NAN, steps = NAN;
};

SweepAt AtTarget(const std::vector<Run>& runs, bool positions, double target) {
  std::vector<ErrorTime> points;
  for (const Run& r : runs) {
    points.push_back({positions ? r.error_x : std::max(r.error_x, r.error_y), r.Fastest()});
  }
  const EnvelopeAt at = LowerEnvelopeAt(points, target);
  SweepAt s;
  if (at.below < 0 || at.above < 0) return s;
  s.seconds = at.seconds;
  s.steps = at.Interpolate(static_cast<double>(runs[at.below].steps),
                           static_cast<double>(runs[at.above].steps));
  return s;
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

int BenchCvPendulum(const CvPendulumFlags& flags) {
  if (flags.repeats < 1) {
    std::cerr << "dlm bench cvpendulum: error: --repeats must be at least 1\n";
    return kExitBadInput;
  }
  std::vector<Run> runs = RunProgram(flags);
  const std::vector<Run> baseline = RunBaseline(flags);
  const std::vector<Run> program = runs;
  runs.insert(runs.end(), baseline.begin(), baseline.end());

  CsvFile csv(flags.csv);
  csv.WriteLine("program,tolerance,steps,rhs_evals,error_x,error_y,seconds,seconds_median");
  for (const Run& r : runs) {
    csv.WriteLine(r.program + "," + Num(r.tolerance) + "," + std::to_string(r.steps) + "," +
                  std::to_string(r.rhs_evals) + "," + Num(r.error_x) + "," + Num(r.error_y) + "," +
                  Num(r.Fastest()) + "," + Num(r.Median()));
  }
  csv.Commit();

  std::ostringstream ratios;
  ratios << "match,target,cvode_projection_seconds,cvpendulum_seconds,ratio,"
            "cvode_projection_steps,cvpendulum_steps\n";
  std::printf("cvode-projection / cvPendulum_dns at matched end-point error (t = 30):\n");
  std::printf("  %-10s %-9s %12s %12s %7s %8s %8s\n", "match", "target", "dlm [s]", "SUNDIALS [s]",
              "ratio", "steps", "steps");
  for (bool positions : {true, false}) {
    const char* match = positions ? "error_x" : "error_xy";
    for (int k = 3; k <= 27; ++k) {  // targets 1e-1 … 1e-9, 3 per decade
      const double target = std::pow(10.0, -k / 3.0);
      const SweepAt ours = AtTarget(baseline, positions, target);
      const SweepAt theirs = AtTarget(program, positions, target);
      if (!std::isfinite(ours.seconds) || !std::isfinite(theirs.seconds)) continue;
      const double a = ours.seconds, b = theirs.seconds, sa = ours.steps, sb = theirs.steps;
      ratios << match << "," << Num(target) << "," << Num(a) << "," << Num(b) << "," << Num(a / b)
             << "," << Num(sa) << "," << Num(sb) << "\n";
      std::printf("  %-10s %-9.3g %12.4g %12.4g %7.3f %8.0f %8.0f\n", match, target, a, b, a / b,
                  sa, sb);
    }
  }
  if (!flags.ratios_csv.empty()) {
    CsvFile out(flags.ratios_csv);
    out.WriteLine(ratios.str().substr(0, ratios.str().size() - 1));
    out.Commit();
  }
  return kExitOk;
}

}  // namespace

CommandFn AddBenchCvPendulumCommand(CLI::App& bench) {
  auto flags = std::make_shared<CvPendulumFlags>();
  CLI::App* cmd = bench.add_subcommand(
      "cvpendulum",
      "cvode-projection against SUNDIALS' own cvPendulum_dns program at matched error");
  cmd->add_option("--program", flags->program,
                  "The timed cvPendulum_dns of scripts/build_cvpendulum.sh (default: "
                  "cvpendulum/cvPendulum_dns-VERSION beside dlm)");
  cmd->add_option("--repeats", flags->repeats, "Timed runs per tolerance (the fastest counts)")
      ->capture_default_str();
  cmd->add_option("--csv", flags->csv, "The runs as CSV, or - for standard output")
      ->capture_default_str();
  cmd->add_option("--ratios-csv", flags->ratios_csv, "The ratios at matched error as CSV");
  return [flags] { return BenchCvPendulum(*flags); };
}

}  // namespace dlm
