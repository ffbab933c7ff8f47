// SPDX-License-Identifier: BSD-3-Clause
// One run of `dlm compare` and the references it is scored against: the states on the output
// grid (compare_setup.h), the integration's own time, and the error measure
//
//   error = max over the grid points t_k of  max_i |x_i(t_k) − x_ref,i(t_k)| / max(1, max_i
//   |x_ref,i(t_k)|)
//
// (positions; likewise velocities), or for a problem that scores one point (ProblemSetup::point,
// A02's B0) |p(t_k) − p_ref(t_k)|₂ / max(1, |p_ref(t_k)|₂) over that point's coordinates. The
// references are never the method under test: the pendulum's exact libration (PendulumExact)
// and A02's exact parallelogram motion (ParallelogramMotion) for every row; otherwise
// A = cvode-projection at rtol 1e-12 for the dlm, IDA and Simbody rows and B = ida-ggl at rtol
// 1e-11 for the cvode-projection rows.
#ifndef DLM_COMPARISONS_DRIVERS_COMPARE_RUNS_H_
#define DLM_COMPARISONS_DRIVERS_COMPARE_RUNS_H_

#include <string>
#include <vector>

#include "dlm/run_summary.h"
#include "drivers/compare_setup.h"

namespace dlm {

// Magnitudes from the reference run, for the absolute tolerances of the baselines.
struct Scales {
  double x = 1.0, y = 1.0, lambda = 1.0;
};

// The states of a run (or a reference) at the grid points, k = 0 … grid_intervals.
struct GridStates {
  std::vector<Vector> x, y;
  std::vector<char> seen;  // whether the run reported grid point k
};

struct Reference {
  std::string description;                      // stated in the outputs
  GridStates a;                                 // reference for dlm and IDA rows
  GridStates b;                                 // reference for cvode-projection rows
  double agreement_x = 0.0, agreement_y = 0.0;  // grid error of B against A
  Scales scales;
  bool exact = false;  // an exact solution for every row (a = b)
};

struct RunResult {
  RunSummary summary;
  GridStates grid;
  long jac_evals = 0;
  double wall = 0.0;              // the integration's own time (RunSummary::wall_seconds) when the
                                  // solver reports it, else the whole call (construction included)
  bool integration_only = false;  // which of the two `wall` is
  Scales seen;                    // max |x|, |y|, |λ| over the outputs
};

// One run of `spec` at `knob` with outputs on the grid; tight_atol > 0 overrides the atol.
RunResult RunOnce(const ProblemSetup& setup, const MethodSpec& spec, double knob,
                  const Scales& scales, double tight_atol = 0.0);

// The references of the top of this file; `progress` prints what is being computed.
Reference MakeReference(const ProblemSetup& setup, bool progress);

// The grid error of the top of this file (NaN when a grid point is missing): the max norm, or
// the Euclidean norm when `euclidean` (a scored point, ProblemSetup::point).
double GridError(const std::vector<Vector>& v, const std::vector<Vector>& ref,
                 const std::vector<char>& seen, bool euclidean = false);

}  // namespace dlm

#endif  // DLM_COMPARISONS_DRIVERS_COMPARE_RUNS_H_
