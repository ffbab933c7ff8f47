// SPDX-License-Identifier: BSD-3-Clause
// The result files of an ensemble: the CSV (one row per member, in member order)
//
//   member,status,t_end,x0 … x{nx−1},y0 … y{ny−1},max_abs_P,max_abs_V,steps,message
//
// (status ok or failed; x, y the final state, empty cells when failed; no y columns for a
// first-order problem; message empty when ok, a quoted CSV cell otherwise; numbers printed with
// %.17g, round-trip exact), and the summary: percentiles of the largest violations and of the
// spread of the final states over the members that succeeded, and the counts.
#ifndef DLM_APPS_DLM_ENSEMBLE_REPORT_H_
#define DLM_APPS_DLM_ENSEMBLE_REPORT_H_

#include <string>
#include <vector>

#include "apps/dlm/ensemble.h"

namespace dlm {

// The CSV column names for nx positions and ny velocities.
std::vector<std::string> EnsembleColumns(int nx, int ny);

// One CSV row (without the line break) of a member's result.
std::string EnsembleCsvRow(const MemberResult& result, int nx, int ny);

// The p-th percentiles (0 <= p <= 100) of `values`, by linear interpolation between the order
// statistics (position p/100 · (n − 1) in the sorted values; NumPy's default); NaN when empty.
// The values are sorted once for all the p.
std::vector<double> Percentiles(std::vector<double> values, const std::vector<double>& p);
// One percentile: Percentiles(values, {p})[0].
double Percentile(std::vector<double> values, double p);

// Statistics of an ensemble's results. Over the members that succeeded: percentiles of
// max |P|, max |V|, and of the distances ‖x_k − x̄‖₂, ‖y_k − ȳ‖₂ of the final states from the
// member mean, and the mean and sample standard deviation of each final-state component.
struct EnsembleSummary {
  long ok = 0;                            // members with status ok
  long failed = 0;                        // members with status failed
  std::vector<long> failed_members;       // their indices k, ascending
  std::vector<double> percentiles;        // the p of the rows below, e.g. 0, 5, 50, 95, 100
  std::vector<double> max_abs_P;          // percentiles of max |P| (NaN when no member ok)
  std::vector<double> max_abs_V;          // percentiles of max |V|
  std::vector<double> position_distance;  // percentiles of ‖x_k − x̄‖₂
  std::vector<double> velocity_distance;  // percentiles of ‖y_k − ȳ‖₂ (first-order: 0)
  Vector x_mean, y_mean;                  // x̄, ȳ
  Vector x_std, y_std;                    // sample standard deviations per component
};

// The summary of `results` (any order) at the percentiles `percentiles`.
EnsembleSummary SummariseEnsemble(const std::vector<MemberResult>& results, int nx, int ny,
                                  const std::vector<double>& percentiles);

// The summary as a JSON document, with the ensemble's settings (problem, members, seed, σx, σy,
// t_end) at the top.
std::string EnsembleSummaryJson(const EnsembleSummary& summary, const EnsembleOptions& options);

}  // namespace dlm

#endif  // DLM_APPS_DLM_ENSEMBLE_REPORT_H_
