// SPDX-License-Identifier: BSD-3-Clause
// The ratio tables read the lower envelope of each sweep (compare_ratios.h, LowerEnvelopeAt): a
// run that is slower than one of smaller error does not count, the envelope is interpolated in
// log-log between its two runs that bracket the target, a sweep entirely below the target is
// charged its cheapest run, and one that never reaches it gives NaN; the fastest variant of a
// baseline wins its row of the table.
#include "drivers/compare_ratios.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace dlm {
namespace {

TEST(LowerEnvelope, SkipsDominatedRunsAndInterpolatesInLogLog) {
  // Loose to tight: (1e-3, 1 ms), (1e-5, 4 ms), a dominated (1e-6, 9 ms), (1e-7, 8 ms).
  const std::vector<ErrorTime> sweep = {{1e-3, 1e-3}, {1e-5, 4e-3}, {1e-6, 9e-3}, {1e-7, 8e-3}};
  const EnvelopeAt at = LowerEnvelopeAt(sweep, 1e-6);
  // Between (1e-5, 4 ms) and (1e-7, 8 ms), halfway in log error: √(4 · 8) ms.
  EXPECT_EQ(at.below, 3);
  EXPECT_EQ(at.above, 1);
  EXPECT_NEAR(at.seconds, std::sqrt(4e-3 * 8e-3), 1e-12);
  EXPECT_NEAR(at.fraction, 0.5, 1e-12);
  EXPECT_NEAR(at.Interpolate(800.0, 200.0), 400.0, 1e-9);  // steps between the same two runs
  // The first-point-under-the-target rule would have charged the dominated run's segment.
  EXPECT_GT(InterpolatedTime(sweep, 1e-6), at.seconds);
}

TEST(LowerEnvelope, ChargesTheCheapestRunBelowAndNothingAboveTheSweep) {
  const std::vector<ErrorTime> sweep = {{1e-7, 2e-3}, {1e-8, 3e-3}, {NAN, 1e-3}, {1e-9, -1.0}};
  EXPECT_DOUBLE_EQ(LowerEnvelopeAt(sweep, 1e-4).seconds, 2e-3);
  EXPECT_EQ(LowerEnvelopeAt(sweep, 1e-4).above, -1);
  EXPECT_TRUE(std::isnan(LowerEnvelopeAt(sweep, 1e-9).seconds));  // 1e-9 only with a bad time
}

TEST(RatioTables, TheFastestVariantOfABaselineIsTaken) {
  auto row = [](const char* solver, const char* method, double knob, double error, double t) {
    Row r;
    r.spec = {solver, "x", method, "rtol", {}};
    r.knob_value = knob;
    r.err_x = r.err_y = error;
    r.wall = r.wall_min = r.wall_max = t;
    return r;
  };
  const std::vector<Row> rows = {row("ida-ggl", "bdf", 1e-4, 1e-3, 1e-3),
                                 row("ida-ggl", "bdf", 1e-7, 1e-7, 4e-3),
                                 row("ida-ggl", "bdf-h-scaled", 1e-4, 1e-3, 2e-3),
                                 row("ida-ggl", "bdf-h-scaled", 1e-7, 1e-7, 8e-3),
                                 row("dlm", "rk4", 1e-2, 1e-3, 1e-4),
                                 row("dlm", "rk4", 1e-3, 1e-9, 2e-4)};
  const std::vector<RatioLine> lines = RatioTables(rows);
  ASSERT_FALSE(lines.empty());
  for (const RatioLine& l : lines) {
    if (l.target != 1e-5 || l.match != MatchOn::kPositions) continue;
    EXPECT_EQ(l.fastest_ida_config, "ida-ggl/x/bdf/rtol");
    EXPECT_NEAR(l.fastest_ida, std::pow(1e-3, 0.5) * std::pow(4e-3, 0.5), 1e-12);
  }
}

}  // namespace
}  // namespace dlm
