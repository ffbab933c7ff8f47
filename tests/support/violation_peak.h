// SPDX-License-Identifier: BSD-3-Clause
// The largest constraint violations over a window of a run's outputs: what the numerical tests of
// promise 1 (no accumulation) compare between an early and a late window.
#ifndef DLM_TESTS_SUPPORT_VIOLATION_PEAK_H_
#define DLM_TESTS_SUPPORT_VIOLATION_PEAK_H_

#include <algorithm>
#include <cstddef>

namespace dlm {
namespace testing {

// Largest ‖P‖∞ and ‖V‖∞ (V: the velocity-level residuals) over a window.
struct Peak {
  double P = 0.0;
  double V = 0.0;
};

// The peak over the outputs i = 0 … count − 1 whose time t(i) lies in [t_from − slack,
// t_to + slack]; P(i), V(i) are that output's ‖P‖∞ and ‖V‖∞.
template <typename T, typename P, typename V>
Peak MaxOver(std::size_t count, T t, P abs_P, V abs_V, double t_from, double t_to,
             double slack = 0.0) {
  Peak peak;
  for (std::size_t i = 0; i < count; ++i) {
    if (t(i) < t_from - slack || t(i) > t_to + slack) continue;
    peak.P = std::max(peak.P, abs_P(i));
    peak.V = std::max(peak.V, abs_V(i));
  }
  return peak;
}

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_VIOLATION_PEAK_H_
