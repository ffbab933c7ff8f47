// SPDX-License-Identifier: BSD-3-Clause
// A Google Benchmark reporter for programs that print, at the end of their run, ratios between
// benchmarks measured in that same run (docs/style.md: "speed lives in benchmarks, which print
// ratios measured in one run"). It forwards everything to the library's display reporter (so
// that --benchmark_format and --benchmark_color are honoured) and keeps the CPU time per item
// of each benchmark whose name has been given an item count: the median aggregate when
// repetitions produce one, else the mean over the plain runs. Header-only; the approach is the
// one step_cost_benchmark.cc introduced.
#ifndef DLM_BENCHMARKS_RATIO_REPORTER_H_
#define DLM_BENCHMARKS_RATIO_REPORTER_H_

#include <cstring>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

namespace dlm {
namespace bench {

class RatioReporter : public benchmark::BenchmarkReporter {
 public:
  // `display` is owned by the library (benchmark::CreateDefaultDisplayReporter()).
  explicit RatioReporter(benchmark::BenchmarkReporter* display) : display_(display) {}

  // Items (rows, steps, evaluations) per benchmark iteration of the benchmark `name` (its
  // function name, without aggregate suffixes): what the time per iteration is divided by.
  void SetItemsPerIteration(const std::string& name, double items) { items_[name] = items; }

  bool ReportContext(const Context& context) override { return display_->ReportContext(context); }

  void ReportRuns(const std::vector<Run>& reports) override {
    display_->ReportRuns(reports);
    for (const Run& run : reports) {
      if (run.error_occurred || run.iterations <= 0) continue;
      const std::string& name = run.run_name.function_name;
      const auto items = items_.find(name);
      if (items == items_.end()) continue;
      // Seconds per item.
      const double seconds = run.GetAdjustedCPUTime() /
                             benchmark::GetTimeUnitMultiplier(run.time_unit) / items->second;
      if (run.run_type == Run::RT_Aggregate) {
        if (run.aggregate_name == "median") median_[name] = seconds;
      } else {
        plain_[name].push_back(seconds);
      }
    }
  }

  void Finalize() override { display_->Finalize(); }

  // Seconds per item of `name`, or a negative value when it did not run (filtered out, failed
  // or skipped).
  double SecondsPerItem(const std::string& name) const {
    const auto median = median_.find(name);
    if (median != median_.end()) return median->second;
    const auto plain = plain_.find(name);
    if (plain == plain_.end() || plain->second.empty()) return -1.0;
    double sum = 0.0;
    for (double s : plain->second) sum += s;
    return sum / static_cast<double>(plain->second.size());
  }

 private:
  benchmark::BenchmarkReporter* display_;
  std::map<std::string, double> items_;
  std::map<std::string, double> median_;
  std::map<std::string, std::vector<double>> plain_;
};

// True when argv asks for a display format other than the console's: the ratio table then goes
// to standard error so that JSON/CSV output stays parseable.
inline bool NonConsoleFormat(int argc, char** argv) {
  const char* const flag = "--benchmark_format=";
  bool other = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], flag, std::strlen(flag)) == 0) {
      other = std::strcmp(argv[i] + std::strlen(flag), "console") != 0;
    }
  }
  return other;
}

}  // namespace bench
}  // namespace dlm

#endif  // DLM_BENCHMARKS_RATIO_REPORTER_H_
