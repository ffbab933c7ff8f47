// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// How a run of the stepping layer ended and what it did.
/// \code
///   dlm::RunSummary summary = stepper->Run(t0, state0, t_end, output_every, nullptr);
///   if (!summary.ok()) std::fprintf(stderr, "%s\n", summary.message.c_str());
///   std::printf("%ld steps, max |P| %g\n", summary.steps, summary.max_abs_P);
/// \endcode
// clang-format on
#ifndef DLM_RUN_SUMMARY_H_
#define DLM_RUN_SUMMARY_H_

#include <string>

#include "dlm/adapters_export.h"
#include "dlm/error.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

/// How a run of the stepping layer ended and what it did.
struct DLM_ADAPTERS_EXPORT RunSummary {
  ReturnCode status = ReturnCode::kSuccess;  ///< kSuccess, or why the run stopped
  std::string message;                       ///< empty on success; a sentence otherwise
  double t_final = 0.0;                      ///< time of the last accepted step
  long steps = 0;                            ///< accepted steps
  long rejected_steps = 0;                   ///< step attempts that were rejected and retried
  long rhs_evals = 0;                        ///< evaluations of the constrained RHS
  long factorizations = 0;                   ///< matrix factorisations in those evaluations
  double max_abs_P = 0.0;  ///< max ‖P(x_n, t_n)‖∞ over all step starts, start and end included
  double max_abs_V = 0.0;  ///< max ‖C y_n − d‖∞ over the same points
  std::string linear_solver;  ///< the back end of C Z Cᵀ and why it was chosen (empty: unknown)
  /// Seconds of the integration itself (run_clock.h): from just before the first step to the
  /// end of the last, without model construction, symbolic analysis or output callbacks.
  double wall_seconds = 0.0;
  long min_rank = -1;         ///< smallest numerical rank of C Z Cᵀ met (−1: always full rank)
  double min_rank_t = 0.0;    ///< t where min_rank was first met (NaN when min_rank is −1)

  /// True when the run succeeded (status kSuccess).
  bool ok() const { return status == ReturnCode::kSuccess; }
  /// Copies the evaluation counters and largest violations of a run's RHS.
  void TakeCounters(const RhsCounters& counters) {
    rhs_evals = counters.rhs_evals;
    factorizations = counters.factorizations;
    max_abs_P = counters.max_abs_P;
    max_abs_V = counters.max_abs_V;
    min_rank = counters.min_rank;
    min_rank_t = counters.min_rank_t;
  }
};

}  // namespace dlm

#endif  // DLM_RUN_SUMMARY_H_
