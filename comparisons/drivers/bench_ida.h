// SPDX-License-Identifier: BSD-3-Clause
// `dlm bench scaling`'s comparison with IDA (chain only, --ida-sizes).
//
// Rows backend=klu, formulation=ida-ggl (chain only) compare IDA-GGL with KLU, set up by
// baseline_setup.h, with the discrete rk4 run (auto back end) at equal tip error on [0, t_end]
// (default 1 s): the reference tip is the CLASSICAL multiplier (formulation A, not dlm's discrete
// one) in the fused floor RHS with rk4 at h = h0/64, h0 = t_end / ceil(t_end / (0.27/√N)) (the
// note gives the discrete floor's distance from it at that h); dlm halves h from 0.9 × the rk4
// stability limit 2√2/ω_max at the start (stable_step.h, ≈ 0.5/√N) and IDA tightens rtol by half
// decades from 1e-4 (atol = rtol) until the tip error is ≤ 1e-8; each one's time at the targets
// 1e-6 and 1e-8 is interpolated in log-log along its sweep (compare_ratios.h, InterpolatedTime),
// not read off the first run under the target. Times: the fastest of --ida-repeats runs
// (default 3); IDA's the integration itself (RunSummary::wall_seconds), dlm's construction + run
// (which favours IDA). speedup_vs_discrete = IDA / dlm. The note of an IDA row holds IDA's
// counters at the first rtol under the target.
#ifndef DLM_COMPARISONS_DRIVERS_BENCH_IDA_H_
#define DLM_COMPARISONS_DRIVERS_BENCH_IDA_H_

#include <functional>
#include <string>

#include "drivers/bench_support.h"

namespace dlm {
namespace bench {

// The tip error |(x, y)_tip − ref_tip| of a chain state against a reference, both of nq positions.
double TipError(const Vector& state, const Vector& ref, int nq);

// The comparison of the top of this file for the chain of N links, one CSV line per target
// through `emit`; meant to run in a forked child (bench_command.cc).
void MeasureIda(const BenchFlags& flags, long N,
                const std::function<void(const std::string&)>& emit);

}  // namespace bench
}  // namespace dlm

#endif  // DLM_COMPARISONS_DRIVERS_BENCH_IDA_H_
