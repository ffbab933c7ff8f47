// SPDX-License-Identifier: BSD-3-Clause
// spd_solver_benchmark: what one Factorize + Solve(2 columns) costs per row of S = C M⁻¹ Cᵀ for
// every SpdSolver back end (spd_solver.h), on the two shapes dlm meets:
//
//   Chain/<back end>/<n>   a chain of n rods (unit masses, random angles): S is tridiagonal,
//                          n = 1e3, 1e4, 1e5, 1e6 (dense only at 1e3: n³/3 flops);
//   Net/<back end>/<K>     a K×K net of rods between grid neighbours (jittered grid): n =
//                          2K(K−1) rows, each coupled to up to 6 others; K = 10, 30, 100, 200
//                          (dense to K = 30, banded to K = 100: its RCM bandwidth grows like
//                          2K, its cost like n K²).
//
// Each iteration factorises one of two value sets in the analysed pattern (alternating) and
// solves a two-column right-hand side (including one n×2 copy to reset it). At the end of the
// run it prints, per shape and size, the CPU time per row of every back end and its ratio to
// the fastest back end measured in the same run (auto is listed, not ranked). With
// --benchmark_repetitions=N the table uses the median aggregates.
//
//   cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
//   cmake --build build --target spd_solver_benchmark
//   build/benchmarks/spd_solver_benchmark [--benchmark_filter=Chain] [--benchmark_min_time=1]
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "dlm/error.h"
#include "dlm/internal/spd_solver.h"
#include "ratio_reporter.h"
#include "support/rod_matrices.h"

namespace {

using dlm::LinearSolverKind;
using dlm::SparseMatrix;
using Index = std::int64_t;

const LinearSolverKind kKinds[] = {LinearSolverKind::kDense, LinearSolverKind::kBanded,
                                   LinearSolverKind::kCholesky, LinearSolverKind::kKlu,
                                   LinearSolverKind::kAuto};
const Index kChainSizes[] = {1000, 10000, 100000, 1000000};
const Index kNetSizes[] = {10, 30, 100, 200};
constexpr Index kDenseMaxRows = 2000;
constexpr Index kBandedMaxNet = 100;

// Two value sets of one shape and size, built on first use and kept for the run.
const std::vector<SparseMatrix>& Values(const std::string& shape, Index size) {
  static std::map<std::pair<std::string, Index>, std::vector<SparseMatrix>> cache;
  auto& values = cache[{shape, size}];
  if (values.empty()) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(size));
    for (int s = 0; s < 2; ++s) {
      values.push_back(shape == "Chain" ? dlm::testing::ChainRodMatrix(size, rng)
                                        : dlm::testing::NetRodMatrix(size, rng));
    }
  }
  return values;
}

Index Rows(const std::string& shape, Index size) {
  return shape == "Chain" ? size : 2 * size * (size - 1);
}

std::string Name(const std::string& shape, LinearSolverKind kind, Index size) {
  return shape + "/" + dlm::ToString(kind) + "/" + std::to_string(size);
}

