// dlm compare: work-precision comparison of dlm (discrete multiplier with several ERK tables,
// fixed and adaptive steps, CVODE Adams), the classical and Baumgarte multipliers, and the
// baselines CVODE with projection and IDA (index 3, index 2, GGL) on one benchmark problem.
//
// For every method its knob (the step h, or rtol) is swept from loose to tight; each run is
// timed (median wall time of --repeats runs, std::chrono::steady_clock) and its state at t_end
// is compared with a reference that is never the method under test:
//   pendulum:               the exact libration (PendulumExact, Boost.Math elliptic functions);
//   andrews, caraxis, chain: reference A = cvode-projection at rtol 1e-12 for the dlm and IDA
//                           rows, reference B = ida-ggl at rtol 1e-11 for the cvode-projection
//                           rows; |A − B| is printed as the references' own accuracy.
// error = max_i |x_i − x_ref,i| / max(1, max_i |x_ref,i|) (positions; likewise velocities).
// Results: DIR/compare_<problem>.csv and .json, and the PNGs of plots/plot_compare.py.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

#include "baselines/cvode_projection.h"
#include "baselines/ida_baseline.h"
#include "dlm/error.h"
#include "drivers/commands.h"
#include "drivers/progress.h"
#include "drivers/csv_file.h"
#include "drivers/param_parse.h"
#include "drivers/simulation.h"
#include "drivers/text_escape.h"
#include "problems/pendulum_exact.h"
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
  double budget = 20.0;  // seconds: a run slower than this ends its method's sweep
  bool quiet = false;    // no progress on a terminal
};

// One method of the comparison and its knob sweep.
struct MethodSpec {
  std::string solver;       // dlm, cvode-projection, ida-index3, ida-index2, ida-ggl
  std::string formulation;  // discrete, classical, baumgarte; index3, index2, ggl; projection
  std::string method;       // ERK table, cvode-adams, or bdf
  std::string knob;         // "h" (fixed steps) or "rtol"
  std::vector<double> values;
};

// Per-problem settings: the interval, the sweeps and the Baumgarte gains.
struct ProblemSetup {
  std::string name;
  ParameterValues params;
  double t_end = 1.0;
  std::vector<double> hs;     // fixed steps, loose to tight (t_end / h whole)
  std::vector<double> rtols;  // tolerances of dlm's adaptive modes, loose to tight
  std::vector<double> base_rtols;  // tolerances of the BDF baselines (their error per tolerance
                                   // is larger, so the sweep goes further)
  double alpha = 0.0, beta = 0.0;
  std::string ida_linear_solver = "dense";
  std::string interval_note;
};

// Magnitudes from the reference run, for the absolute tolerances of the baselines.
struct Scales {
  double x = 1.0, y = 1.0, lambda = 1.0;
};

struct Reference {
  std::string description;  // stated in the outputs
  Vector xa, ya;            // reference for dlm and IDA rows
  Vector xb, yb;            // reference for cvode-projection rows
  double agreement_x = 0.0, agreement_y = 0.0;  // relative difference of A and B
  Scales scales;
};

struct RunResult {
  RunSummary summary;
  bool have_end = false;
  Vector x, y;
  long jac_evals = 0;
  double wall = 0.0;
  Scales seen;  // max |x|, |y|, |λ| over the outputs
};

struct Row {
  MethodSpec spec;
  double knob_value = 0.0;
  double err_x = NAN, err_y = NAN;
  RunSummary summary;
  double wall = NAN;
  double wall_min = NAN;  // fastest repeat: robust against a loaded machine
  long jac_evals = 0;
  int repeats = 0;
  std::string reference;
};

std::vector<double> Geometric(double loose, double tight, int per_decade) {
  std::vector<double> v;
  const double decades = std::log10(loose / tight);
  const int n = static_cast<int>(std::lround(decades * per_decade));
  for (int i = 0; i <= n; ++i) v.push_back(loose * std::pow(10.0, -static_cast<double>(i) / per_decade));
  return v;
}

