// SPDX-License-Identifier: BSD-3-Clause
// `dlm compare`'s plan for one problem: the interval, the output grid on which every method is
// scored, the knob sweeps, the Baumgarte gains, and the list of methods (dlm's configurations
// and the baselines' variants) with their sweeps.
#ifndef DLM_COMPARISONS_DRIVERS_COMPARE_SETUP_H_
#define DLM_COMPARISONS_DRIVERS_COMPARE_SETUP_H_

#include <string>
#include <vector>

#include "dlm/multiplier_options.h"
#include "problems/problem.h"

namespace dlm {

// One method of the comparison and its knob sweep.
struct MethodSpec {
  std::string solver;       // dlm, erk-projection, cvode-projection, ida-index3, ida-index2, ida-ggl
  std::string formulation;  // discrete, classical, baumgarte; index3, index2, ggl; projection
  std::string method;       // ERK table or cvode-adams; bdf-newton, bdf-fixed-point (CVODE);
                            // IDA's error weights: bdf (IDA's defaults) or bdf- and
                            // a variant (baseline_setup.h, IdaWeights)
  std::string knob;         // "h" (fixed steps) or "rtol"
  std::vector<double> values;
  // Simbody's rows (simbody_stepper.h): solver simbody-pin or simbody-cartesian, formulation pin
  // or rod, method merson or cpodes (its integrators).
};

// Per-problem settings: the interval, the output grid, the sweeps and the Baumgarte gains.
struct ProblemSetup {
  std::string name;
  ParameterValues params;
  double t_end = 1.0;
  int grid_intervals = 10;    // errors are the max over t = k t_end / grid_intervals, k = 0 … n
  std::vector<double> hs;     // fixed steps, loose to tight (t_end / h and grid / h whole)
  std::vector<double> rtols;  // tolerances of dlm's adaptive modes, loose to tight
  std::vector<double> base_rtols;  // tolerances of the BDF baselines (their error per tolerance
                                   // is larger, so the sweep goes further)
  double alpha = 0.0, beta = 0.0;
  // The coordinates of the one point a benchmark scores (IFToMM A02: B0 = x0, x1): when set,
  // the grid keeps these coordinates of x and y only and the errors are Euclidean,
  // |v − v_ref|₂ / max(1, |v_ref|₂) at each grid point (compare_runs.h); empty: all of x, y and
  // the max norm.
  std::vector<int> point;
  // The benchmark's accuracy requirement on the position error (A02: 1e-3); 0 when it has none.
  double requirement = 0.0;
  // The dlm rows' multipliers at rank loss (least squares from A02's singular flat start).
  RankDeficient rank_deficient = RankDeficient::kError;

  // The spacing of the output grid.
  double grid() const { return t_end / grid_intervals; }
  // The scored part of a state vector: v at the coordinates `point`, or all of v.
  Vector Scored(ConstVectorRef v) const;
};

// The settings of `name` with the user's parameter overrides: tolerances swept with 3 values per
// decade, fixed steps on 1-2-5 grids; `quick` keeps every third step and every ninth tolerance.
ProblemSetup SetupFor(const std::string& name, const ParameterValues& overrides, bool quick);

// The largest chain that `dlm compare` gives the simbody-cartesian rows.
constexpr double kSimbodyCartesianMaxLinks = 100;

// Every method of the comparison with its sweep (the Simbody rows on the pendulum and the chain
// when built with Simbody).
std::vector<MethodSpec> MethodsFor(const ProblemSetup& setup);

// True for the dlm rows a user gets by choosing a tolerance only (adaptive ERK, CVODE Adams;
// discrete multiplier), as opposed to fixed steps chosen knowing the answer.
bool IsToleranceOnlyDlm(const MethodSpec& spec);

}  // namespace dlm

#endif  // DLM_COMPARISONS_DRIVERS_COMPARE_SETUP_H_