void BM_FactorizeSolve(benchmark::State& state, std::string shape, LinearSolverKind kind,
                       Index size) {
  const std::vector<SparseMatrix>& values = Values(shape, size);
  const Index n = values.front().rows();
  dlm::LinearSolverOptions options;
  options.kind = kind;
  std::unique_ptr<dlm::SpdSolver> solver = dlm::SpdSolver::Create(options);
  solver->Analyze(values.front());
  const dlm::Matrix B0 = dlm::Matrix::Random(n, 2);
  dlm::Matrix B(n, 2);
  std::size_t i = 0;
  for (auto _ : state) {
    if (!solver->Factorize(values[i++ % values.size()])) {
      state.SkipWithError(solver->Diagnose().c_str());
      break;
    }
    B = B0;
    solver->Solve(B);
    benchmark::DoNotOptimize(B.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["n"] = benchmark::Counter(static_cast<double>(n));
  // CPU time per row (seconds, shown with an SI prefix).
  state.counters["per_row"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate |
                                                     benchmark::Counter::kInvert);
}

bool Runs(const std::string& shape, LinearSolverKind kind, Index size) {
  if (kind == LinearSolverKind::kDense) return Rows(shape, size) <= kDenseMaxRows;
  if (kind == LinearSolverKind::kBanded && shape == "Net") return size <= kBandedMaxNet;
  return true;
}

void RegisterAll(dlm::bench::RatioReporter* reporter) {
  for (const auto& [shape, sizes] :
       {std::make_pair(std::string("Chain"),
                       std::vector<Index>(std::begin(kChainSizes), std::end(kChainSizes))),
        std::make_pair(std::string("Net"),
                       std::vector<Index>(std::begin(kNetSizes), std::end(kNetSizes)))}) {
    for (Index size : sizes) {
      for (LinearSolverKind kind : kKinds) {
        if (!Runs(shape, kind, size)) continue;
        const std::string name = Name(shape, kind, size);
        benchmark::RegisterBenchmark(name.c_str(), BM_FactorizeSolve, shape, kind, size)
            ->Unit(benchmark::kMicrosecond);
        reporter->SetItemsPerIteration(name, static_cast<double>(Rows(shape, size)));
      }
    }
  }
}

void PrintTable(std::FILE* out, const dlm::bench::RatioReporter& reporter, const std::string& shape,
                const Index* sizes, std::size_t count) {
  std::fprintf(out,
               "\n%s: CPU ns per row of S for Factorize + Solve(2 columns); ratio to the "
               "fastest back end at that size\n",
               shape.c_str());
  std::fprintf(out, "%10s %10s", shape == "Chain" ? "n" : "K", "rows");
  for (LinearSolverKind kind : kKinds) std::fprintf(out, " %18s", dlm::ToString(kind));
  std::fprintf(out, "\n");
  for (std::size_t s = 0; s < count; ++s) {
    const Index size = sizes[s];
    double best = -1.0;
    for (LinearSolverKind kind : kKinds) {
      if (kind == LinearSolverKind::kAuto) continue;
      const double t = reporter.SecondsPerItem(Name(shape, kind, size));
      if (t > 0.0 && (best < 0.0 || t < best)) best = t;
    }
    std::fprintf(out, "%10lld %10lld", static_cast<long long>(size),
                 static_cast<long long>(Rows(shape, size)));
    for (LinearSolverKind kind : kKinds) {
      const double t = reporter.SecondsPerItem(Name(shape, kind, size));
      if (t <= 0.0 || best <= 0.0) {
        std::fprintf(out, " %18s", "-");
      } else {
        std::fprintf(out, " %9.1f (%5.2fx)", t * 1e9, t / best);
      }
    }
    std::fprintf(out, "\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  const bool to_stderr = dlm::bench::NonConsoleFormat(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  dlm::bench::RatioReporter reporter(benchmark::CreateDefaultDisplayReporter());
  RegisterAll(&reporter);
  try {
    benchmark::RunSpecifiedBenchmarks(&reporter);
  } catch (const dlm::Error& e) {
    std::fprintf(stderr, "spd_solver_benchmark: %s\n", e.what());
    benchmark::Shutdown();
    return 1;
  }
  std::FILE* out = to_stderr ? stderr : stdout;
  PrintTable(out, reporter, "Chain", kChainSizes, std::size(kChainSizes));
  PrintTable(out, reporter, "Net", kNetSizes, std::size(kNetSizes));
  std::fprintf(out,
               "('-': not run: dense above %lld rows, banded on nets above K = %lld, or "
               "filtered out)\n",
               static_cast<long long>(kDenseMaxRows), static_cast<long long>(kBandedMaxNet));
  std::fflush(out);
  benchmark::Shutdown();
  return 0;
}
