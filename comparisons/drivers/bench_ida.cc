// SPDX-License-Identifier: BSD-3-Clause
// The IDA comparison of `dlm bench scaling` (bench_ida.h).
#include "drivers/bench_ida.h"

#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>
#include <vector>

#include "baselines/baseline_setup.h"
#include "baselines/ida_baseline.h"
#include "dlm/error.h"
#include "dlm/internal/sparse_mechanical_rhs.h"
#include "drivers/chain_floor.h"
#include "drivers/compare_ratios.h"
#include "drivers/stable_step.h"

namespace dlm {
namespace bench {

double TipError(const Vector& state, const Vector& ref, int nq) {
  return std::hypot(state[nq - 2] - ref[nq - 2], state[nq - 1] - ref[nq - 1]);
}

// IDA-GGL + KLU (baseline_setup.h) against discrete rk4 at equal tip error, each interpolated to
// the target along its sweep (InterpolatedTime); runs in the child, emitting rows.
// Longer than ~80 lines: the reference, the dlm sweep, the IDA sweep and the rows at the two
// targets share the chain, its start and the reference tip.
void MeasureIda(const BenchFlags& flags, long N,
                const std::function<void(const std::string&)>& emit) {
  Chain chain(static_cast<int>(N), 1.0, 1.0, 9.81);
  const int nq = chain.nq();
  const Vector start = ChainStart(chain);
  const double t_end = flags.t_end;
  const long n0 = static_cast<long>(std::ceil(t_end / (0.27 / std::sqrt(double(N)))));
  RunSummary summary;
  // The reference is the classical multiplier (formulation A, not dlm's discrete one) with rk4
  // at h0/64; the discrete one at the same h shows the reference's own accuracy.
  ChainFloorRhs ref_rhs(chain.links(), 1.0, 1.0, 9.81, Formulation::kClassical);
  const Vector ref = ErkRk4(ref_rhs, start, t_end / double(64 * n0), 64 * n0, &summary);
  ChainFloorRhs check_rhs(chain.links(), 1.0, 1.0, 9.81, Formulation::kDiscrete);
  const Vector check = ErkRk4(check_rhs, start, t_end / double(64 * n0), 64 * n0, &summary);
  std::ostringstream ref_note;
  ref_note << "t_end=" << t_end << "; reference classical rk4 h=" << t_end / double(64 * n0)
           << " (discrete vs classical tip " << TipError(check, ref, nq) << ")";
  const double targets[2] = {1e-6, 1e-8};
  // dlm: from 0.9 × rk4's stability limit at the start (stable_step.h; the largest step an
  // expert would try) halve h until the tighter target is passed.
  MultiplierOptions classical;
  classical.formulation = Formulation::kClassical;
  SparseMechanicalRhs estimator(chain, classical);
  const double h_first =
      0.9 * EstimateRk4StableStep(estimator, 0.0, start, t_end / double(n0)).h_limit;
  const long n_first = static_cast<long>(std::ceil(t_end / h_first));
  ref_note << "; dlm from 0.9 x the rk4 limit " << h_first / 0.9;
  std::vector<ErrorTime> dlm_sweep;
  for (int j = 0; j <= 7 && !(!dlm_sweep.empty() && dlm_sweep.back().error <= targets[1]); ++j) {
    const long n = n_first << j;
    Vector end;
    double wall = INFINITY;  // the fastest of the repeats (construction + run)
    bool failed = false;
    for (int r = 0; r < flags.ida_repeats && !failed; ++r) {
      const double t0 = Now();
      MultiplierOptions options;
      options.formulation = Formulation::kDiscrete;
      SparseMechanicalRhs rhs(chain, options);
      try {
        end = ErkRk4(rhs, start, t_end / double(n), n, &summary);
      } catch (const Error& e) {  // unstable at this h: halve it
        if (Progress(flags)) {
          std::cerr << "  dlm rk4 h=" << t_end / double(n) << " failed: " << e.what() << "\n";
        }
        failed = true;
      }
      wall = std::min(wall, Now() - t0);
    }
    if (failed) continue;
    dlm_sweep.push_back({TipError(end, ref, nq), wall});
    if (Progress(flags)) {
      std::cerr << "  dlm rk4 h=" << t_end / double(n) << " tip error " << dlm_sweep.back().error
                << " (" << wall << " s)\n";
    }
  }
  // IDA: rtol in half decades, atol = rtol (in the chain's units, m and m/s: l = 1 m and
  // velocities of order 1 m/s), until the tighter target is passed; its time is the integration
  // itself (RunSummary::wall_seconds: the pattern analysis before the first step excluded).
  std::vector<ErrorTime> ida_sweep;
  std::string counters_at_target[2];
  for (int step = 0; step <= 16; ++step) {
    const double rtol = 1e-4 * std::pow(10.0, -0.5 * step);
    BaselineTolerances tol;
    tol.rtol = tol.atol = rtol;
    // The h-scaled weights, as when the figures in comparisons/README.md were measured.
    const IdaOptions options = ExpertIdaOptions(chain, IdaFormulation::kGgl, tol,
                                                BaselineLinearSolver::kKlu, IdaWeights::kStepScaled);
    Vector end = start;
    std::unique_ptr<IdaBaseline> ida;
    RunSummary s;
    double wall = INFINITY;  // the fastest of the repeats
    for (int r = 0; r < flags.ida_repeats && (r == 0 || s.ok()); ++r) {
      ida = std::make_unique<IdaBaseline>(chain, options);
      s = ida->Run(
          0.0, start.head(nq), start.tail(nq), t_end, 0.0,
          [&](double t, ConstVectorRef x, ConstVectorRef y, ConstVectorRef, ConstVectorRef) {
            if (t >= t_end) end << x, y;
          });
      wall = std::min(wall, s.wall_seconds);
    }
    if (!s.ok()) {
      if (Progress(flags)) std::cerr << "  IDA rtol=" << rtol << " failed: " << s.message << "\n";
      continue;
    }
    ida_sweep.push_back({TipError(end, ref, nq), wall});
    const IdaStats& st = ida->stats();
    std::ostringstream counters;
    counters << "IDA rtol " << rtol << " steps " << s.steps << " err-test fails "
             << st.error_test_failures << " Newton iters " << st.newton_iterations << " conv fails "
             << st.convergence_failures << " Jacobians " << st.jacobian_evals << " setups "
             << st.linear_setups << " residuals " << s.rhs_evals << " (Jacobian "
             << st.residual_evals_jacobian << ") groups " << st.jacobian_groups << " nnz "
             << st.jacobian_nonzeros << " max order " << st.max_order_used << " h " << st.min_step
             << ".." << st.max_step;
    for (int k = 0; k < 2; ++k) {
      if (counters_at_target[k].empty() && ida_sweep.back().error <= targets[k]) {
        counters_at_target[k] = counters.str();
      }
    }
    if (Progress(flags)) {
      std::cerr << "  IDA-GGL tip error " << ida_sweep.back().error << " (" << wall << " s) "
                << counters.str() << "\n";
    }
    if (ida_sweep.back().error <= targets[1]) break;
  }
  for (int k = 0; k < 2; ++k) {
    const double dlm_wall = InterpolatedTime(dlm_sweep, targets[k]);
    const double ida_wall = InterpolatedTime(ida_sweep, targets[k]);
    Row row;
    row.Set("problem", flags.problem)
        .Set("size", double(N))
        .Set("constraints", double(chain.nc()))
        .Set("backend", "klu")
        .Set("formulation", "ida-ggl")
        .Set("tip_error_target", targets[k])
        .Set("tip_error", targets[k])
        .Set("dlm_tip_error", targets[k])
        .Set("dlm_wall_seconds", dlm_wall)
        .Set("wall_seconds", ida_wall)
        .Set("speedup_vs_discrete", ida_wall / dlm_wall)
        .Set("peak_rss_bytes", PeakRssBytes())
        .Set("note", (std::isfinite(ida_wall) ? "times interpolated to the target in log-log; "
                                              : "IDA did not reach the target; ") +
                         counters_at_target[k] + "; " + ref_note.str());
    emit(row.Line());
  }
}

}  // namespace bench
}  // namespace dlm
