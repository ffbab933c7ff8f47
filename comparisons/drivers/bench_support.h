// SPDX-License-Identifier: BSD-3-Clause
// The pieces shared by `dlm bench scaling`'s files (bench_command.cc, bench_ida.cc): the flags,
// the CSV row by column name, the clock, the peak memory, the chain's start and rk4 runs.
#ifndef DLM_COMPARISONS_DRIVERS_BENCH_SUPPORT_H_
#define DLM_COMPARISONS_DRIVERS_BENCH_SUPPORT_H_

#include <string>
#include <vector>

#include "dlm/run_summary.h"
#include "dlm/internal/spd_solver.h"
#include "dlm/stepped_rhs.h"
#include "problems/chain.h"

namespace dlm {
namespace bench {

// The flags of `dlm bench scaling` (see AddBenchCommand for their meaning).
struct BenchFlags {
  std::string problem = "chain";
  std::vector<long> sizes = {1000, 10000};
  std::string csv = "-";
  std::string ida_sizes = "1000,10000";
  double min_seconds = 0.2;
  double t_end = 1.0;
  int ida_timeout = 600;
  int ida_repeats = 3;
  long dense_max = SpdSolver::DenseLimit();
  bool quiet = false;  // no progress on a terminal
  bool no_plot = false;
  std::string python = "/usr/bin/python3";
};

// The CSV columns, in order.
const std::vector<std::string>& Columns();

// One CSV row by column name; absent fields stay empty.
class Row {
 public:
  Row();
  // Sets the field `name` (ignored when no column has that name).
  Row& Set(const std::string& name, const std::string& value);
  // Sets the field `name` to value in %.6g (empty when not finite).
  Row& Set(const std::string& name, double value);
  // The fields joined by commas.
  std::string Line() const;

 private:
  std::vector<std::string> fields_;
};

// Seconds of the steady clock.
double Now();
// VmHWM of this process in bytes.
double PeakRssBytes();
// Whether progress goes to a terminal's stderr.
bool Progress(const BenchFlags& flags);
// The chain straight at θ₀ = π/4, at rest.
Vector ChainStart(const Chain& chain);
// A plain RK4 loop through the same SteppedRhs: BeginStep, then the four stages.
void PlainRk4(SteppedRhs& rhs, Vector& state, double h, long steps);
// rk4 by ERKStep: the state at t = steps·h; throws Error on a failed run.
Vector ErkRk4(SteppedRhs& rhs, const Vector& start, double h, long steps, RunSummary* summary);

}  // namespace bench
}  // namespace dlm

#endif  // DLM_COMPARISONS_DRIVERS_BENCH_SUPPORT_H_
