// SPDX-License-Identifier: BSD-3-Clause
// chain_rhs_cost: a fixed amount of work on the N-link chain through one right-hand side, for
// instruction counts under callgrind (repeatable on a shared machine, unlike wall time):
//
//   chain_rhs_cost BACKEND FORMULATION N EVALUATIONS [rhs|plain|erk]
//
// BACKEND is a --linear-solver name, banded-unfused (banded without the fused sweeps) or
// tridiagonal-floor (ChainFloorRhs); FORMULATION discrete
// or classical. Mode rhs (default) calls Evaluate EVALUATIONS times after one BeginStep; plain
// runs EVALUATIONS/4 steps of a hand-written rk4 loop; erk the same steps through ERKStep (rk4).
// Instructions per evaluation (or per step) = the difference of two runs with different
// EVALUATIONS divided by the difference of the counts, which removes the set-up:
//
//   valgrind --tool=callgrind --callgrind-out-file=/dev/null build/benchmarks/chain_rhs_cost
//       banded discrete 10000 40          (and 80, with the same arguments; "Collected" in the summary line)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/error.h"
#include "dlm/internal/sparse_mechanical_rhs.h"
#include "drivers/chain_floor.h"
#include "problems/chain.h"

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s BACKEND discrete|classical N EVALUATIONS [rhs|plain|erk]\n",
                 argv[0]);
    return 2;
  }
  const std::string backend = argv[1];
  const dlm::Formulation formulation = std::string(argv[2]) == "classical"
                                           ? dlm::Formulation::kClassical
                                           : dlm::Formulation::kDiscrete;
  const int N = std::atoi(argv[3]);
  const long evaluations = std::atol(argv[4]);
  const std::string mode = argc > 5 ? argv[5] : "rhs";
  dlm::Chain chain(N, 1.0, 1.0, 9.81);
  std::unique_ptr<dlm::SteppedRhs> rhs;
  if (backend == "tridiagonal-floor") {
    rhs = std::make_unique<dlm::ChainFloorRhs>(N, 1.0, 1.0, 9.81, formulation);
  } else {
    dlm::MultiplierOptions options;
    options.formulation = formulation;
    // banded-unfused: the banded back end through the generic plan and passes.
    options.fuse_tridiagonal = backend != "banded-unfused";
    const std::string kind = options.fuse_tridiagonal ? backend : "banded";
    if (!dlm::FromString(kind, &options.linear_solver.kind)) {
      std::fprintf(stderr, "unknown back end %s\n", backend.c_str());
      return 2;
    }
    rhs = std::make_unique<dlm::SparseMechanicalRhs>(chain, options);
  }
  dlm::Vector state = dlm::Vector::Zero(2 * chain.nq());
  state.head(chain.nq()) = chain.StraightStart(M_PI / 4);
  const double h = 0.27 / std::sqrt(static_cast<double>(N));
  dlm::Vector dot(state.size());
  if (mode == "rhs") {
    rhs->BeginStep(0.0, state.data(), h);
    for (long e = 0; e < evaluations; ++e) rhs->Evaluate(0.0, state.data(), dot.data());
  } else if (mode == "plain") {
    const Eigen::Index n = state.size();
    dlm::Vector k1(n), k2(n), k3(n), k4(n), tmp(n);
    double t = 0.0;
    for (long s = 0; s < evaluations / 4; ++s) {
      rhs->BeginStep(t, state.data(), h);
      rhs->Evaluate(t, state.data(), k1.data());
      tmp = state + (0.5 * h) * k1;
      rhs->Evaluate(t + 0.5 * h, tmp.data(), k2.data());
      tmp = state + (0.5 * h) * k2;
      rhs->Evaluate(t + 0.5 * h, tmp.data(), k3.data());
      tmp = state + h * k3;
      rhs->Evaluate(t + h, tmp.data(), k4.data());
      state += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      t += h;
    }
  } else {
    dlm::FixedStepOptions options;
    options.method = "rk4";
    options.h = h;
    dlm::ErkFixedStepDriver driver(rhs.get(), options);
    const long steps = evaluations / 4;
    const dlm::RunSummary summary =
        driver.Run(0.0, state, steps, steps, [](long, double, const double*) {});
    if (!summary.ok()) {
      std::fprintf(stderr, "%s\n", summary.message.c_str());
      return 1;
    }
  }
  std::printf("%s %s N=%d %ld evaluations (%s): rhs_evals=%ld dot[0]=%.17g\n", backend.c_str(),
              argv[2], N, evaluations, mode.c_str(), rhs->counters().rhs_evals, dot[0]);
  return 0;
}
