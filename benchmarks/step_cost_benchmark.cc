// SPDX-License-Identifier: BSD-3-Clause
// step_cost_benchmark: what the discrete multiplier costs per step against the classical one
// (docs/method.md §4, promise 5: "per step it costs about what the classical formulation costs").
// On the pendulum (m = 1, l = 1, g = 9.8, start x = (1, 0) at rest, h = 0.01) it measures
//
//   Run/<method>/<formulation>       a whole fixed-step run of kRunSteps steps through
//                                    ErkFixedStepDriver (ARKODE ERKStep; setup included,
//                                    amortised over the steps), for merson and rk4;
//   Evaluate/<formulation>           one MechanicalRhs::Evaluate alone (BeginStep once,
//                                    outside the loop); the evaluation does not depend on the
//                                    method,
//
// each for the discrete and the classical formulation, and prints at the end of the same run
// the ratio discrete/classical of the CPU time per step (per evaluation). With
// --benchmark_repetitions=N the ratios use the median aggregates.
//
//   cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
//   cmake --build build --target step_cost_benchmark
//   build/benchmarks/step_cost_benchmark [--benchmark_repetitions=5] [--benchmark_filter=Run]
//
// The usual Google Benchmark flags apply. The ratio table goes to standard output, or to
// standard error when --benchmark_format is not "console" (so that JSON/CSV stay parseable).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dlm/internal/mechanical_rhs.h"
#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/error.h"
#include "dlm/formulation.h"
#include "problems/pendulum.h"
#include "ratio_reporter.h"

namespace {

constexpr double kMass = 1.0;
constexpr double kLength = 1.0;
constexpr double kGravity = 9.8;
constexpr double kStep = 0.01;
constexpr long kRunSteps = 1000;
const char* const kMethods[] = {"merson", "rk4"};
const dlm::Formulation kFormulations[] = {dlm::Formulation::kDiscrete,
                                          dlm::Formulation::kClassical};

// (x, y) = ((l, 0), (0, 0)).
dlm::Vector StartState() {
  dlm::Vector state = dlm::Vector::Zero(4);
  state[0] = kLength;
  return state;
}

dlm::MultiplierOptions RhsOptions(dlm::Formulation formulation) {
  dlm::MultiplierOptions options;
  options.formulation = formulation;
  return options;
}

// Items (steps, evaluations) per benchmark iteration, by benchmark name: what the ratios divide
// the time per iteration by.
std::map<std::string, double>& ItemsPerIteration() {
  static std::map<std::string, double> items;
  return items;
}

void BM_Run(benchmark::State& state, std::string method, dlm::Formulation formulation) {
  const dlm::Pendulum pendulum(kMass, kLength, kGravity);
  dlm::MechanicalRhs rhs(pendulum, RhsOptions(formulation));
  dlm::FixedStepOptions stepping;
  stepping.method = method;
  stepping.h = kStep;
  dlm::ErkFixedStepDriver driver(&rhs, stepping);
  const dlm::Vector start = StartState();

  long rhs_evals = 0;
  for (auto _ : state) {
    dlm::RunSummary summary = driver.Run(0.0, start, kRunSteps, kRunSteps, nullptr);
    if (!summary.ok() || summary.steps != kRunSteps) {
      state.SkipWithError(("run failed: " + summary.message).c_str());
      break;
    }
    rhs_evals = summary.rhs_evals;
    benchmark::DoNotOptimize(summary);
  }
  state.SetItemsProcessed(state.iterations() * kRunSteps);
  // Time per step (seconds, shown with an SI prefix) and evaluations per step.
  state.counters["per_step"] = benchmark::Counter(
      static_cast<double>(kRunSteps),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["evals_per_step"] =
      benchmark::Counter(static_cast<double>(rhs_evals) / static_cast<double>(kRunSteps));
}

void BM_Evaluate(benchmark::State& state, dlm::Formulation formulation) {
  const dlm::Pendulum pendulum(kMass, kLength, kGravity);
  dlm::MechanicalRhs rhs(pendulum, RhsOptions(formulation));
  const dlm::Vector start = StartState();
  dlm::Vector state_dot(rhs.state_size());
  rhs.BeginStep(0.0, start.data(), kStep);
  for (auto _ : state) {
    rhs.Evaluate(0.0, start.data(), state_dot.data());
    benchmark::DoNotOptimize(state_dot.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

std::string RunName(const std::string& method, dlm::Formulation formulation) {
  return "Run/" + method + "/" + dlm::ToString(formulation);
}

std::string EvaluateName(dlm::Formulation formulation) {
  return std::string("Evaluate/") + dlm::ToString(formulation);
}

void RegisterAll() {
  for (const char* method : kMethods) {
    for (dlm::Formulation formulation : kFormulations) {
      const std::string name = RunName(method, formulation);
      benchmark::RegisterBenchmark(name.c_str(), BM_Run, std::string(method), formulation)
          ->Unit(benchmark::kMicrosecond);
      ItemsPerIteration()[name] = static_cast<double>(kRunSteps);
    }
  }
  for (dlm::Formulation formulation : kFormulations) {
    const std::string name = EvaluateName(formulation);
    benchmark::RegisterBenchmark(name.c_str(), BM_Evaluate, formulation)
        ->Unit(benchmark::kNanosecond);
    ItemsPerIteration()[name] = 1.0;
  }
}

using dlm::bench::RatioReporter;

void PrintRatio(std::FILE* out, const RatioReporter& reporter, const std::string& what,
                const std::string& discrete, const std::string& classical, const char* unit) {
  const double d = reporter.SecondsPerItem(discrete);
  const double c = reporter.SecondsPerItem(classical);
  if (d <= 0.0 || c <= 0.0) {
    std::fprintf(out, "discrete/classical %-34s  not measured (filtered out or failed)\n",
                 what.c_str());
    return;
  }
  std::fprintf(out, "discrete/classical %-34s %6.3fx   (%.1f vs %.1f ns %s)\n", what.c_str(),
               d / c, d * 1e9, c * 1e9, unit);
}

}  // namespace

int main(int argc, char** argv) {
  const bool to_stderr = dlm::bench::NonConsoleFormat(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RegisterAll();

  RatioReporter reporter(benchmark::CreateDefaultDisplayReporter());
  for (const auto& [name, items] : ItemsPerIteration()) reporter.SetItemsPerIteration(name, items);
  try {
    benchmark::RunSpecifiedBenchmarks(&reporter);
  } catch (const dlm::Error& e) {
    std::fprintf(stderr, "step_cost_benchmark: %s\n", e.what());
    benchmark::Shutdown();
    return 1;
  }

  std::FILE* out = to_stderr ? stderr : stdout;
  std::fprintf(out, "\nCPU time, pendulum, h = %g; ratio = discrete / classical\n", kStep);
  for (const char* method : kMethods) {
    PrintRatio(out, reporter, std::string("per-step ratio (") + method + "):",
               RunName(method, dlm::Formulation::kDiscrete),
               RunName(method, dlm::Formulation::kClassical), "per step");
  }
  PrintRatio(out, reporter, "per-evaluation ratio (Evaluate):",
             EvaluateName(dlm::Formulation::kDiscrete),
             EvaluateName(dlm::Formulation::kClassical), "per evaluation");
  std::fflush(out);
  benchmark::Shutdown();
  return 0;
}