ProblemSetup SetupFor(const std::string& name, const ParameterValues& overrides, bool quick) {
  ProblemSetup s;
  s.name = name;
  s.params = overrides;
  if (name == "pendulum") {
    s.t_end = 10.0;
    s.hs = {0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001};
    s.rtols = Geometric(1e-3, 1e-11, 1);
    s.alpha = s.beta = 5.0;  // ω0 = 3.1 rad/s; β h ≤ 0.5 over the sweep
  } else if (name == "andrews") {
    s.t_end = 0.03;
    s.hs = {1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5};
    s.rtols = Geometric(1e-3, 1e-11, 1);
    s.alpha = s.beta = 1000.0;  // the motion's time scale ~1e-3 s; β h ≤ 1 over the sweep
  } else if (name == "caraxis") {
    s.t_end = 3.0;
    s.hs = {0.05, 0.02, 0.01, 5e-3, 2e-3, 1e-3, 5e-4};
    s.rtols = Geometric(1e-3, 1e-11, 1);
    s.alpha = s.beta = 20.0;  // springs near 45 rad/s; β h ≤ 1 over the sweep
  } else if (name == "chain") {
    if (!s.params.count("links")) s.params["links"] = 100;
    s.t_end = 2.0;
    s.hs = {1e-2, 5e-3, 2e-3, 1e-3, 5e-4, 2e-4};
    s.rtols = Geometric(1e-3, 1e-10, 1);
    s.base_rtols = Geometric(1e-3, 1e-11, 1);
    s.alpha = s.beta = 20.0;
    s.ida_linear_solver = "klu";
  } else {
    // Any other mechanical problem: a generic sweep on [0, 1].
    s.t_end = 1.0;
    s.hs = {0.01, 5e-3, 2e-3, 1e-3, 5e-4};
    s.rtols = Geometric(1e-3, 1e-10, 1);
    s.alpha = s.beta = 10.0;
  }
  if (s.base_rtols.empty()) s.base_rtols = Geometric(1e-3, 1e-12, 1);
  if (quick) {
    auto thin = [](std::vector<double> v) {
      std::vector<double> r;
      for (size_t i = 0; i < v.size(); i += 3) r.push_back(v[i]);
      return r;
    };
    s.hs = thin(s.hs);
    s.rtols = thin(s.rtols);
    s.base_rtols = thin(s.base_rtols);
  }
  return s;
}

std::vector<MethodSpec> MethodsFor(const ProblemSetup& s) {
  std::vector<MethodSpec> m;
  const std::vector<std::string> fixed = {"rk4", "ARKODE_DORMAND_PRINCE_7_4_5",
                                          "ARKODE_VERNER_8_5_6"};
  const std::vector<std::string> adaptive = {"merson", "ARKODE_DORMAND_PRINCE_7_4_5",
                                             "ARKODE_VERNER_8_5_6"};
  for (const std::string& t : fixed) m.push_back({"dlm", "discrete", t, "h", s.hs});
  for (const std::string& t : adaptive) m.push_back({"dlm", "discrete", t, "rtol", s.rtols});
  m.push_back({"dlm", "discrete", kCvodeAdamsMethod, "rtol", s.rtols});
  for (const char* f : {"classical", "baumgarte"}) {
    m.push_back({"dlm", f, "rk4", "h", s.hs});
    m.push_back({"dlm", f, "ARKODE_DORMAND_PRINCE_7_4_5", "rtol", s.rtols});
  }
  m.push_back({"cvode-projection", "projection", "bdf", "rtol", s.base_rtols});
  m.push_back({"ida-index3", "index3", "bdf", "rtol", s.base_rtols});
  m.push_back({"ida-index2", "index2", "bdf", "rtol", s.base_rtols});
  m.push_back({"ida-ggl", "ggl", "bdf", "rtol", s.base_rtols});
  return m;
}

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

void Track(Scales* s, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda) {
  if (x.size()) s->x = std::max(s->x, x.cwiseAbs().maxCoeff());
  if (y.size()) s->y = std::max(s->y, y.cwiseAbs().maxCoeff());
  if (lambda.size()) s->lambda = std::max(s->lambda, lambda.cwiseAbs().maxCoeff());
}

// The tuned baseline options (documented in comparisons/README.md).
IdaOptions IdaFor(const std::string& solver, double rtol, const Scales& sc,
                  const ProblemSetup& setup) {
  IdaOptions o;
  FromString(solver, &o.formulation);
  o.rtol = rtol;
  o.atol = rtol;                         // positions and velocities are O(1) or measured relative
  o.multiplier_atol = rtol * sc.lambda;  // the multipliers' own scale (Newton test only)
  o.suppress_alg = true;                 // multipliers out of the error test
  o.exclude_index3_velocities = true;    // index 3: velocities out of it too
  o.scale_by_step = true;                // h-scaled weights of the higher-index variables
  o.linear_solver = setup.ida_linear_solver;
  return o;
}

