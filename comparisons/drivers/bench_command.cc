// SPDX-License-Identifier: BSD-3-Clause
// dlm bench scaling: the cost of the sparse multiplier path against the number of constraints.
//
//   dlm bench scaling [--problem chain|chain3d|net] [--sizes N1,N2,...] [--csv FILE|-]
//
// Problems (--sizes is N for the chains, K for the net; defaults of the registry otherwise):
//   chain    N links, straight at θ₀ = π/4 at rest (problems/chain.h), N constraints;
//   chain3d  N links, straight at θ₀ = π/4 with the out-of-plane rotation vz0 = 1 m/s at the tip
//            (problems/chain3d.h: a genuinely 3D motion), N constraints;
//   net      K×K points held at one corner, flat at rest (problems/net.h), 2K(K−1) constraints.
// For each size, back end (dense only up to SpdSolver::DenseLimit() constraints; klu, cholesky,
// banded, auto) and formulation (discrete, classical), one point measured in a FORKED child
// process (so that its peak resident memory, VmHWM, is its own):
//   rhs_seconds   one SparseMechanicalRhs evaluation (repeated ≥ min_seconds/2),
//   step_seconds  one rk4 step of ERKStep (ErkFixedStepDriver), steps sized to take
//                 ≥ min_seconds, at HALF the explicit stability limit of rk4:
//                 chain: h = 0.27/√N (half the measured limit, docs/notes/bench_scaling.md);
//                 chain3d, net: h = ½ · 2√2/ω_max (stable_step.h), ω_max the largest frequency of
//                 the linearised motion (power iteration on J², J the Jacobian of the classical
//                 RHS) — the larger of its values at the start and at the end of a discrete rk4
//                 pre-run over the longest stretch a point times (≤ 0.5 s simulated, ≤ 4 ×
//                 min_seconds wall), since the net starts slack (no tension, small ω) and
//                 tightens as it falls; one h per size, in a child of its own, for all back ends.
//                 How 2√2/ω_max compares with the measured limit: docs/notes/bench_scaling.md
//                 (checked by bench_command_test StableStep).
// The plot (plot_scaling.py, next to a --csv file) has a panel per problem whose CSV
// (chain.csv, chain3d.csv, net.csv) lies in the same directory.
//   plain_step_seconds  the same steps by a plain C++ RK4 loop calling the same RHS
//                 (erk_overhead_ratio = step_seconds / plain_step_seconds),
//   peak_rss_bytes  VmHWM of the child (it includes the parent's few MB at fork time).
// Rows backend=tridiagonal-floor (chain only) are the fused chain RHS of chain_floor.h (the
// lower bound).
// Rows backend=klu, formulation=ida-ggl (chain only): the IDA comparison of bench_ida.h.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cli/csv_file.h"
#include "apps/cli/plot_scripts.h"
#include "apps/cli/progress.h"
#include "dlm/internal/erk_adaptive_driver.h"
#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/error.h"
#include "dlm/internal/sparse_mechanical_rhs.h"
#include "drivers/bench_ida.h"
#include "drivers/bench_support.h"
#include "drivers/chain_floor.h"
#include "drivers/commands.h"
#include "drivers/stable_step.h"
#include "problems/chain.h"
#include "problems/problem_registry.h"

