// plugin_step_cost: time per step of the sparse N-link chain (comparisons/problems/chain.h,
// declared sparsity and diagonal mass) through the plugins against the library's own driver —
// the `dlm run` path, MakeConstrainedRhs + ErkFixedStepDriver — measured in one run:
//
//   plugin_step_cost [N=10000] [STEPS=200] [REPEATS=5]
//
// The same model, options (auto back end), method (merson) and step size for all three:
//   driver   ErkFixedStepDriver on MakeConstrainedRhs(chain, options)
//   erk      a user's ERKStep program with ErkPlugin (f = NULL: dlm's free motion)
//   arkstep  a user's ARKStep program (explicit, fixed steps) with ArkStepPlugin
// Each configuration runs REPEATS times, interleaved; the minimum per step is kept. Prints the
// ratio plugin / driver (the target: within 1.3) and the back end each used.
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "dlm/arkstep_plugin.h"
#include "dlm/butcher_tables.h"
#include "dlm/constrained_rhs.h"
#include "dlm/erk_fixed_step_driver.h"
#include "dlm/erk_plugin.h"
#include "dlm/sundials_handles.h"
#include "problems/chain.h"

namespace {

using Clock = std::chrono::steady_clock;

int NoRhs(double, N_Vector, N_Vector, void*) { return -1; }  // replaced by the plugin

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  const int links = argc > 1 ? std::atoi(argv[1]) : 10000;
  const long steps = argc > 2 ? std::atol(argv[2]) : 200;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 5;
  const double h = 1e-3;
  dlm::Chain chain(links, 1.0, 1.0, 9.81);
  dlm::Vector start = dlm::Vector::Zero(2 * chain.nq());  // (x, y): straight, at rest
  start.head(chain.nq()) = chain.StraightStart(0.3);
  const dlm::MultiplierOptions options;
  dlm::internal::ContextHandle ctx = dlm::internal::MakeContext();

  double best_driver = 1e300, best_erk = 1e300, best_ark = 1e300;
  std::string solver_driver, solver_erk, solver_ark;
  for (int r = 0; r < repeats; ++r) {
    {  // the library's own driver: what `dlm run --problem chain` does
      std::unique_ptr<dlm::SteppedRhs> rhs = dlm::MakeConstrainedRhs(chain, options);
      dlm::FixedStepOptions fixed;
      fixed.method = "merson";
      fixed.h = h;
      dlm::ErkFixedStepDriver driver(rhs.get(), fixed);
      const auto t0 = Clock::now();
      const dlm::RunSummary s = driver.Run(0.0, start, steps, steps, nullptr);
      best_driver = std::min(best_driver, Seconds(t0) / steps);
      if (!s.ok()) std::fprintf(stderr, "driver: %s\n", s.message.c_str());
      solver_driver = rhs->LinearSolverDescription();
    }
    auto state = [&] {
      N_Vector y = N_VNew_Serial(start.size(), ctx.get());
      std::copy(start.data(), start.data() + start.size(), N_VGetArrayPointer(y));
      return dlm::internal::NVectorHandle(y);
    };
    dlm::internal::ButcherTableHandle table = dlm::MakeButcherTable("merson");
    {  // a user's ERKStep program with the plugin
      dlm::internal::NVectorHandle y = state();
      dlm::internal::ErkStepHandle mem(ERKStepCreate(NoRhs, 0.0, y.get(), ctx.get()));
      ERKStepSetTable(mem.get(), table.get());
      ERKStepSetFixedStep(mem.get(), h);
      dlm::ErkPlugin plugin(chain, options);
      if (plugin.Attach(mem.get(), nullptr, nullptr, nullptr, 0.0, y.get(), h) != 0) {
        std::fprintf(stderr, "erk: %s\n", plugin.last_error().c_str());
        return 1;
      }
      double t = 0.0;
      const auto t0 = Clock::now();
      for (long k = 0; k < steps; ++k) ERKStepEvolve(mem.get(), 1e9, y.get(), &t, ARK_ONE_STEP);
      best_erk = std::min(best_erk, Seconds(t0) / steps);
      solver_erk = plugin.rhs().LinearSolverDescription();
    }
    {  // a user's ARKStep program (explicit) with the plugin
      dlm::internal::NVectorHandle y = state();
      void* mem = ARKStepCreate(NoRhs, nullptr, 0.0, y.get(), ctx.get());
      ARKStepSetTables(mem, table->q, table->p, nullptr, table.get());
      ARKStepSetFixedStep(mem, h);
      dlm::ArkStepPlugin plugin(chain, options);
      if (plugin.Attach(mem, nullptr, nullptr, nullptr, 0.0, y.get(), h) != 0) {
        std::fprintf(stderr, "arkstep: %s\n", plugin.last_error().c_str());
        return 1;
      }
      double t = 0.0;
      const auto t0 = Clock::now();
      for (long k = 0; k < steps; ++k) ARKStepEvolve(mem, 1e9, y.get(), &t, ARK_ONE_STEP);
      best_ark = std::min(best_ark, Seconds(t0) / steps);
      solver_ark = plugin.link().rhs().LinearSolverDescription();
      ARKStepFree(&mem);
    }
  }
  std::printf("chain, %d links, merson h = %g, %ld steps, best of %d (interleaved)\n", links, h,
              steps, repeats);
  std::printf("  driver  (MakeConstrainedRhs + ErkFixedStepDriver): %9.1f us/step  %s\n",
              1e6 * best_driver, solver_driver.c_str());
  std::printf("  ErkPlugin on the user's ERKStep:                   %9.1f us/step  %s\n",
              1e6 * best_erk, solver_erk.c_str());
  std::printf("  ArkStepPlugin on the user's ARKStep:               %9.1f us/step  %s\n",
              1e6 * best_ark, solver_ark.c_str());
  std::printf("ratio ErkPlugin / driver = %.3f, ArkStepPlugin / driver = %.3f (target <= 1.3)\n",
              best_erk / best_driver, best_ark / best_driver);
  return 0;
}