CvodeProjectionOptions CvodeFor(double rtol, const Scales& sc) {
  CvodeProjectionOptions o;
  o.rtol = rtol;
  o.atol = rtol;
  o.atol_velocity = rtol * sc.y;  // velocities in their own units
  return o;
}

// One run at one knob value; `output_every` = t_end gives records at 0 and t_end only.
RunResult RunOnce(const ProblemSetup& setup, const MethodSpec& spec, double knob,
                  const Scales& scales, double output_every, double tight_atol = 0.0) {
  RunResult r;
  const double t_end = setup.t_end;
  auto at_end = [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda) {
    Track(&r.seen, x, y, lambda);
    if (std::abs(t - t_end) <= 1e-12 * t_end) {
      r.have_end = true;
      r.x = x;
      r.y = y;
    }
  };
  const auto start = std::chrono::steady_clock::now();
  try {
    if (spec.solver == "dlm") {
      SimulationRequest q;
      q.solver = "dlm";
      q.problem = setup.name;
      q.parameters = setup.params;
      FromString(spec.formulation, &q.multipliers.formulation);
      if (q.multipliers.formulation == Formulation::kBaumgarte) {
        q.multipliers.alpha = setup.alpha;
        q.multipliers.beta = setup.beta;
      }
      q.stepping.method = spec.method;
      if (spec.knob == "h") {
        q.stepping.h = knob;
      } else {
        q.stepping.h = 0.0;  // error control
        q.rtol = knob;
        q.atol = knob;
      }
      q.t_end = t_end;
      q.output_every = output_every;
      r.summary = Simulate(q, [&](const OutputRecord& rec) { at_end(rec.t, rec.x, rec.y, rec.lambda); });
      // Explicit stepping forms and factorises C M⁻¹ Cᵀ (with C) in every RHS evaluation: the
      // factorisations stand in for Jacobian evaluations.
      r.jac_evals = r.summary.factorizations;
    } else {
      const ProblemInstance problem = MakeProblem(FindProblem(setup.name), setup.params);
      if (!problem.is_mechanical()) {
        throw Error(ReturnCode::kIllInput, "the baselines take mechanical problems only");
      }
      if (spec.solver == "cvode-projection") {
        CvodeProjectionOptions o = CvodeFor(knob, scales);
        if (tight_atol > 0) o.atol = o.atol_velocity = tight_atol;
        CvodeProjection solver(*problem.mechanical, o);
        r.summary = solver.Run(0.0, problem.x0, problem.y0, t_end, output_every, at_end);
        r.jac_evals = solver.stats().jacobian_evals;
      } else {
        IdaOptions o = IdaFor(spec.solver, knob, scales, setup);
        if (tight_atol > 0) o.atol = tight_atol;
        IdaBaseline solver(*problem.mechanical, o);
        r.summary = solver.Run(0.0, problem.x0, problem.y0, t_end, output_every,
                               [&](double t, ConstVectorRef x, ConstVectorRef y,
                                   ConstVectorRef lambda, ConstVectorRef) { at_end(t, x, y, lambda); });
        r.jac_evals = solver.stats().jacobian_evals;
      }
    }
  } catch (const Error& e) {
    r.summary = RunSummary();
    r.summary.status = e.code();
    r.summary.message = e.what();
  } catch (const std::exception& e) {
    r.summary = RunSummary();
    r.summary.status = ReturnCode::kInternal;
    r.summary.message = e.what();
  }
  r.wall = Seconds(start, std::chrono::steady_clock::now());
  if (r.summary.ok() && !r.have_end) {
    r.summary.status = ReturnCode::kIntegratorFailure;
    r.summary.message = "the run ended without an output at t_end";
  }
  return r;
}

