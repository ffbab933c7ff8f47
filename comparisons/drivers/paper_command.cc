// SPDX-License-Identifier: BSD-3-Clause
// dlm paper: the pendulum experiments (a)–(e) of ten Dam 1991 (docs/method.md §5), as CSV files, an
// order table on stdout and PNG figures drawn by plots/plot_paper.py.
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "apps/cli/csv_file.h"
#include "apps/cli/plot_scripts.h"
#include "apps/cli/progress.h"
#include "dlm/error.h"
#include "drivers/commands.h"
#include "drivers/simulation.h"

namespace dlm {
namespace {

struct PaperFlags {
  std::string out = "results/paper";
  bool no_plots = false;
  std::string python = "/usr/bin/python3";
  bool quiet = false;  // no progress on a terminal
};

Vector Vec2(double a, double b) {
  Vector v(2);
  v << a, b;
  return v;
}

SimulationRequest PendulumRun(Formulation formulation, double h, double t_end) {
  SimulationRequest r;
  r.problem = "pendulum";
  r.multipliers.formulation = formulation;
  r.stepping.method = "merson";
  r.stepping.h = h;
  r.t_end = t_end;
  return r;
}

// One run (one unit of `progress`, drawn only while the run lasts: the line is cleared before
// anything is written to standard output).
void RunOrFail(const SimulationRequest& request, const std::string& path,
               ProgressReporter& progress) {
  const double base = progress.done();
  const RunSummary s = SimulateToCsv(
      request, path, [&](const OutputRecord& r) { progress.Update(base + r.t / request.t_end); });
  progress.Update(base + 1);
  progress.Clear();
  if (!s.ok()) throw Error(s.status, path + ": " + s.message);
  std::cout << "  wrote " << path << "  (" << s.steps << " steps, max |P| " << s.max_abs_P
            << ", max |V| " << s.max_abs_V << ")\n";
}

// Experiments (a)–(c) and (e): both formulations from one start.
void PairOfRuns(const std::string& dir, const std::string& tag, const Vector& x0,
                const Vector& y0, double t_end, double output_every, ProgressReporter& progress) {
  for (Formulation f : {Formulation::kClassical, Formulation::kDiscrete}) {
    SimulationRequest r = PendulumRun(f, 0.01, t_end);
    r.x0 = x0;
    r.y0 = y0;
    r.output_every = output_every;
    RunOrFail(r, dir + "/" + tag + "_" + ToString(f) + ".csv", progress);
  }
}

// Experiment (d): violations at t = 0.25, …, 2 for h = 1/16, 1/32, 1/64 and the quotients of
// successive h at the same t.
void OrderTable(const std::string& dir, ProgressReporter& progress) {
  const double base = progress.done();
  const double hs[] = {1.0 / 16, 1.0 / 32, 1.0 / 64};
  const int kTimes = 8;
  double P[3][kTimes], V[3][kTimes];
  CsvFile long_form(dir + "/d_order.csv");
  long_form.WriteHeader({"h", "t", "P", "V"});
  for (int k = 0; k < 3; ++k) {
    SimulationRequest r = PendulumRun(Formulation::kDiscrete, hs[k], 2.0);
    r.output_every = 0.25;
    const RunSummary s = Simulate(r, [&](const OutputRecord& rec) {
      const int i = static_cast<int>(std::lround(rec.t / 0.25)) - 1;
      if (i < 0) return;
      P[k][i] = rec.P[0];
      V[k][i] = rec.V[0];
      long_form.WriteRow({hs[k], rec.t, rec.P[0], rec.V[0]});
      progress.Update(base + k + rec.t / 2.0);
    });
    progress.Clear();
    if (!s.ok()) throw Error(s.status, "order table, h = " + std::to_string(hs[k]) + ": " +
                                           s.message);
  }
  long_form.Commit();

  std::ostringstream table;
  char line[512];
  table << "(d) Order of the constraint violation: pendulum, merson, discrete multiplier, "
           "x0 = (1,0), y0 = (0,0).\n"
           "    q = violation(h) / violation(h/2) at the same t; 4th order predicts q ≈ 32.\n";
  std::snprintf(line, sizeof line, "%5s | %10s %10s %10s %6s %6s | %10s %10s %10s %6s %6s\n",
                "t", "P h=1/16", "P h=1/32", "P h=1/64", "q", "q", "V h=1/16", "V h=1/32",
                "V h=1/64", "q", "q");
  table << line;
  CsvFile wide(dir + "/d_order_table.csv");
  wide.WriteHeader({"t", "P_h16", "P_h32", "P_h64", "q_P_16_32", "q_P_32_64", "V_h16", "V_h32",
                    "V_h64", "q_V_16_32", "q_V_32_64"});
  for (int i = 0; i < kTimes; ++i) {
    const double t = 0.25 * (i + 1);
    const double qP1 = P[0][i] / P[1][i], qP2 = P[1][i] / P[2][i];
    const double qV1 = V[0][i] / V[1][i], qV2 = V[1][i] / V[2][i];
    std::snprintf(line, sizeof line,
                  "%5.2f | %10.3e %10.3e %10.3e %6.1f %6.1f | %10.3e %10.3e %10.3e %6.1f %6.1f\n",
                  t, P[0][i], P[1][i], P[2][i], qP1, qP2, V[0][i], V[1][i], V[2][i], qV1, qV2);
    table << line;
    wide.WriteRow({t, P[0][i], P[1][i], P[2][i], qP1, qP2, V[0][i], V[1][i], V[2][i], qV1, qV2});
  }
  wide.Commit();
  progress.Update(base + 3);
  progress.Clear();
  std::cout << table.str();
  // The text table too is written whole or not at all.
  std::string text = table.str();
  if (!text.empty() && text.back() == '\n') text.pop_back();
  CsvFile text_file(dir + "/d_order_table.txt");
  text_file.WriteLine(text);
  text_file.Commit();
}

int Paper(const PaperFlags& flags) {
  const std::string& dir = flags.out;
  MakeOutputDirectory(dir);
  ProgressReporter progress("dlm paper", "runs", 11, flags.quiet);  // 4 pairs and 3 order runs
  std::cout << "dlm paper: the pendulum experiments of ten Dam (1991), Runge-Kutta-Merson, "
               "into "
            << dir << "\n(a) consistent start x = (1,0), h = 1/100, t in [0,1]\n";
  PairOfRuns(dir, "a", Vec2(1, 0), Vec2(0, 0), 1.0, 0.0, progress);
  std::cout << "(b) inconsistent start x = (2,0)\n";
  PairOfRuns(dir, "b", Vec2(2, 0), Vec2(0, 0), 1.0, 0.0, progress);
  std::cout << "(c) inconsistent start x = (1,1/100), y = (1,1/10)\n";
  PairOfRuns(dir, "c", Vec2(1, 0.01), Vec2(1, 0.1), 1.0, 0.0, progress);
  OrderTable(dir, progress);
  std::cout << "(e) consistent start continued to t = 240 (about 100 periods)\n";
  PairOfRuns(dir, "e", Vec2(1, 0), Vec2(0, 0), 240.0, 0.1, progress);
  progress.Finish();

  if (flags.no_plots) return kExitOk;
  const std::string command =
      "'" + flags.python + "' '" + PlotScriptDir() + "/plot_paper.py' '" + dir + "'";
  const int status = std::system(command.c_str());
  if (status != 0) {
    std::cerr << "dlm paper: the plot script failed (" << command
              << "); the CSV files are complete. Is python3-matplotlib installed?\n";
    return kExitRunFailed;
  }
  std::cout << "Figures: " << dir << "/*.png\n";
  return kExitOk;
}

}  // namespace

CommandFn AddPaperCommand(CLI::App& app) {
  auto flags = std::make_shared<PaperFlags>();
  CLI::App* cmd = app.add_subcommand(
      "paper", "Reproduce the pendulum experiments (a)-(e) of ten Dam (1991): CSV and PNG");
  cmd->add_option("--out", flags->out, "Directory for the CSV and PNG files")
      ->capture_default_str();
  cmd->add_flag("--no-plots", flags->no_plots, "Write the CSV files only");
  cmd->add_flag("--quiet", flags->quiet, "No progress on a terminal");
  cmd->add_option("--python", flags->python, "Python with matplotlib, for the figures")
      ->capture_default_str();
  return [flags] { return Paper(*flags); };
}

}  // namespace dlm