namespace dlm {
namespace {

using namespace bench;  // NOLINT(build/namespaces): the shared pieces of bench_support.h

constexpr const char* kFloor = "tridiagonal-floor";

// Runs body(emit) in a forked child; emit(line) sends one CSV line to the parent. Returns the
// lines, and in *failure a note when the child failed or was killed (timeout).
template <typename Body>
std::vector<std::string> InChild(unsigned timeout, Body&& body, std::string* failure) {
  int fd[2];
  if (pipe(fd) != 0) throw Error(ReturnCode::kInternal, "pipe failed");
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw Error(ReturnCode::kInternal, "fork failed");
  if (pid == 0) {
    close(fd[0]);
    if (timeout > 0) alarm(timeout);
    int status = 0;
    auto emit = [&](const std::string& line) {
      const std::string text = line + "\n";
      size_t done = 0;
      while (done < text.size()) {
        const ssize_t n = write(fd[1], text.data() + done, text.size() - done);
        if (n <= 0) _exit(3);
        done += static_cast<size_t>(n);
      }
    };
    try {
      body(emit);
    } catch (const std::exception& e) {
      const std::string message = std::string("dlm bench: error: ") + e.what() + "\n";
      if (write(STDERR_FILENO, message.data(), message.size()) < 0) status = 1;
      status = 1;
    }
    _exit(status);
  }
  close(fd[1]);
  std::string text;
  char buffer[4096];
  for (ssize_t n; (n = read(fd[0], buffer, sizeof buffer)) > 0;) text.append(buffer, n);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  failure->clear();
  if (WIFSIGNALED(status)) {
    *failure = WTERMSIG(status) == SIGALRM ? "timeout after " + std::to_string(timeout) + " s"
                                           : "killed by signal " + std::to_string(WTERMSIG(status));
  } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    *failure = "failed (see stderr)";
  }
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The model and start of one problem and size (see the top of this file).
struct BenchInstance {
  ProblemInstance problem;
  Vector start;  // (x0, y0)
  const MechanicalSystem& system() const { return *problem.mechanical; }
};

BenchInstance MakeInstance(const std::string& problem, long size) {
  ParameterValues parameters;
  parameters[problem == "net" ? "K" : "links"] = static_cast<double>(size);
  if (problem == "chain3d") parameters["vz0"] = 1.0;
  BenchInstance instance;
  instance.problem = MakeProblem(FindProblem(problem), parameters);
  instance.start = instance.problem.StartState(instance.problem.x0, instance.problem.y0);
  return instance;
}

std::unique_ptr<SteppedRhs> MakeRhs(const MechanicalSystem& system, const std::string& backend,
                                    Formulation formulation) {
  if (backend == kFloor) {
    const auto* chain = dynamic_cast<const Chain*>(&system);
    if (chain == nullptr) throw Error(ReturnCode::kIllInput, "the floor is for the chain only");
    return std::make_unique<ChainFloorRhs>(chain->links(), chain->m(), chain->l(), chain->g(),
                                           formulation);
  }
  MultiplierOptions options;
  options.formulation = formulation;
  if (!FromString(backend, &options.linear_solver.kind)) {
    throw Error(ReturnCode::kIllInput, "unknown back end " + backend);
  }
  return std::make_unique<SparseMechanicalRhs>(system, options);
}

// Seconds per evaluation of rhs at state (repeated to ≥ min_seconds/2 when fast).
double TimeRhs(SteppedRhs& rhs, const Vector& state, double h, double min_seconds) {
  Vector dot(state.size());
  rhs.BeginStep(0.0, state.data(), h);
  double t0 = Now();
  rhs.Evaluate(0.0, state.data(), dot.data());  // warm-up, and the first estimate
  double seconds = Now() - t0;
  if (seconds < 0.05 * min_seconds) {
    const long reps = std::max(3L, static_cast<long>(0.5 * min_seconds / seconds));
    t0 = Now();
    for (long r = 0; r < reps; ++r) rhs.Evaluate(0.0, state.data(), dot.data());
    seconds = (Now() - t0) / static_cast<double>(reps);
  }
  return seconds;
}

// Timed stepping of a point: steps ≥ min_seconds of wall (1 when one step takes over 5 s), in
// runs of at most 0.5 s of simulated time repeated from the start (the classical multiplier
// drifts off the manifold over long runs).
struct StepPlan {
  bool slow = false;  // one step only, no plain loop
  long segment = 1;   // steps per run
  long runs = 1;
};

StepPlan PlanSteps(double rhs_seconds, double h, double min_seconds) {
  StepPlan plan;
  plan.slow = 4.0 * rhs_seconds > 5.0;
  const long steps =
      plan.slow ? 1 : std::max(2L, static_cast<long>(std::ceil(min_seconds / (4.0 * rhs_seconds))));
  plan.segment = std::max(1L, std::min(steps, static_cast<long>(0.5 / h)));
  plan.runs = (steps + plan.segment - 1) / plan.segment;
  return plan;
}

// The rk4 step of a size (see the top of this file) and how it was found; in the child.
std::string ChooseStep(const BenchFlags& flags, const BenchInstance& instance, double* h) {
  std::ostringstream note;
  if (flags.problem == "chain") {
    *h = 0.27 / std::sqrt(static_cast<double>(instance.system().nc()));
    note << "h = 0.27/sqrt(N)";
    return note.str();
  }
  MultiplierOptions classical;
  classical.formulation = Formulation::kClassical;
  SparseMechanicalRhs estimator(instance.system(), classical);
  SparseMechanicalRhs rhs(instance.system(), MultiplierOptions());  // discrete
  // The pre-run follows the motion ACCURATELY (adaptive merson, rtol 1e-6: its steps are set by
  // accuracy and stability, so it cannot run away as fixed steps from the slack net's start
  // would), over the stretch a point times (PlanSteps at the current h_min) in 16 chunks, with
  // an estimate at every chunk end: h_min = ½ · the smallest limit so far. At most
  // 4 × min_seconds of wall after the first estimate.
  StableStepEstimate estimate = EstimateRk4StableStep(estimator, 0.0, instance.start, 1e-3);
  double h_min = 0.5 * estimate.h_limit;
  const double omega_start = estimate.omega_max;
  double omega_worst = omega_start, t_worst = 0.0;
  const double rhs_seconds = TimeRhs(rhs, instance.start, h_min, flags.min_seconds);
  AdaptiveStepOptions adaptive;
  adaptive.rtol = 1e-6;
  adaptive.atol = 1e-8;
  ErkAdaptiveDriver driver(&rhs, adaptive);
  const double wall0 = Now();
  Vector state = instance.start;
  double t = 0.0;
  long pre_steps = 0, checks = 1;
  for (;;) {
    const double stretch = h_min * double(PlanSteps(rhs_seconds, h_min, flags.min_seconds).segment);
    if (t >= stretch * (1.0 - 1e-9) || Now() - wall0 > 4.0 * flags.min_seconds) break;
    const double t_next = std::min(stretch, t + std::max(stretch / 16.0, 1e-3 * stretch));
    const RunSummary summary =
        driver.Run(t, state, t_next, t_next - t, [&](long, double t_out, const double* s) {
          if (t_out == t_next) state = Eigen::Map<const Vector>(s, state.size());
        });
    if (!summary.ok()) throw Error(summary.status, "stability pre-run: " + summary.message);
    pre_steps += summary.steps;
    t = t_next;
    estimate = EstimateRk4StableStep(estimator, t, state, h_min);
    ++checks;
    if (estimate.omega_max > omega_worst) omega_worst = estimate.omega_max, t_worst = t;
    h_min = std::min(h_min, 0.5 * estimate.h_limit);
  }
  *h = h_min;
  note << "h = (1/2) 2sqrt(2)/omega_max; omega_max " << omega_worst << " at t=" << t_worst
       << " (at t=0: " << omega_start << "; " << checks << " estimates over " << pre_steps
       << " adaptive pre-run steps to t=" << t << ")";
  return note.str();
}

// One (size, back end, formulation) point; runs in the child.
Row MeasurePoint(const BenchFlags& flags, long size, double h, const std::string& h_note,
                 const std::string& backend, Formulation formulation) {
  const BenchInstance instance = MakeInstance(flags.problem, size);
  std::unique_ptr<SteppedRhs> rhs = MakeRhs(instance.system(), backend, formulation);
  const Vector& start = instance.start;
  const double rhs_seconds = TimeRhs(*rhs, start, h, flags.min_seconds);
  const StepPlan plan = PlanSteps(rhs_seconds, h, flags.min_seconds);
  const long segment = plan.segment, runs = plan.runs;
  const double total = static_cast<double>(runs * segment);
  RunSummary summary;
  double t0 = Now();
  Vector end;
  for (long r = 0; r < runs; ++r) end = ErkRk4(*rhs, start, h, segment, &summary);
  const double step_seconds = (Now() - t0) / total;
  Vector P(rhs->num_position_residuals()), V(rhs->num_velocity_residuals());
  rhs->Violations(h * double(segment), end.data(), P, V);
  std::ostringstream note;
  note << h_note << "; max|P| " << (P.size() ? P.cwiseAbs().maxCoeff() : 0.0) << " after "
       << segment << " steps";
  double plain_seconds = NAN;
  if (!plan.slow) {
    t0 = Now();
    for (long r = 0; r < runs; ++r) {
      Vector state = start;
      PlainRk4(*rhs, state, h, segment);
    }
    plain_seconds = (Now() - t0) / total;
  }
  const double nc = static_cast<double>(instance.system().nc());
  Row row;
  row.Set("problem", flags.problem)
      .Set("size", static_cast<double>(size))
      .Set("constraints", nc)
      .Set("backend",
           backend == kFloor ? std::string(kFloor)
           : backend == "auto"
               ? "auto(" + std::string(static_cast<SparseMechanicalRhs&>(*rhs).solver_name()) + ")"
               : backend)
      .Set("formulation", ToString(formulation))
      .Set("rhs_seconds", rhs_seconds)
      .Set("step_seconds", step_seconds)
      .Set("step_seconds_per_constraint", step_seconds / nc)
      .Set("peak_rss_bytes", PeakRssBytes())
      .Set("steps", total)
      .Set("h", h)
      .Set("plain_step_seconds", plain_seconds)
      .Set("erk_overhead_ratio", step_seconds / plain_seconds)
      .Set("note", note.str());
  return row;
}

std::vector<long> ParseSizes(const std::string& text, const char* flag) {
  std::vector<long> sizes;
  if (text.empty() || text == "none") return sizes;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(v >= 1) || v > 2e8 || v != std::floor(v)) {
      throw Error(ReturnCode::kIllInput, std::string(flag) + ": '" + item +
                                             "' is not a positive whole number (e.g. 1000 or 1e4)");
    }
    sizes.push_back(static_cast<long>(v));
  }
  return sizes;
}

