// SPDX-License-Identifier: BSD-3-Clause
// A progress line for the long commands of the dlm program (compare, bench, paper, long runs):
//
//   dlm compare: 42% (rows 21/50), ETA 1m05s
//
// rewritten in place with '\r' on standard error, and only when standard error is a terminal and
// the command was not given --quiet: a pipe, a file or a CI log gets nothing. The first update
// draws the line, later ones redraw it at most 1/kInterval times a second, and the line is erased
// when the command ends. The ETA is the elapsed time scaled by the work left: (total − done) / done ·
// elapsed. Called from a command's loop (per output, per row, per run), never from an RHS.
#ifndef DLM_APPS_CLI_PROGRESS_H_
#define DLM_APPS_CLI_PROGRESS_H_

#include <functional>
#include <ostream>
#include <string>

namespace dlm {

class ProgressReporter {
 public:
  // Seconds on a monotonic clock.
  using Clock = std::function<double()>;
  // Seconds between redraws (at most 10 a second).
  static constexpr double kInterval = 0.1;

  // On standard error; enabled when !quiet and standard error is a terminal. `label` starts the
  // line ("dlm compare"), `what` names the units of `total` ("rows", "t"), total > 0.
  ProgressReporter(std::string label, std::string what, double total, bool quiet);
  // For tests: always enabled, writes to *out, reads the time from `now`.
  ProgressReporter(std::string label, std::string what, double total, std::ostream* out,
                   Clock now);
  // Erases the line (Finish).
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  // True when the line is drawn at all (a terminal and no --quiet).
  bool enabled() const { return enabled_; }
  // Reports `done` units of the total (clamped to [0, total]); draws the line at the first call,
  // then redraws it when kInterval has passed since the last draw.
  void Update(double done);
  // The units done so far.
  double done() const { return done_; }
  // Update(done + amount).
  void Advance(double amount = 1.0) { Update(done_ + amount); }
  // When enabled: erases the line, writes `line` and a newline to the same stream (a log line of
  // the command), and draws the progress line again below it if it was on the screen. Nothing
  // when disabled.
  void Print(const std::string& line);
  // Erases the line, if drawn: call before writing to standard output, which may be the same
  // terminal.
  void Clear();
  // Erases the line; later calls draw nothing.
  void Finish();

  // The line's text for `done` of `total` after `elapsed` seconds, e.g.
  // "dlm run: 32% (t 3.2/10), ETA 4s"; "ETA --" while nothing is done.
  static std::string Format(const std::string& label, const std::string& what, double done,
                            double total, double elapsed);

 private:
  void Draw(double now);

  std::string label_, what_;
  double total_;
  std::ostream* out_;
  Clock now_;
  bool enabled_;
  double start_ = 0.0;
  double last_draw_ = 0.0;  // time of the last draw (when ever_drawn_)
  bool ever_drawn_ = false;
  double done_ = 0.0;
  size_t drawn_ = 0;  // characters of the line on the screen; 0: none
};

}  // namespace dlm

#endif  // DLM_APPS_CLI_PROGRESS_H_
