// SPDX-License-Identifier: BSD-3-Clause
// Runs and references of `dlm compare` (compare_runs.h).
#include "drivers/compare_runs.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <sstream>

#include "baselines/baseline_setup.h"
#include "baselines/cvode_projection.h"
#include "baselines/erk_projection.h"
#include "baselines/ida_baseline.h"
#include "baselines/simbody_stepper.h"
#include "dlm/error.h"
#include "drivers/simulation.h"
#include "problems/n_four_bar.h"
#include "problems/pendulum_exact.h"
#include "problems/problem_registry.h"

namespace dlm {
namespace {

void Track(Scales* s, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda) {
  if (x.size()) s->x = std::max(s->x, x.cwiseAbs().maxCoeff());
  if (y.size()) s->y = std::max(s->y, y.cwiseAbs().maxCoeff());
  if (lambda.size()) s->lambda = std::max(s->lambda, lambda.cwiseAbs().maxCoeff());
}

std::string Num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

// The baselines' tolerances at one knob value (baseline_setup.h), from the reference's scales.
BaselineTolerances TolerancesFor(double rtol, const Scales& sc, double tight_atol) {
  BaselineTolerances t;
  t.rtol = rtol;
  t.atol = tight_atol > 0.0 ? tight_atol : rtol;  // positions O(1) or measured relative
  t.velocity_scale = tight_atol > 0.0 ? 1.0 : sc.y;
  t.multiplier_scale = sc.lambda;
  return t;
}

// A dlm row through Simulate, as `dlm run` performs it.
RunSummary RunDlm(const ProblemSetup& setup, const MethodSpec& spec, double knob,
                  const RecordFn& record) {
  SimulationRequest q;
  q.solver = "dlm";
  q.problem = setup.name;
  q.parameters = setup.params;
  FromString(spec.formulation, &q.multipliers.formulation);
  q.multipliers.rank_deficient = setup.rank_deficient;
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
  q.t_end = setup.t_end;
  q.output_every = setup.grid();
  return Simulate(q, record);
}

// A Simbody row through Simulate, as `dlm run --solver simbody-*` performs it: accuracy and
// constraint tolerance from the knob (simbody_stepper.h).
RunSummary RunSimbody(const ProblemSetup& setup, const MethodSpec& spec, double knob,
                      const RecordFn& record) {
  SimulationRequest q;
  q.solver = spec.solver;
  q.simbody_integrator = spec.method;
  q.problem = setup.name;
  q.parameters = setup.params;
  q.rtol = knob;
  q.t_end = setup.t_end;
  q.output_every = setup.grid();
  return Simulate(q, record);
}

}  // namespace

RunResult RunOnce(const ProblemSetup& setup, const MethodSpec& spec, double knob,
                  const Scales& scales, double tight_atol) {
  RunResult r;
  const int n_grid = setup.grid_intervals;
  r.grid.x.assign(n_grid + 1, Vector());
  r.grid.y.assign(n_grid + 1, Vector());
  r.grid.seen.assign(n_grid + 1, 0);
  auto at_output = [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda) {
    Track(&r.seen, x, y, lambda);
    const double k_real = t / setup.grid();
    const long k = std::lround(k_real);
    if (k < 0 || k > n_grid || std::abs(k_real - k) > 1e-9 * std::max(1.0, k_real)) return;
    r.grid.x[k] = setup.Scored(x);
    r.grid.y[k] = setup.Scored(y);
    r.grid.seen[k] = 1;
  };
  const auto start = std::chrono::steady_clock::now();
  try {
    if (spec.solver == "dlm") {
      r.summary = RunDlm(setup, spec, knob, [&](const OutputRecord& rec) {
        at_output(rec.t, rec.x, rec.y, rec.lambda);
      });
      // Explicit stepping forms and factorises C M⁻¹ Cᵀ (with C) in every RHS evaluation: the
      // factorisations stand in for Jacobian evaluations.
      r.jac_evals = r.summary.factorizations;
    } else if (IsSimbodySolver(spec.solver)) {
      r.summary = RunSimbody(setup, spec, knob, [&](const OutputRecord& rec) {
        at_output(rec.t, rec.x, rec.y, rec.lambda);
      });
    } else {
      const ProblemInstance problem = MakeProblem(FindProblem(setup.name), setup.params);
      if (!problem.is_mechanical()) {
        throw Error(ReturnCode::kIllInput, "the baselines take mechanical problems only");
      }
      const MechanicalSystem& system = *problem.mechanical;
      const BaselineTolerances tol = TolerancesFor(knob, scales, tight_atol);
      if (spec.solver == "erk-projection") {
        ErkProjectionOptions o;
        o.method = spec.method;
        o.h = spec.knob == "h" ? knob : 0.0;
        o.rtol = o.atol = knob;  // as dlm's adaptive rows
        ErkProjection solver(system, o);
        r.summary = solver.Run(0.0, problem.x0, problem.y0, setup.t_end, setup.grid(), at_output);
        r.jac_evals = r.summary.factorizations;
        const ErkProjectionStats& s = solver.stats();
        if (r.summary.ok() && s.extra_rhs_evals > 0) {
          r.summary.message = "extra_rhs_evals " + std::to_string(s.extra_rhs_evals) +
                              " (fresh stage 0 of the FSAL table after each projection)";
        }
      } else if (spec.solver == "cvode-projection") {
        const CvodeIteration iteration = spec.method == "bdf-fixed-point"
                                             ? CvodeIteration::kFixedPoint
                                             : CvodeIteration::kNewton;
        CvodeProjection solver(system, ExpertCvodeProjectionOptions(system, tol, iteration));
        r.summary = solver.Run(0.0, problem.x0, problem.y0, setup.t_end, setup.grid(), at_output);
        r.jac_evals = solver.stats().jacobian_evals;
      } else {
        IdaFormulation formulation = IdaFormulation::kGgl;
        IdaWeights weights = IdaWeights::kDefault;
        if (!FromString(spec.solver, &formulation) || !FromMethodName(spec.method, &weights)) {
          throw Error(ReturnCode::kIllInput,
                      "unknown IDA row " + spec.solver + "/" + spec.method + " (baseline_setup.h)");
        }
        IdaBaseline solver(system, ExpertIdaOptions(system, formulation, tol,
                                                    BaselineLinearSolver::kAuto, weights));
        r.summary =
            solver.Run(0.0, problem.x0, problem.y0, setup.t_end, setup.grid(),
                       [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef lambda,
                           ConstVectorRef) { at_output(t, x, y, lambda); });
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
  const double whole =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Every row is timed by its run's own RunSummary::wall_seconds (RunClock: the integration
  // only, set-up and outputs excluded) — dlm's steppers and the baselines alike; the whole call
  // only for a run that failed before its stepper reported.
  if (spec.solver == "dlm" && r.summary.ok() && !(r.summary.wall_seconds > 0.0)) {
    r.summary.status = ReturnCode::kInternal;
    r.summary.message = "the dlm stepper reported no wall_seconds (RunClock)";
  }
  r.integration_only = r.summary.wall_seconds > 0.0;
  r.wall = r.integration_only ? r.summary.wall_seconds : whole;
  if (r.summary.ok() && !r.grid.seen[n_grid]) {
    r.summary.status = ReturnCode::kIntegratorFailure;
    r.summary.message = "the run ended without an output at t_end";
  }
  return r;
}

double GridError(const std::vector<Vector>& v, const std::vector<Vector>& ref,
                 const std::vector<char>& seen, bool euclidean) {
  double worst = 0.0;
  for (size_t k = 0; k < ref.size(); ++k) {
    if (k >= v.size() || !seen[k] || v[k].size() != ref[k].size() || ref[k].size() == 0) {
      return NAN;
    }
    const double e = euclidean ? (v[k] - ref[k]).norm() / std::max(1.0, ref[k].norm())
                               : (v[k] - ref[k]).cwiseAbs().maxCoeff() /
                                     std::max(1.0, ref[k].cwiseAbs().maxCoeff());
    if (!std::isfinite(e)) return NAN;
    worst = std::max(worst, e);
  }
  return worst;
}

namespace {

// An exact solution `state(t, x, y)` (full x, y) on the grid for every row, described by
// `what`; the scales from one loose IDA run, or a dlm rk4 run where IDA fails (A02's flat start).
Reference ExactReference(const ProblemSetup& setup, const std::string& what,
                         const std::function<void(double, Vector*, Vector*)>& state) {
  Reference ref;
  ref.exact = true;
  Vector x, y;
  for (int k = 0; k <= setup.grid_intervals; ++k) {
    state(k * setup.grid(), &x, &y);
    ref.a.x.push_back(setup.Scored(x));
    ref.a.y.push_back(setup.Scored(y));
    ref.a.seen.push_back(1);
  }
  ref.b = ref.a;
  std::ostringstream os;
  os << what << " at the " << setup.grid_intervals + 1 << " grid points t = k " << setup.grid()
     << ", for every row";
  if (!setup.point.empty()) os << "; errors of the scored point's coordinates, Euclidean";
  ref.description = os.str();
  RunResult probe = RunOnce(setup, {"ida-ggl", "ggl", "bdf-h-scaled", "rtol", {}}, 1e-6, Scales());
  if (!probe.summary.ok()) {
    probe = RunOnce(setup, {"dlm", "discrete", "rk4", "h", {}}, setup.grid() / 10.0, Scales());
  }
  ref.scales = probe.seen;
  return ref;
}

// The pendulum's exact libration (PendulumExact).
Reference ExactPendulumReference(const ProblemSetup& setup, const ProblemInstance& problem) {
  const ParameterValues& p = setup.params;
  auto get = [&](const char* k, double d) { return p.count(k) ? p.at(k) : d; };
  const PendulumExact exact(get("g", 9.8), get("l", 1.0), problem.x0, problem.y0);
  return ExactReference(setup,
                        "exact libration (PendulumExact, Jacobi elliptic functions of Boost.Math)",
                        [&](double t, Vector* x, Vector* y) {
                          const PendulumExactState s = exact.At(t);
                          *x = s.x;
                          *y = s.y;
                        });
}

// A02's exact parallelogram motion (ParallelogramMotion) through the start's crank angle θ₀ and
// rate θ̇₀ (B0 = (cos θ₀, sin θ₀), Ḃ0 = θ̇₀ (−sin θ₀, cos θ₀)).
Reference ExactFourBarReference(const ProblemSetup& setup, const ProblemInstance& problem) {
  const auto& model = dynamic_cast<const NFourBar&>(*problem.mechanical);
  const double theta0 = std::atan2(problem.x0[1], problem.x0[0]);
  const double rate0 = -problem.y0[0] * std::sin(theta0) + problem.y0[1] * std::cos(theta0);
  const ParallelogramMotion exact(model.links(), model.g(), theta0, rate0);
  return ExactReference(
      setup, "exact parallelogram motion (ParallelogramMotion, Jacobi elliptic functions)",
      [&](double t, Vector* x, Vector* y) {
        double theta = 0.0, rate = 0.0;
        exact.Angle(t, &theta, &rate);
        x->resize(model.nq());
        y->resize(model.nq());
        model.ParallelogramState(theta, rate, *x, *y);
      });
}

}  // namespace

Reference MakeReference(const ProblemSetup& setup, bool progress) {
  const ProblemInstance problem = MakeProblem(FindProblem(setup.name), setup.params);
  if (!problem.is_mechanical()) {
    throw Error(ReturnCode::kIllInput,
                "dlm compare: --problem " + setup.name + " is not a mechanical problem");
  }
  if (setup.name == "pendulum") return ExactPendulumReference(setup, problem);
  if (setup.name == "n-four-bar") return ExactFourBarReference(setup, problem);
  Reference ref;
  if (progress) std::cerr << "dlm compare: reference A (cvode-projection, rtol 1e-12)\n";
  const MethodSpec cvode = {"cvode-projection", "projection", "bdf-newton", "rtol", {}};
  const RunResult a = RunOnce(setup, cvode, 1e-12, Scales(), 1e-14);
  if (!a.summary.ok()) {
    throw Error(a.summary.status,
                "reference A (cvode-projection, rtol 1e-12) failed: " + a.summary.message);
  }
  if (progress) std::cerr << "dlm compare: reference B (ida-ggl, rtol 1e-11)\n";
  // IDA-GGL with the h-scaled weights: it runs on every problem here at these tolerances.
  const MethodSpec ggl = {"ida-ggl", "ggl", "bdf-h-scaled", "rtol", {}};
  RunResult b = RunOnce(setup, ggl, 1e-11, a.seen, 1e-13);
  std::string b_desc = "ida-ggl (h-scaled weights) at rtol 1e-11, atol 1e-13";
  if (!b.summary.ok()) {
    b = RunOnce(setup, ggl, 1e-10, a.seen, 1e-12);
    b_desc = "ida-ggl (h-scaled weights) at rtol 1e-10, atol 1e-12 (rtol 1e-11 failed)";
    if (!b.summary.ok()) {
      throw Error(b.summary.status, "reference B (ida-ggl) failed: " + b.summary.message);
    }
  }
  ref.a = a.grid;
  ref.b = b.grid;
  ref.agreement_x = GridError(b.grid.x, a.grid.x, b.grid.seen, !setup.point.empty());
  ref.agreement_y = GridError(b.grid.y, a.grid.y, b.grid.seen, !setup.point.empty());
  ref.scales = a.seen;
  std::ostringstream os;
  os << "A = cvode-projection (Newton) at rtol 1e-12, atol 1e-14 (" << a.summary.steps
     << " steps) for the dlm and IDA rows; B = " << b_desc << " (" << b.summary.steps
     << " steps) for the cvode-projection rows; both on the " << setup.grid_intervals + 1
     << " grid points t = k " << setup.grid() << "; |A - B| over the grid, relative: positions "
     << Num(ref.agreement_x) << ", velocities " << Num(ref.agreement_y)
     << " (the references' own accuracy)";
  ref.description = os.str();
  return ref;
}

}  // namespace dlm
