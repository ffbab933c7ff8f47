// SPDX-License-Identifier: BSD-3-Clause
// The shared pieces of `dlm bench scaling` (bench_support.h).
#include "drivers/bench_support.h"

#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "dlm/internal/erk_fixed_step_driver.h"
#include "dlm/error.h"

namespace dlm {
namespace bench {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

const std::vector<std::string>& Columns() {
  static const std::vector<std::string> columns = {"problem",
                                                   "size",
                                                   "constraints",
                                                   "backend",
                                                   "formulation",
                                                   "rhs_seconds",
                                                   "step_seconds",
                                                   "step_seconds_per_constraint",
                                                   "peak_rss_bytes",
                                                   "steps",
                                                   "h",
                                                   "plain_step_seconds",
                                                   "erk_overhead_ratio",
                                                   "tip_error_target",
                                                   "tip_error",
                                                   "wall_seconds",
                                                   "ida_rtol",
                                                   "dlm_h",
                                                   "dlm_tip_error",
                                                   "dlm_wall_seconds",
                                                   "speedup_vs_discrete",
                                                   "note"};
  return columns;
}

Row::Row() : fields_(Columns().size()) {}

Row& Row::Set(const std::string& name, const std::string& value) {
  for (size_t i = 0; i < Columns().size(); ++i) {
    if (Columns()[i] == name) fields_[i] = value;
  }
  return *this;
}

Row& Row::Set(const std::string& name, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return Set(name, std::string(std::isfinite(value) ? buffer : ""));
}

std::string Row::Line() const {
  std::string line;
  for (size_t i = 0; i < fields_.size(); ++i) line += (i ? "," : "") + fields_[i];
  return line;
}

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double PeakRssBytes() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return 1024.0 * std::atof(line.c_str() + 6);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return 1024.0 * static_cast<double>(usage.ru_maxrss);
}

bool Progress(const BenchFlags& flags) { return !flags.quiet && isatty(STDERR_FILENO); }

Vector ChainStart(const Chain& chain) {
  Vector state = Vector::Zero(2 * chain.nq());
  state.head(chain.nq()) = chain.StraightStart(kPi / 4);
  return state;
}

// A plain RK4 loop through the same SteppedRhs: BeginStep, then the four stages.
void PlainRk4(SteppedRhs& rhs, Vector& state, double h, long steps) {
  const Eigen::Index n = state.size();
  Vector k1(n), k2(n), k3(n), k4(n), tmp(n);
  double t = 0.0;
  for (long s = 0; s < steps; ++s) {
    rhs.BeginStep(t, state.data(), h);
    rhs.Evaluate(t, state.data(), k1.data());
    tmp = state + (0.5 * h) * k1;
    rhs.Evaluate(t + 0.5 * h, tmp.data(), k2.data());
    tmp = state + (0.5 * h) * k2;
    rhs.Evaluate(t + 0.5 * h, tmp.data(), k3.data());
    tmp = state + h * k3;
    rhs.Evaluate(t + h, tmp.data(), k4.data());
    state += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    t = static_cast<double>(s + 1) * h;
  }
}

// rk4 by ERKStep: the state at t = steps·h.
Vector ErkRk4(SteppedRhs& rhs, const Vector& start, double h, long steps, RunSummary* summary) {
  FixedStepOptions options;
  options.method = "rk4";
  options.h = h;
  ErkFixedStepDriver driver(&rhs, options);
  Vector end = start;
  *summary = driver.Run(0.0, start, steps, steps, [&](long step, double, const double* state) {
    if (step == steps) end = Eigen::Map<const Vector>(state, start.size());
  });
  if (!summary->ok()) throw Error(summary->status, summary->message);
  return end;
}

}  // namespace bench
}  // namespace dlm
