// SPDX-License-Identifier: BSD-3-Clause
// plugin_step_cost: cost per step of the sparse N-link chain (comparisons/problems/chain.h,
// declared sparsity and diagonal mass) through the plugins against the library's own driver —
// the `dlm run` path, MakeConstrainedRhs + ErkFixedStepDriver — measured in one run:
//
//   plugin_step_cost [N=10000] [STEPS=200] [REPEATS=5] [ONLY]
//
// The same model, options (auto back end), method (merson) and step size for all:
//   driver   ErkFixedStepDriver on MakeConstrainedRhs(chain, options)
//   erk      a user's ERKStep program with ErkPlugin (f = NULL: dlm's free motion)
//   erk-f    the same with the program's own RHS f (free fall) instead of f = NULL
//   erk-ops  as erk, with the driver's vector operations on the program's vector
//            (internal::UseEigenSerialOps): what is left is the plugin's own cost
//   arkstep  a user's ARKStep program (explicit, fixed steps) with ArkStepPlugin
// Each configuration runs REPEATS times, interleaved; the minimum per step is kept. Prints the
// ratios to the driver (the target: within 1.3) and the back end used. ONLY (one of the names
// above) runs that configuration alone, for instruction counts under callgrind: the difference
// of two runs with STEPS 20 and 40, divided by 20, is the count per step.
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "dlm/arkstep_plugin.h"
#include "dlm/internal/butcher_tables.h"
#include "dlm/constrained_rhs.h"
#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/erk_plugin.h"
#include "dlm/internal/serial_vector_ops.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/internal/sundials_handles.h"
#include "problems/chain.h"

namespace sun = dlm::internal::sun;

namespace {

using Clock = std::chrono::steady_clock;

// A program's own RHS for the chain of unit masses: x' = y, y' = (0, −9.81, 0, −9.81, …).
int FreeFall(double, N_Vector y, N_Vector ydot, void*) {
  const long n = N_VGetLength(y) / 2;
  const double* s = N_VGetArrayPointer(y);
  double* d = N_VGetArrayPointer(ydot);
  for (long i = 0; i < n; ++i) d[i] = s[n + i], d[n + i] = (i % 2 == 1) ? -9.81 : 0.0;
  return 0;
}

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  const int links = argc > 1 ? std::atoi(argv[1]) : 10000;
  const long steps = argc > 2 ? std::atol(argv[2]) : 200;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 5;
  const std::string only = argc > 4 ? argv[4] : "";
  auto runs = [&](const std::string& name) { return only.empty() || only == name; };
  const double h = 1e-3;
  dlm::Chain chain(links, 1.0, 1.0, 9.81);
  dlm::Vector start = dlm::Vector::Zero(2 * chain.nq());  // (x, y): straight, at rest
  start.head(chain.nq()) = chain.StraightStart(0.3);
  const dlm::MultiplierOptions options;
  dlm::internal::ContextHandle ctx = dlm::internal::MakeContext();
  dlm::internal::ButcherTableHandle table = dlm::MakeButcherTable("merson");
  auto state = [&] {
    N_Vector y = N_VNew_Serial(start.size(), ctx.get());
    std::copy(start.data(), start.data() + start.size(), N_VGetArrayPointer(y));
    return dlm::internal::NVectorHandle(y);
  };

  const char* names[] = {"driver", "erk", "erk-f", "erk-ops", "arkstep"};
  double best[5] = {1e300, 1e300, 1e300, 1e300, 1e300};
  std::string solver;
  for (int r = 0; r < repeats; ++r) {
    if (runs("driver")) {  // the library's own driver: what `dlm run --problem chain` does
      std::unique_ptr<dlm::SteppedRhs> rhs = dlm::MakeConstrainedRhs(chain, options);
      dlm::FixedStepOptions fixed;
      fixed.method = "merson";
      fixed.h = h;
      dlm::ErkFixedStepDriver driver(rhs.get(), fixed);
      const auto t0 = Clock::now();
      const dlm::RunSummary s = driver.Run(0.0, start, steps, steps, nullptr);
      best[0] = std::min(best[0], Seconds(t0) / steps);
      if (!s.ok()) std::fprintf(stderr, "driver: %s\n", s.message.c_str());
      solver = rhs->LinearSolverDescription();
    }
    for (int v = 1; v <= 3; ++v) {  // a user's ERKStep program with the plugin
      if (!runs(names[v])) continue;
      dlm::internal::NVectorHandle y = state();
      if (v == 3) dlm::internal::UseEigenSerialOps(y.get());
      dlm::internal::ErkStepHandle mem(ERKStepCreate(FreeFall, 0.0, y.get(), ctx.get()));
      ERKStepSetTable(mem.get(), table.get());
      sun::erk::SetFixedStep(mem.get(), h);
      dlm::ErkPlugin plugin(chain, options);
      if (plugin.Attach(mem.get(), v == 2 ? FreeFall : nullptr, nullptr, nullptr, 0.0, y.get(),
                        h) != 0) {
        std::fprintf(stderr, "%s: %s\n", names[v], plugin.last_error().c_str());
        return 1;
      }
      double t = 0.0;
      const auto t0 = Clock::now();
      for (long k = 0; k < steps; ++k) sun::erk::Evolve(mem.get(), 1e9, y.get(), &t, ARK_ONE_STEP);
      best[v] = std::min(best[v], Seconds(t0) / steps);
    }
    if (runs("arkstep")) {  // a user's ARKStep program (explicit) with the plugin
      dlm::internal::NVectorHandle y = state();
      void* mem = ARKStepCreate(FreeFall, nullptr, 0.0, y.get(), ctx.get());
      ARKStepSetTables(mem, table->q, table->p, nullptr, table.get());
      sun::ark::SetFixedStep(mem, h);
      dlm::ArkStepPlugin plugin(chain, options);
      if (plugin.Attach(mem, nullptr, nullptr, nullptr, 0.0, y.get(), h) != 0) {
        std::fprintf(stderr, "arkstep: %s\n", plugin.last_error().c_str());
        return 1;
      }
      double t = 0.0;
      const auto t0 = Clock::now();
      for (long k = 0; k < steps; ++k) sun::ark::Evolve(mem, 1e9, y.get(), &t, ARK_ONE_STEP);
      best[4] = std::min(best[4], Seconds(t0) / steps);
      sun::ark::Free(&mem);
    }
  }
  std::printf("chain, %d links, merson h = %g, %ld steps, best of %d (interleaved); back end %s\n",
              links, h, steps, repeats, solver.c_str());
  for (int v = 0; v < 5; ++v) {
    if (!runs(names[v])) continue;
    std::printf("  %-8s %9.1f us/step", names[v], 1e6 * best[v]);
    if (v > 0 && runs("driver")) std::printf("  ratio to the driver %.3f", best[v] / best[0]);
    std::printf("\n");
  }
  return 0;
}
