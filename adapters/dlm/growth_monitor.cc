// SPDX-License-Identifier: BSD-3-Clause
// The violation-growth limit of a run.
#include "dlm/internal/growth_monitor.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dlm {

bool GrowthLimits::IsValid(std::string* why) const {
  if (!(growth == 0.0 || (growth > 1.0 && std::isfinite(growth)))) {
    std::ostringstream os;
    os << "growth limit " << growth << ": expected 0 (off) or a finite factor > 1";
    *why = os.str();
    return false;
  }
  if (!(floor > 0.0) || !std::isfinite(floor)) {
    std::ostringstream os;
    os << "growth floor " << floor << ": expected a positive finite violation";
    *why = os.str();
    return false;
  }
  return true;
}

void GrowthMonitor::Start(const RhsCounters& counters, double t0) {
  t0_ = t0;
  start_P_ = counters.max_abs_P;
  start_V_ = counters.max_abs_V;
  limit_P_ = std::max(limits_.growth * start_P_, limits_.floor);
  limit_V_ = std::max(limits_.growth * start_V_, limits_.floor);
}

std::string GrowthMonitor::Check(const RhsCounters& counters, double t, long step,
                                 double h) const {
  if (limits_.growth == 0.0) return {};
  const bool P_grew = !(counters.max_abs_P <= limit_P_);  // NaN counts as growth
  const bool V_grew = !(counters.max_abs_V <= limit_V_);
  if (!P_grew && !V_grew) return {};
  std::ostringstream os;
  os << "at t = " << t << " (step " << step << ") the constraint violation "
     << (P_grew ? "|P|" : "|V|") << " = " << (P_grew ? counters.max_abs_P : counters.max_abs_V)
     << " exceeds its limit " << (P_grew ? limit_P_ : limit_V_) << " (" << limits_.growth
     << " × its value " << (P_grew ? start_P_ : start_V_) << " at t = " << t0_ << ", at least "
     << limits_.floor << "): the solution is blowing up; the step h = " << h
     << " is probably too large for the stability of the method on this problem — use a "
        "smaller --step, or error control with --rtol/--atol";
  return os.str();
}

}  // namespace dlm
