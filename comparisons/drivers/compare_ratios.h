// SPDX-License-Identifier: BSD-3-Clause
// The speed ratios of `dlm compare`, computed by dlm itself: for each target error (10⁻⁴ … 10⁻⁸,
// "4–8 digits") the time each method needs to reach it, read off the lower envelope of its sweep
// (LowerEnvelopeAt: the fastest runs at each error, joined in log-log), and the ratios of
//
//   the fastest IDA formulation, the fastest CVODE-projection variant
//     over  the best dlm configuration (any ERK table, fixed or adaptive, or CVODE Adams;
//           discrete multiplier)
//     and   dlm chosen by its tolerance only (adaptive ERK or CVODE Adams: what a user gets
//           without knowing the answer);
//
// once matched on the position error and once on max(position, velocity) error. The time of a
// run is its fastest repeat (Row::wall_min: the least disturbed by other processes on a shared
// machine; the median and the slowest are in the CSV). A method whose envelope is below the
// target everywhere is charged its cheapest run (no extrapolation); one that never reaches the
// target is left out. Each variant of a baseline (IDA's error weights) is a method of its own,
// so the fastest is taken at each error.
#ifndef DLM_COMPARISONS_DRIVERS_COMPARE_RATIOS_H_
#define DLM_COMPARISONS_DRIVERS_COMPARE_RATIOS_H_

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "dlm/run_summary.h"
#include "drivers/compare_setup.h"

namespace dlm {

// One row of the comparison: a method at one knob value, with its errors and timings.
struct Row {
  MethodSpec spec;
  double knob_value = 0.0;
  double err_x = NAN, err_y = NAN;  // grid errors of positions and velocities
  double err_final_x = NAN;         // the position error at t_end alone (the last grid point)
  RunSummary summary;
  double wall = NAN;              // median of the repeats
  double wall_min = NAN;          // fastest repeat
  double wall_max = NAN;          // slowest repeat
  bool integration_only = false;  // wall is RunSummary::wall_seconds (else the whole call)
  long jac_evals = 0;
  int repeats = 0;
  std::string reference;

  // max(err_x, err_y).
  double err_xy() const { return std::max(err_x, err_y); }
};

// One point of a sweep, in sweep order (loose to tight): its error and its time.
struct ErrorTime {
  double error = NAN;
  double seconds = NAN;
};

// The time at which a sweep reaches `target`: log-log interpolation between the first point at
// or below the target and the point before it; the first point's time when it is already below;
// NaN when no point reaches it. Points with a negative or non-finite error, or a non-positive
// time, are skipped. (Shared by `dlm compare` and `dlm bench scaling`.)
double InterpolatedTime(const std::vector<ErrorTime>& sweep, double target);

// The lower envelope of a sweep in the work-precision plane at `target`: of the usable points
// (as for InterpolatedTime) those that no other point beats in both error and time (error
// ascending, time descending), joined in log-log; `seconds` is its time at the target error,
// interpolated between the envelope's last point at or below the target (`below`, an index into
// `sweep`) and its first point above (`above`; −1 when none: that point's own time) with weight
// `fraction` on `below` (log-log, 1 at `below`). NaN and −1 when no point reaches the target.
struct EnvelopeAt {
  double seconds = NAN;
  int below = -1, above = -1;
  double fraction = 1.0;
  // exp((1 − fraction) log v_above + fraction log v_below): another quantity of the same two
  // points (the steps, say) at the target; v_below when there is no point above.
  double Interpolate(double v_below, double v_above) const;
};
EnvelopeAt LowerEnvelopeAt(const std::vector<ErrorTime>& sweep, double target);

// Which error the ratios are matched on.
enum class MatchOn { kPositions, kPositionsAndVelocities, kFinalPositions /* at t_end alone */ };

// The ratios at one target error; NaN where a group has no method reaching it.
struct RatioLine {
  MatchOn match = MatchOn::kPositions;
  double target = 0.0;
  double best_dlm = NAN, adaptive_dlm = NAN, fastest_ida = NAN, fastest_cvode = NAN;
  std::string best_dlm_config, adaptive_dlm_config, fastest_ida_config, fastest_cvode_config;
};

// The two tables (positions, then max(positions, velocities)) over the targets 1e-4 … 1e-8.
std::vector<RatioLine> RatioTables(const std::vector<Row>& rows);

// Writes the tables as CSV to `path` (columns named in the header line) and prints them.
void WriteRatios(const std::string& problem, const std::vector<RatioLine>& lines,
                 const std::string& path);

// Simbody against dlm (simbody_stepper.h), at each target error 1e-4 … 1e-8 matched on the
// final position error and on the grid position error: the time of dlm's adaptive merson
// (dlm/discrete/merson/rtol: Simbody's own method) and of dlm chosen by its tolerance only, and
// the times of simbody-pin and simbody-cartesian (their fastest integrator); NaN where a method
// does not reach the target. Empty when the rows hold no Simbody run.
struct PeerLine {
  MatchOn match = MatchOn::kFinalPositions;
  double target = 0.0;
  double dlm_merson = NAN, adaptive_dlm = NAN, simbody_pin = NAN, simbody_cartesian = NAN;
  std::string adaptive_dlm_config;
};
std::vector<PeerLine> SimbodyRatioTables(const std::vector<Row>& rows);
// Writes the Simbody tables as CSV to `path` (columns named in the header line) and prints them.
void WriteSimbodyRatios(const std::string& problem, const std::vector<PeerLine>& lines,
                        const std::string& path);

// For a benchmark with an accuracy requirement (ProblemSetup::requirement, A02's 1e-3 on B0):
// per method, the loosest knob value of its sweep (the largest step h, or the largest rtol)
// whose run succeeded with a position error at or below the requirement, with that error, its
// steps and its time; written as CSV to `path` (a line per method; nan where no run meets it)
// and printed.
void WriteRequirement(const std::string& problem, const std::vector<Row>& rows, double requirement,
                      const std::string& path);

}  // namespace dlm

#endif  // DLM_COMPARISONS_DRIVERS_COMPARE_RATIOS_H_