// The stable rk4 step of size N (ChooseStep), found in a child process so that its memory is not
// counted in the points measured after it; *note says how it was found.
double StepForSize(const BenchFlags& flags, long N, std::string* note) {
  std::string failure;
  const std::vector<std::string> lines = InChild(
      0,
      [&](auto& emit) {
        double h = 0.0;
        const std::string why = ChooseStep(flags, MakeInstance(flags.problem, N), &h);
        char text[32];
        std::snprintf(text, sizeof text, "%.17g", h);
        emit(text);
        emit(why);
      },
      &failure);
  if (!failure.empty() || lines.size() != 2) {
    throw Error(ReturnCode::kInternal, "--problem " + flags.problem + " size " + std::to_string(N) +
                                           ": the stability estimate failed (" + failure + ")");
  }
  *note = lines[1];
  return std::strtod(lines[0].c_str(), nullptr);
}

// The CSV row of a point that failed: what was measured, and why it failed in the note column.
std::string FailedPointLine(const std::string& problem, long N, double constraints,
                            const std::string& backend, const std::string& formulation,
                            const std::string& note) {
  Row row;
  row.Set("problem", problem)
      .Set("size", double(N))
      .Set("constraints", constraints)
      .Set("backend", backend)
      .Set("formulation", formulation)
      .Set("note", note);
  return row.Line();
}

