// SPDX-License-Identifier: BSD-3-Clause
// The progress line of the long dlm commands.
#include "apps/cli/progress.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <utility>

namespace dlm {
namespace {

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// "4s", "1m05s", "2h03m".
std::string Duration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char text[32];
  if (s < 60) {
    std::snprintf(text, sizeof text, "%lds", s);
  } else if (s < 3600) {
    std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(text, sizeof text, "%ldh%02ldm", s / 3600, (s % 3600) / 60);
  }
  return text;
}

}  // namespace

ProgressReporter::ProgressReporter(std::string label, std::string what, double total, bool quiet)
    : ProgressReporter(std::move(label), std::move(what), total, &std::cerr, SteadySeconds) {
  enabled_ = !quiet && isatty(STDERR_FILENO) == 1;
}

ProgressReporter::ProgressReporter(std::string label, std::string what, double total,
                                   std::ostream* out, Clock now)
    : label_(std::move(label)),
      what_(std::move(what)),
      total_(total),
      out_(out),
      now_(std::move(now)),
      enabled_(true) {
  start_ = now_();
}

ProgressReporter::~ProgressReporter() { Finish(); }

void ProgressReporter::Update(double done) {
  done_ = std::clamp(done, 0.0, total_);
  if (!enabled_) return;
  const double now = now_();
  if (!ever_drawn_ || now - last_draw_ >= kInterval) Draw(now);
}

void ProgressReporter::Print(const std::string& line) {
  if (!enabled_) return;
  const bool was_drawn = drawn_ > 0;
  Clear();
  *out_ << line << '\n' << std::flush;
  if (was_drawn) Draw(now_());
}

void ProgressReporter::Clear() {
  if (drawn_ == 0) return;
  *out_ << '\r' << std::string(drawn_, ' ') << '\r' << std::flush;
  drawn_ = 0;
}

void ProgressReporter::Finish() {
  Clear();
  enabled_ = false;
}

void ProgressReporter::Draw(double now) {
  const std::string text = Format(label_, what_, done_, total_, now - start_);
  // Pad with spaces over a longer previous line.
  *out_ << '\r' << text << std::string(drawn_ > text.size() ? drawn_ - text.size() : 0, ' ')
        << std::flush;
  drawn_ = std::max(drawn_, text.size());
  last_draw_ = now;
  ever_drawn_ = true;
}

std::string ProgressReporter::Format(const std::string& label, const std::string& what,
                                     double done, double total, double elapsed) {
  const double fraction = total > 0.0 ? std::clamp(done / total, 0.0, 1.0) : 0.0;
  char text[160];
  std::snprintf(text, sizeof text, "%s: %d%% (%s %.4g/%.4g), ETA ", label.c_str(),
                static_cast<int>(std::floor(100.0 * fraction)), what.c_str(), done, total);
  const std::string eta = done > 0.0 ? Duration(elapsed * (total - done) / done) : "--";
  return text + eta;
}

}  // namespace dlm
