// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Detection of a step size too large for stability. An explicit method beyond its stability
/// limit makes the discrete multiplier's violations grow geometrically from step to step until
/// they overflow; the monitor stops the run long before that, with a message, instead of
/// handing back numbers that look like a result. It reads the RHS counters, which already hold
/// the largest ‖P_n‖∞ and ‖V_n‖∞ over the step starts, so it costs two comparisons per step.
#ifndef DLM_GROWTH_MONITOR_H_
#define DLM_GROWTH_MONITOR_H_

#include <string>

#include "dlm/stepped_rhs.h"
#include "dlm/stepper.h"

namespace dlm {

/// Watches the violations at the step starts of one run against GrowthLimits.
class GrowthMonitor {
 public:
  /// A monitor with these limits; Start() reads the start values.
  explicit GrowthMonitor(const GrowthLimits& limits) : limits_(limits) {}

  /// Sets the limits from the counters after the first BeginStep of a run at time t0.
  void Start(const RhsCounters& counters, double t0);
  /// Empty while the counters' violations stay within the limits; otherwise a sentence naming
  /// the violation, its start value, the time t and step number, and what to do (h: the step).
  std::string Check(const RhsCounters& counters, double t, long step, double h) const;

 private:
  GrowthLimits limits_;
  double t0_ = 0.0;
  double start_P_ = 0.0, start_V_ = 0.0;
  double limit_P_ = 0.0, limit_V_ = 0.0;
};

}  // namespace dlm

#endif  // DLM_GROWTH_MONITOR_H_