// The PNG beside the CSV, with a panel for each of chain.csv, chain3d.csv, net.csv found in the
// same directory (this file's rows last, so that they win). kExitRunFailed when the script fails.
int DrawScaling(const BenchFlags& flags) {
  const std::string png = PngBeside(flags.csv);
  const size_t slash = png.rfind('/');
  const std::string dir = slash == std::string::npos ? std::string() : png.substr(0, slash + 1);
  std::string inputs;
  for (const char* name : {"chain", "chain3d", "net"}) {
    const std::string sibling = dir + name + ".csv";
    if (sibling != flags.csv && std::ifstream(sibling).good()) inputs += "'" + sibling + "' ";
  }
  const std::string command = "'" + flags.python + "' '" + PlotScriptDir() + "/plot_scaling.py' " +
                              inputs + "'" + flags.csv + "' '" + png + "'";
  if (std::system(command.c_str()) != 0) {
    std::cerr << "dlm bench scaling: the plot script failed (" << command
              << "); the CSV is complete. Is python3-matplotlib installed?\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

// dlm bench scaling: the checks of the flags, then the loop over sizes, back ends and
// formulations (each point in a forked child: StepForSize, MeasurePoint, MeasureIda) with its
// progress line, in one place so that the order of the CSV rows is visible.
int Scaling(const BenchFlags& flags, const std::string& sizes_text) {
  const bool chain = flags.problem == "chain";
  if (!chain && flags.problem != "chain3d" && flags.problem != "net") {
    throw Error(ReturnCode::kIllInput,
                "--problem '" + flags.problem + "': expected chain, chain3d or net");
  }
  if (!(flags.min_seconds > 0.0) || !(flags.t_end > 0.0)) {
    throw Error(ReturnCode::kIllInput, "--min-seconds and --t-end must be positive");
  }
  const std::vector<long> sizes =
      sizes_text.empty() ? flags.sizes : ParseSizes(sizes_text, "--sizes");
  if (sizes.empty()) throw Error(ReturnCode::kIllInput, "--sizes: give at least one size");
  // The IDA comparison and the floor are the chain's.
  const std::vector<long> ida_sizes =
      chain ? ParseSizes(flags.ida_sizes, "--ida-sizes") : std::vector<long>();
  for (long size : sizes) MakeInstance(flags.problem, size);  // bad sizes fail before any work
  CsvFile csv(flags.csv);
  csv.WriteHeader(Columns());
  bool failed = false;
  const std::vector<std::string> backends = {"dense", "klu", "cholesky", "banded", "auto", kFloor};
  // Points not measured: dense beyond its size limit (in constraints), the floor off the chain.
  const auto skipped = [&](long N, const std::string& backend) {
    if (backend == kFloor) return !chain;
    if (backend != "dense") return false;
    const long nc = MakeInstance(flags.problem, N).system().nc();
    return nc > std::min(flags.dense_max, SpdSolver::DenseLimit());
  };
  const auto has_ida = [&](long N) {
    return std::find(ida_sizes.begin(), ida_sizes.end(), N) != ida_sizes.end();
  };
  double points = 0;  // measurements below, for the progress line
  for (long N : sizes) {
    for (const std::string& backend : backends) points += skipped(N, backend) ? 0 : 2;
    points += has_ida(N) ? 1 : 0;
  }
  ProgressReporter reporter("dlm bench scaling", "points", points, flags.quiet);
  for (long N : sizes) {
    const double nc = static_cast<double>(MakeInstance(flags.problem, N).system().nc());
    std::string h_note;
    const double h = StepForSize(flags, N, &h_note);
    reporter.Print("dlm bench scaling: " + flags.problem + " size " + std::to_string(N) + ": " +
                   h_note + "; h = " + std::to_string(h));
    for (const std::string& backend : backends) {
      if (skipped(N, backend)) continue;
      for (Formulation f : {Formulation::kDiscrete, Formulation::kClassical}) {
        reporter.Print("dlm bench scaling: " + flags.problem + " size " + std::to_string(N) + " " +
                       backend + " " + ToString(f));
        std::string failure;
        const std::vector<std::string> lines = InChild(
            0, [&](auto& emit) { emit(MeasurePoint(flags, N, h, h_note, backend, f).Line()); },
            &failure);
        for (const std::string& line : lines) csv.WriteLine(line);
        if (!failure.empty()) {
          failed = true;
          csv.WriteLine(FailedPointLine(flags.problem, N, nc, backend, ToString(f), failure));
        }
        reporter.Advance();
      }
    }
    if (has_ida(N)) {
      reporter.Print("dlm bench scaling: chain N=" + std::to_string(N) +
                     " IDA-GGL+KLU vs discrete rk4");
      reporter.Clear();  // the comparison's child process writes its own lines
      std::string failure;
      const std::vector<std::string> lines = InChild(
          static_cast<unsigned>(flags.ida_timeout), [&](auto& emit) { MeasureIda(flags, N, emit); },
          &failure);
      for (const std::string& line : lines) csv.WriteLine(line);
      if (!failure.empty()) {
        csv.WriteLine(FailedPointLine(flags.problem, N, double(N), "klu", "ida-ggl",
                                      "IDA comparison " + failure));
      }
      reporter.Advance();
    }
  }
  reporter.Finish();
  csv.Commit();
  if (flags.csv != "-" && !flags.no_plot && DrawScaling(flags) != kExitOk) return kExitRunFailed;
  return failed ? kExitRunFailed : kExitOk;
}

}  // namespace

CommandFn AddBenchCommand(CLI::App& app) {
  auto flags = std::make_shared<BenchFlags>();
  auto sizes = std::make_shared<std::string>();
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks of dlm itself");
  bench->require_subcommand(1);
  CLI::App* cmd = bench->add_subcommand(
      "scaling",
      "Time per RHS evaluation and per rk4 step against the number of constraints, "
      "for every SpdSolver back end and formulation, with a fused floor and IDA-GGL");
  cmd->add_option("--problem", flags->problem, "chain, chain3d or net")->capture_default_str();
  cmd->add_option("--sizes", *sizes,
                  "Comma-separated sizes: links of the chain, K of the net (default 1000,10000)");
  cmd->add_option("--csv", flags->csv,
                  "Result CSV file, or - for standard output; a .png plot "
                  "is written next to a file, with a panel for each of "
                  "chain.csv, chain3d.csv, net.csv found beside it")
      ->capture_default_str();
  cmd->add_option("--ida-sizes", flags->ida_sizes,
                  "Sizes (among --sizes) with the IDA-GGL+KLU comparison at equal tip error "
                  "(chain only); none to skip")
      ->capture_default_str();
  cmd->add_option("--min-seconds", flags->min_seconds, "Minimum timed stepping per point")
      ->capture_default_str();
  cmd->add_option("--t-end", flags->t_end, "End time of the tip-accuracy comparison")
      ->capture_default_str();
  cmd->add_option("--ida-timeout", flags->ida_timeout, "Seconds allowed per IDA comparison size")
      ->capture_default_str();
  cmd->add_option("--ida-repeats", flags->ida_repeats,
                  "Runs of each dlm and IDA configuration in the comparison; the fastest counts")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--dense-max", flags->dense_max,
                  "Largest size measured with the dense back end (at most its limit, 10^4)")
      ->capture_default_str();
  cmd->add_flag("--no-plot", flags->no_plot, "Do not draw the PNG");
  cmd->add_flag("--quiet", flags->quiet, "No progress on a terminal");
  cmd->add_option("--python", flags->python, "Python with matplotlib, for the plot")
      ->capture_default_str();
  return [flags, sizes] { return Scaling(*flags, *sizes); };
}

}  // namespace dlm
