// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The wall-clock time of an integration as RunSummary::wall_seconds reports it: from just
/// before the first step (after the integrator's memory and the start values are set up) to the
/// end of the last step, with the time spent inside output callbacks left out. Model
/// construction and symbolic analysis happen before a run starts and are never counted. Every
/// stepper — the drivers and the baselines' adapter — measures with this one class.
#ifndef DLM_RUN_CLOCK_H_
#define DLM_RUN_CLOCK_H_

#include <chrono>

namespace dlm {

/// A stopwatch that can be paused (see the top of this file). Steady clock; no allocation.
class RunClock {
 public:
  /// Starts (or restarts) the clock at zero.
  void Start();
  /// The seconds counted so far: the running time since Start without the paused spans.
  double Seconds() const;

  /// Runs f() with the clock paused (also when f throws): for output callbacks.
  template <typename F>
  void Excluding(F&& f) {
    Pause pause(this);
    f();
  }

 private:
  using Clock = std::chrono::steady_clock;
  /// Pauses the clock for its lifetime.
  class Pause {
   public:
    explicit Pause(RunClock* clock);
    ~Pause();
    Pause(const Pause&) = delete;
    Pause& operator=(const Pause&) = delete;

   private:
    RunClock* clock_;
    Clock::time_point paused_at_;
  };

  Clock::time_point started_ = Clock::now();
  Clock::duration paused_ = Clock::duration::zero();
};

}  // namespace dlm

#endif  // DLM_RUN_CLOCK_H_
