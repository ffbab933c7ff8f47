// SPDX-License-Identifier: BSD-3-Clause
// dlm compare: work-precision comparison of dlm (discrete multiplier with several ERK tables,
// fixed and adaptive steps, CVODE Adams), the classical and Baumgarte multipliers, and the
// baselines CVODE with projection (Newton and fixed-point iteration) and IDA (index 3, index 2,
// GGL, each with four variants of its error weights), set up by baseline_setup.h, on one
// benchmark problem.
//
// For every method its knob (the step h, or rtol) is swept from loose to tight (compare_setup.h);
// each run is timed (RunSummary::wall_seconds, the integration itself, where the solver reports
// it; median, min and max of --repeats runs) and its positions and velocities on the output grid
// are compared with a reference that is never the method under test (compare_runs.h). The ratio
// tables at matched error are computed here (compare_ratios.h).
// Results: DIR/compare_<problem>.csv, _ratios.csv and .json (with the machine, machine_info.h),
// and the PNGs of plots/plot_compare.py.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "apps/cli/csv_file.h"
#include "apps/cli/param_parse.h"
#include "apps/cli/plot_scripts.h"
#include "apps/cli/progress.h"
#include "apps/cli/text_escape.h"
#include "dlm/error.h"
#include "drivers/commands.h"
#include "drivers/compare_ratios.h"
#include "drivers/compare_runs.h"
#include "drivers/compare_setup.h"
#include "drivers/machine_info.h"
#include "problems/problem_registry.h"

