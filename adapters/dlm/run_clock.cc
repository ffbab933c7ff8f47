// SPDX-License-Identifier: BSD-3-Clause
// The one stopwatch of RunSummary::wall_seconds.
#include "dlm/internal/run_clock.h"

namespace dlm {

void RunClock::Start() {
  started_ = Clock::now();
  paused_ = Clock::duration::zero();
}

double RunClock::Seconds() const {
  return std::chrono::duration<double>(Clock::now() - started_ - paused_).count();
}

RunClock::Pause::Pause(RunClock* clock) : clock_(clock), paused_at_(Clock::now()) {}

RunClock::Pause::~Pause() { clock_->paused_ += Clock::now() - paused_at_; }

}  // namespace dlm