double RelativeError(const Vector& v, const Vector& ref) {
  if (v.size() != ref.size() || ref.size() == 0) return NAN;
  const double e = (v - ref).cwiseAbs().maxCoeff() / std::max(1.0, ref.cwiseAbs().maxCoeff());
  return std::isfinite(e) ? e : NAN;
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string JsonNum(double v) { return std::isfinite(v) ? Num(v) : "null"; }

Reference MakeReference(const ProblemSetup& setup, bool progress) {
  Reference ref;
  const ProblemInstance problem = MakeProblem(FindProblem(setup.name), setup.params);
  if (!problem.is_mechanical()) {
    throw Error(ReturnCode::kIllInput, "dlm compare: --problem " + setup.name +
                                           " is not a mechanical problem");
  }
  const double out_every = setup.t_end / 100;
  if (setup.name == "pendulum") {
    const ParameterValues& p = setup.params;
    auto get = [&](const char* k, double d) { return p.count(k) ? p.at(k) : d; };
    const PendulumExact exact(get("g", 9.8), get("l", 1.0), problem.x0, problem.y0);
    const PendulumExactState s = exact.At(setup.t_end);
    ref.xa = ref.xb = s.x;
    ref.ya = ref.yb = s.y;
    std::ostringstream os;
    os << "exact libration at t_end = " << setup.t_end
       << " (PendulumExact, Jacobi elliptic functions of Boost.Math), for every row";
    ref.description = os.str();
    // Scales for the baselines' tolerances from one loose run.
    const RunResult probe = RunOnce(setup, {"ida-ggl", "ggl", "bdf", "rtol", {}}, 1e-6, Scales(),
                                    out_every);
    ref.scales = probe.seen;
    return ref;
  }
  if (progress) std::cerr << "dlm compare: reference A (cvode-projection, rtol 1e-12)\n";
  const RunResult a = RunOnce(setup, {"cvode-projection", "projection", "bdf", "rtol", {}}, 1e-12,
                              Scales(), out_every, 1e-14);
  if (!a.summary.ok()) {
    throw Error(a.summary.status, "reference A (cvode-projection, rtol 1e-12) failed: " +
                                      a.summary.message);
  }
  if (progress) std::cerr << "dlm compare: reference B (ida-ggl, rtol 1e-11)\n";
  RunResult b = RunOnce(setup, {"ida-ggl", "ggl", "bdf", "rtol", {}}, 1e-11, a.seen, out_every,
                        1e-13);
  std::string b_desc = "ida-ggl at rtol 1e-11, atol 1e-13";
  if (!b.summary.ok()) {
    b = RunOnce(setup, {"ida-ggl", "ggl", "bdf", "rtol", {}}, 1e-10, a.seen, out_every, 1e-12);
    b_desc = "ida-ggl at rtol 1e-10, atol 1e-12 (rtol 1e-11 failed)";
    if (!b.summary.ok()) {
      throw Error(b.summary.status, "reference B (ida-ggl) failed: " + b.summary.message);
    }
  }
  ref.xa = a.x;
  ref.ya = a.y;
  ref.xb = b.x;
  ref.yb = b.y;
  ref.agreement_x = RelativeError(b.x, a.x);
  ref.agreement_y = RelativeError(b.y, a.y);
  ref.scales = a.seen;
  std::ostringstream os;
  os << "A = cvode-projection at rtol 1e-12, atol 1e-14 (" << a.summary.steps << " steps, "
     << Num(a.wall) << " s) for the dlm and IDA rows; B = " << b_desc << " (" << b.summary.steps
     << " steps, " << Num(b.wall) << " s) for the cvode-projection rows; |A - B| relative: "
     << "positions " << Num(ref.agreement_x) << ", velocities " << Num(ref.agreement_y)
     << " (the references' own accuracy)";
  ref.description = os.str();
  return ref;
}

int Compare(const CompareFlags& flags) {
  if (flags.repeats < 1) throw Error(ReturnCode::kIllInput, "--repeats must be >= 1");
  FindProblem(flags.problem);  // throws, listing the problems, for an unknown name
  ParameterValues overrides;
  for (const std::string& p : flags.params) overrides.insert(ParseParam(p));
  const ProblemSetup setup = SetupFor(flags.problem, overrides, flags.quick);
  MakeOutputDirectory(flags.out);

  const std::vector<MethodSpec> methods = MethodsFor(setup);
  size_t total_rows = 0;
  for (const MethodSpec& spec : methods) total_rows += spec.values.size();
  ProgressReporter reporter("dlm compare", "rows", static_cast<double>(total_rows), flags.quiet);
  const bool progress = reporter.enabled();
  const Reference ref = MakeReference(setup, progress);
  std::vector<Row> rows;
  for (const MethodSpec& spec : methods) {
    bool skip_rest = false;
    for (double knob : spec.values) {
      Row row;
      row.spec = spec;
      row.knob_value = knob;
      const bool cvode_row = spec.solver == "cvode-projection";
      row.reference = setup.name == "pendulum" ? "exact" : cvode_row ? "B:ida-ggl" : "A:cvode-projection";
      if (skip_rest) {
        row.summary.status = ReturnCode::kRecoverable;
        row.summary.message = "skipped: a looser knob value took longer than the budget of " +
                              Num(flags.budget) + " s";
        rows.push_back(row);
        reporter.Advance();
        continue;
      }
      std::vector<double> walls;
      RunResult r;
      for (int k = 0; k < flags.repeats; ++k) {
        r = RunOnce(setup, spec, knob, ref.scales, setup.t_end);
        walls.push_back(r.wall);
        if (!r.summary.ok() || r.wall > 0.25 * flags.budget) break;  // one timing is enough
      }
      std::sort(walls.begin(), walls.end());
      row.wall = walls[walls.size() / 2];
      if (walls.size() % 2 == 0) row.wall = 0.5 * (walls[walls.size() / 2 - 1] + walls[walls.size() / 2]);
      row.wall_min = walls.front();
      row.repeats = static_cast<int>(walls.size());
      row.summary = r.summary;
      row.jac_evals = r.jac_evals;
      if (r.summary.ok()) {
        row.err_x = RelativeError(r.x, cvode_row ? ref.xb : ref.xa);
        row.err_y = RelativeError(r.y, cvode_row ? ref.yb : ref.ya);
      }
      if (r.wall > flags.budget) skip_rest = true;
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

  // CSV.
  const std::string base = flags.out + "/compare_" + setup.name;
  CsvFile csv(base + ".csv");
  csv.WriteLine(
      "problem,solver,formulation,method,knob,knob_value,error_positions,error_velocities,"
      "max_abs_P,max_abs_V,wall_seconds,steps,rhs_evals,jac_evals,factorizations,status,message,"
      "rejected_steps,repeats,wall_min_seconds,t_end,reference,alpha,beta,ns_per_rhs");
  for (const Row& r : rows) {
    const bool baum = r.spec.formulation == "baumgarte";
    const bool ran = r.repeats > 0;
    std::ostringstream l;
    l << setup.name << ',' << r.spec.solver << ',' << r.spec.formulation << ',' << r.spec.method
      << ',' << r.spec.knob << ',' << Num(r.knob_value) << ',' << Num(r.err_x) << ','
      << Num(r.err_y) << ',' << (ran ? Num(r.summary.max_abs_P) : "nan") << ','
      << (ran ? Num(r.summary.max_abs_V) : "nan") << ',' << Num(r.wall) << ',' << r.summary.steps
      << ',' << r.summary.rhs_evals << ',' << r.jac_evals << ',' << r.summary.factorizations << ','
      << (r.summary.ok() ? "ok" : r.repeats == 0 ? "skipped" : ToString(r.summary.status)) << ','
      << CsvQuote(r.summary.message) << ',' << r.summary.rejected_steps << ',' << r.repeats << ','
      << Num(r.wall_min) << ',' << Num(setup.t_end) << ',' << r.reference << ',' << (baum ? Num(setup.alpha) : "") << ','
      << (baum ? Num(setup.beta) : "");
    // ns_per_rhs (dlm rows): wall_seconds over rhs_evals, the whole run's cost per evaluation.
    const bool per_rhs = r.spec.solver == "dlm" && ran && r.summary.rhs_evals > 0;
    l << ',' << (per_rhs ? Num(1e9 * r.wall / static_cast<double>(r.summary.rhs_evals)) : "");
    csv.WriteLine(l.str());
  }
  csv.Commit();

  // JSON.
  {
    const std::string path = base + ".json";
    const std::string tmp = path + ".tmp";
    std::ofstream j(tmp);
    j << "{\n  \"problem\": " << JsonString(setup.name) << ",\n  \"parameters\": {";
    bool first = true;
    for (const auto& [k, v] : setup.params) {
      j << (first ? "" : ", ") << JsonString(k) << ": " << JsonNum(v);
      first = false;
    }
    j << "},\n  \"t_end\": " << JsonNum(setup.t_end) << ",\n  \"reference\": "
      << JsonString(ref.description) << ",\n  \"reference_agreement_positions\": "
      << JsonNum(ref.agreement_x) << ",\n  \"reference_agreement_velocities\": "
      << JsonNum(ref.agreement_y) << ",\n  \"baumgarte\": {\"alpha\": " << JsonNum(setup.alpha)
      << ", \"beta\": " << JsonNum(setup.beta) << "},\n  \"repeats\": " << flags.repeats
      << ",\n  \"quick\": " << (flags.quick ? "true" : "false")
      << ",\n  \"notes\": " << JsonString(
             "wall_seconds is the median of `repeats` runs (steady_clock, one run when it took "
             "more than a quarter of the budget); jac_evals: IDA and CVODE count Jacobian "
             "evaluations, the explicit dlm methods form C and factorise C M^-1 C^T in every RHS "
             "evaluation, so their jac_evals is the factorisation count; baseline tolerances: "
             "atol = rtol (positions), rtol*max|y| (CVODE velocities), rtol*max|lambda| "
             "(IDA multipliers, suppressed from the error test)")
      << ",\n  \"runs\": [\n";
    for (size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      j << "    {\"solver\": " << JsonString(r.spec.solver) << ", \"formulation\": "
        << JsonString(r.spec.formulation) << ", \"method\": " << JsonString(r.spec.method)
        << ", \"knob\": " << JsonString(r.spec.knob) << ", \"knob_value\": "
        << JsonNum(r.knob_value) << ", \"error_positions\": " << JsonNum(r.err_x)
        << ", \"error_velocities\": " << JsonNum(r.err_y) << ", \"max_abs_P\": "
        << JsonNum(r.repeats ? r.summary.max_abs_P : NAN) << ", \"max_abs_V\": "
        << JsonNum(r.repeats ? r.summary.max_abs_V : NAN) << ", \"wall_seconds\": "
        << JsonNum(r.wall) << ", \"wall_min_seconds\": " << JsonNum(r.wall_min)
        << ", \"steps\": " << r.summary.steps << ", \"rhs_evals\": "
        << r.summary.rhs_evals << ", \"jac_evals\": " << r.jac_evals << ", \"factorizations\": "
        << r.summary.factorizations << ", \"rejected_steps\": " << r.summary.rejected_steps
        << ", \"repeats\": " << r.repeats << ", \"reference\": " << JsonString(r.reference)
        << ", \"status\": "
        << JsonString(r.summary.ok() ? "ok" : r.repeats == 0 ? "skipped" : ToString(r.summary.status))
        << ", \"message\": " << JsonString(r.summary.message) << "}"
        << (i + 1 < rows.size() ? "," : "") << "\n";
    }
    j << "  ]\n}\n";
    j.close();
    if (!j || std::rename(tmp.c_str(), path.c_str()) != 0) {
      throw Error(ReturnCode::kIllInput, "cannot write " + path);
    }
  }

  std::cout << "dlm compare: " << setup.name << " on [0, " << Num(setup.t_end) << "], "
            << rows.size() << " runs\nreference: " << ref.description << "\nBaumgarte gains: alpha = "
            << Num(setup.alpha) << ", beta = " << Num(setup.beta) << "\nwrote " << base
            << ".csv and " << base << ".json\n";

  if (flags.no_plots) return kExitOk;
  const std::string command = "'" + flags.python + "' '" + DLM_PLOT_DIR + "/plot_compare.py' '" +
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
      "with projection and IDA (index 3, index 2, GGL) on one problem: CSV, JSON and PNG");
  cmd->add_option("--problem", flags->problem, "Problem name (pendulum, andrews, caraxis, chain)")
      ->required();
  cmd->add_option("--out", flags->out, "Directory for the CSV, JSON and PNG files")
      ->capture_default_str();
  cmd->add_option("--repeats", flags->repeats, "Timed repeats per run (the median is reported)")
      ->capture_default_str();
  cmd->add_flag("--quick", flags->quick, "A reduced sweep (every third knob value; for tests)");
  cmd->add_option("--param", flags->params,
                  "Problem parameter NAME=VALUE (repeatable; chain defaults to links=100)");
  cmd->add_option("--budget", flags->budget,
                  "Seconds: a run slower than this skips its method's tighter knob values")
      ->capture_default_str();
  cmd->add_flag("--no-plots", flags->no_plots, "Write the CSV and JSON files only");
  cmd->add_flag("--quiet", flags->quiet, "No progress on a terminal");
  cmd->add_option("--python", flags->python, "Python with matplotlib, for the figures")
      ->capture_default_str();
  return [flags] { return Compare(*flags); };
}

}  // namespace dlm