namespace dlm {
namespace {

struct CompareFlags {
  std::string problem;
  std::string out = "results/compare";
  int repeats = 3;
  bool quick = false;
  bool no_plots = false;
  std::vector<std::string> params;
  std::string python = "/usr/bin/python3";
  double budget = 20.0;        // seconds: a run slower than this ends its method's sweep
  bool quiet = false;          // no progress on a terminal
  std::string rank_deficient;  // the dlm rows' rank-loss mode; empty: the problem's (SetupFor)
  std::vector<std::string> exclude;  // solver/formulation/method/knob labels not run
};

std::string Num(double v) {
  if (!std::isfinite(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string JsonNum(double v) { return std::isfinite(v) ? Num(v) : "null"; }

// "all" or the scored point's coordinates of x and y, e.g. "x0 x1" (A02's B0).
std::string ScoredCoordinates(const ProblemSetup& setup) {
  if (setup.point.empty()) return "all";
  std::string s;
  for (int i : setup.point) s += (s.empty() ? "x" : " x") + std::to_string(i);
  return s;
}

// One row: `repeats` timed runs (fewer when a run fails or takes a quarter of the budget), the
// median, fastest and slowest time, and the grid errors against the row's reference.
Row MeasureRow(const ProblemSetup& setup, const MethodSpec& spec, double knob, const Reference& ref,
               const CompareFlags& flags) {
  Row row;
  row.spec = spec;
  row.knob_value = knob;
  const bool cvode_row = spec.solver == "cvode-projection";
  row.reference = ref.exact ? "exact" : cvode_row ? "B:ida-ggl" : "A:cvode-projection";
  std::vector<double> walls;
  RunResult r;
  for (int k = 0; k < flags.repeats; ++k) {
    r = RunOnce(setup, spec, knob, ref.scales);
    walls.push_back(r.wall);
    if (!r.summary.ok() || r.wall > 0.25 * flags.budget) break;  // one timing is enough
  }
  std::sort(walls.begin(), walls.end());
  const size_t n = walls.size();
  row.wall = n % 2 ? walls[n / 2] : 0.5 * (walls[n / 2 - 1] + walls[n / 2]);
  row.wall_min = walls.front();
  row.wall_max = walls.back();
  row.integration_only = r.integration_only;
  row.repeats = static_cast<int>(n);
  row.summary = r.summary;
  row.jac_evals = r.jac_evals;
  if (r.summary.ok()) {
    const GridStates& g = cvode_row ? ref.b : ref.a;
    row.err_x = GridError(r.grid.x, g.x, r.grid.seen, !setup.point.empty());
    row.err_y = GridError(r.grid.y, g.y, r.grid.seen, !setup.point.empty());
    row.err_final_x =
        GridError({r.grid.x.back()}, {g.x.back()}, {r.grid.seen.back()}, !setup.point.empty());
  }
  return row;
}

void WriteRowsCsv(const ProblemSetup& setup, const std::vector<Row>& rows,
                  const std::string& path) {
  CsvFile csv(path);
  csv.WriteLine(
      "problem,solver,formulation,method,knob,knob_value,error_positions,error_velocities,"
      "max_abs_P,max_abs_V,wall_seconds,steps,rhs_evals,jac_evals,factorizations,status,message,"
      "rejected_steps,repeats,wall_min_seconds,t_end,reference,alpha,beta,wall_max_seconds,"
      "timing,error_max_positions_velocities,grid_points,ns_per_rhs,error_final_positions");
  for (const Row& r : rows) {
    const bool baum = r.spec.formulation == "baumgarte";
    const bool ran = r.repeats > 0;
    std::ostringstream l;
    l << setup.name << ',' << r.spec.solver << ',' << r.spec.formulation << ',' << r.spec.method
      << ',' << r.spec.knob << ',' << Num(r.knob_value) << ',' << Num(r.err_x) << ','
      << Num(r.err_y) << ',' << (ran ? Num(r.summary.max_abs_P) : "nan") << ','
      << (ran ? Num(r.summary.max_abs_V) : "nan") << ',' << Num(r.wall) << ',' << r.summary.steps
      << ',' << r.summary.rhs_evals << ',' << r.jac_evals << ',' << r.summary.factorizations << ','
      << (r.summary.ok()   ? "ok"
          : r.repeats == 0 ? "skipped"
                           : ToString(r.summary.status))
      << ',' << CsvQuote(r.summary.message) << ',' << r.summary.rejected_steps << ',' << r.repeats
      << ',' << Num(r.wall_min) << ',' << Num(setup.t_end) << ',' << r.reference << ','
      << (baum ? Num(setup.alpha) : "") << ',' << (baum ? Num(setup.beta) : "") << ','
      << Num(r.wall_max) << ',' << (r.integration_only ? "integration" : "whole-run") << ','
      << Num(r.err_xy()) << ',' << setup.grid_intervals + 1;
    // ns_per_rhs (dlm rows): wall_seconds (the integration only) over rhs_evals.
    const bool per_rhs = r.spec.solver == "dlm" && ran && r.summary.rhs_evals > 0;
    l << ',' << (per_rhs ? Num(1e9 * r.wall / static_cast<double>(r.summary.rhs_evals)) : "");
    l << ',' << Num(r.err_final_x);
    csv.WriteLine(l.str());
  }
  csv.Commit();
}

void WriteJson(const ProblemSetup& setup, const Reference& ref, const MachineInfo& machine,
               const CompareFlags& flags, const std::vector<Row>& rows, const std::string& path) {
  const std::string tmp = path + ".tmp";
  std::ofstream j(tmp);
  j << "{\n  \"problem\": " << JsonString(setup.name) << ",\n  \"parameters\": {";
  bool first = true;
  for (const auto& [k, v] : setup.params) {
    j << (first ? "" : ", ") << JsonString(k) << ": " << JsonNum(v);
    first = false;
  }
  j << "},\n  \"t_end\": " << JsonNum(setup.t_end)
    << ",\n  \"grid_points\": " << setup.grid_intervals + 1
    << ",\n  \"reference\": " << JsonString(ref.description)
    << ",\n  \"reference_agreement_positions\": " << JsonNum(ref.agreement_x)
    << ",\n  \"reference_agreement_velocities\": " << JsonNum(ref.agreement_y)
    << ",\n  \"baumgarte\": {\"alpha\": " << JsonNum(setup.alpha)
    << ", \"beta\": " << JsonNum(setup.beta) << "}"
    << ",\n  \"dlm_rank_deficient\": " << JsonString(ToString(setup.rank_deficient))
    << ",\n  \"scored_coordinates\": " << JsonString(ScoredCoordinates(setup))
    << ",\n  \"repeats\": " << flags.repeats
    << ",\n  \"quick\": " << (flags.quick ? "true" : "false")
    << ",\n  \"machine\": {\"cpu\": " << JsonString(machine.cpu) << ", \"cpus\": " << machine.cpus
    << ", \"load_average_at_start\": " << JsonString(machine.load)
    << ", \"compiler\": " << JsonString(machine.compiler)
    << ", \"build_flags\": " << JsonString(machine.build_flags)
    << ", \"sundials\": " << JsonString(machine.sundials)
    << ", \"simbody\": " << JsonString(machine.simbody) << "}"
    << ",\n  \"notes\": "
    << JsonString(
           "errors: max over the grid points of max_i |v_i - ref_i| / max(1, max_i |ref_i|); "
           "wall_seconds: median of `repeats` runs (wall_min/max_seconds the spread; one run "
           "when it took more than a quarter of the budget), the integration itself "
           "(RunSummary::wall_seconds) where the solver reports it (timing = integration), "
           "else the whole call (timing = whole-run); jac_evals: IDA and CVODE count Jacobian "
           "evaluations, the explicit dlm methods form C and factorise C M^-1 C^T in every RHS "
           "evaluation, so their jac_evals is the factorisation count; baselines set up by "
           "baseline_setup.h (comparisons/README.md): atol = rtol (positions), "
           "rtol*max|y| (velocities), rtol*max|lambda| (multipliers)")
    << ",\n  \"runs\": [\n";
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    j << "    {\"solver\": " << JsonString(r.spec.solver)
      << ", \"formulation\": " << JsonString(r.spec.formulation)
      << ", \"method\": " << JsonString(r.spec.method) << ", \"knob\": " << JsonString(r.spec.knob)
      << ", \"knob_value\": " << JsonNum(r.knob_value)
      << ", \"error_positions\": " << JsonNum(r.err_x)
      << ", \"error_velocities\": " << JsonNum(r.err_y)
      << ", \"error_final_positions\": " << JsonNum(r.err_final_x)
      << ", \"max_abs_P\": " << JsonNum(r.repeats ? r.summary.max_abs_P : NAN)
      << ", \"max_abs_V\": " << JsonNum(r.repeats ? r.summary.max_abs_V : NAN)
      << ", \"wall_seconds\": " << JsonNum(r.wall)
      << ", \"wall_min_seconds\": " << JsonNum(r.wall_min)
      << ", \"wall_max_seconds\": " << JsonNum(r.wall_max) << ", \"steps\": " << r.summary.steps
      << ", \"rhs_evals\": " << r.summary.rhs_evals << ", \"jac_evals\": " << r.jac_evals
      << ", \"factorizations\": " << r.summary.factorizations
      << ", \"rejected_steps\": " << r.summary.rejected_steps << ", \"repeats\": " << r.repeats
      << ", \"reference\": " << JsonString(r.reference) << ", \"status\": "
      << JsonString(r.summary.ok()   ? "ok"
                    : r.repeats == 0 ? "skipped"
                                     : ToString(r.summary.status))
      << ", \"message\": " << JsonString(r.summary.message) << "}"
      << (i + 1 < rows.size() ? "," : "") << "\n";
  }
  j << "  ]\n}\n";
  j.close();
  if (!j || std::rename(tmp.c_str(), path.c_str()) != 0) {
    throw Error(ReturnCode::kIllInput, "cannot write " + path);
  }
}

int Compare(const CompareFlags& flags) {
  if (flags.repeats < 1) throw Error(ReturnCode::kIllInput, "--repeats must be >= 1");
  FindProblem(flags.problem);  // throws, listing the problems, for an unknown name
  ParameterValues overrides;
  for (const std::string& p : flags.params) overrides.insert(ParseParam(p));
  ProblemSetup setup = SetupFor(flags.problem, overrides, flags.quick);
  if (!flags.rank_deficient.empty()) FromString(flags.rank_deficient, &setup.rank_deficient);
  MakeOutputDirectory(flags.out);
  const MachineInfo machine = GetMachineInfo();

  const std::vector<MethodSpec> methods = MethodsFor(setup);
  size_t total_rows = 0;
  for (const MethodSpec& spec : methods) total_rows += spec.values.size();
  ProgressReporter reporter("dlm compare", "rows", static_cast<double>(total_rows), flags.quiet);
  const bool progress = reporter.enabled();
  const Reference ref = MakeReference(setup, progress);
  std::vector<Row> rows;
  for (const MethodSpec& spec : methods) {
    bool skip_rest = false;
    const std::string label =
        spec.solver + "/" + spec.formulation + "/" + spec.method + "/" + spec.knob;
    const bool excluded =
        std::find(flags.exclude.begin(), flags.exclude.end(), label) != flags.exclude.end();
    for (double knob : spec.values) {
      Row row;
      if (excluded) {
        row.spec = spec;
        row.knob_value = knob;
        row.summary.status = ReturnCode::kRecoverable;
        row.summary.message = "skipped: excluded by --exclude " + label;
      } else if (skip_rest) {
        row.spec = spec;
        row.knob_value = knob;
        row.summary.status = ReturnCode::kRecoverable;
        row.summary.message = "skipped: a looser knob value took longer than the budget of " +
                              Num(flags.budget) + " s";
      } else {
        row = MeasureRow(setup, spec, knob, ref, flags);
        if (row.wall > flags.budget) skip_rest = true;
      }
      if (progress) {
        char line[256];
        std::snprintf(line, sizeof line, "%-16s %-10s %-28s %s=%-8.3g err %-10s wall %-10s %s",
                      spec.solver.c_str(), spec.formulation.c_str(), spec.method.c_str(),
                      spec.knob.c_str(), knob, Num(row.err_x).c_str(), Num(row.wall).c_str(),
                      ToString(row.summary.status));
        reporter.Print(line);
      }
      rows.push_back(row);
      reporter.Advance();
    }
  }
  reporter.Finish();

  const std::string base = flags.out + "/compare_" + setup.name;
  WriteRowsCsv(setup, rows, base + ".csv");
  WriteJson(setup, ref, machine, flags, rows, base + ".json");
  std::cout << "dlm compare: " << setup.name << " on [0, " << Num(setup.t_end) << "], "
            << rows.size() << " runs\nreference: " << ref.description
            << "\nBaumgarte gains: alpha = " << Num(setup.alpha) << ", beta = " << Num(setup.beta)
            << "\nmachine: " << machine.cpu << " (" << machine.cpus << " CPUs, load "
            << machine.load << " at the start); " << machine.compiler << "; " << machine.build_flags
            << "\n"
            << machine.sundials << "\n"
            << machine.simbody << "\n";
  WriteRatios(setup.name, RatioTables(rows), base + "_ratios.csv");
  const std::vector<PeerLine> peers = SimbodyRatioTables(rows);
  if (!peers.empty()) WriteSimbodyRatios(setup.name, peers, base + "_simbody.csv");
  if (setup.requirement > 0.0) {
    WriteRequirement(setup.name, rows, setup.requirement, base + "_requirement.csv");
  }
  std::cout << "wrote " << base << ".csv, " << base << "_ratios.csv and " << base << ".json\n";

  if (flags.no_plots) return kExitOk;
  const std::string command = "'" + flags.python + "' '" + PlotScriptDir() + "/plot_compare.py' '" +
                              base + ".csv' '" + flags.out + "'";
  const int status = std::system(command.c_str());
  if (status != 0) {
    std::cerr << "dlm compare: the plot script failed (" << command
              << "); the CSV and JSON files are complete. Is python3-matplotlib installed?\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace

CommandFn AddCompareCommand(CLI::App& app) {
  auto flags = std::make_shared<CompareFlags>();
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Work-precision comparison of dlm with the classical and Baumgarte multipliers, CVODE "
      "with projection (methods bdf-newton, bdf-fixed-point) and IDA (index 3, index 2, GGL, "
      "each with the error weights bdf = IDA's defaults, bdf-scaled-algebraic = the "
      "multipliers' atol times their size, bdf-loose-algebraic = a large atol on mu for GGL, on "
      "lambda otherwise, bdf-h-scaled = the multipliers' weights times h) "
      "on one problem, tolerances 3 per decade; the ratio tables read each row's lower "
      "envelope: CSV, JSON and PNG");
  cmd->add_option("--problem", flags->problem,
                  "Problem name (pendulum, andrews, caraxis, chain, n-four-bar)")
      ->required();
  cmd->add_option("--out", flags->out, "Directory for the CSV, JSON and PNG files")
      ->capture_default_str();
  cmd->add_option("--repeats", flags->repeats, "Timed repeats per run (the median is reported)")
      ->capture_default_str();
  cmd->add_flag("--quick", flags->quick,
                "A reduced sweep (every third step, every ninth tolerance; for tests)");
  cmd->add_option("--param", flags->params,
                  "Problem parameter NAME=VALUE (repeatable; chain defaults to links=100)");
  cmd->add_option("--budget", flags->budget,
                  "Seconds: a run slower than this skips its method's tighter knob values")
      ->capture_default_str();
  cmd->add_flag("--no-plots", flags->no_plots, "Write the CSV and JSON files only");
  cmd->add_option("--rank-deficient", flags->rank_deficient,
                  "The dlm rows' multipliers at rank loss (as dlm run; default error, "
                  "least-squares for n-four-bar with flat=1)")
      ->check(CLI::IsMember(RankDeficientNames()));
  cmd->add_option("--exclude", flags->exclude,
                  "A method not to run, SOLVER/FORMULATION/METHOD/KNOB as in the ratio tables "
                  "(e.g. dlm/discrete/cvode-adams/rtol; repeatable): its rows say skipped");
  cmd->add_flag("--quiet", flags->quiet, "No progress on a terminal");
  cmd->add_option("--python", flags->python, "Python with matplotlib, for the figures")
      ->capture_default_str();
  return [flags] { return Compare(*flags); };
}

}  // namespace dlm
