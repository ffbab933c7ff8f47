// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Checks shared by the IsValid functions of the integrators' option structs (the CVODE Adams
/// driver and plugin, the adaptive ERK driver, the IDA and CVODE baselines). Each returns "" when
/// the values are usable and otherwise the message IsValid reports for the first that is not,
/// "<name> = <value>: expected …".
#ifndef DLM_OPTION_CHECKS_H_
#define DLM_OPTION_CHECKS_H_

#include <cmath>
#include <sstream>
#include <string>

namespace dlm {
namespace internal {

/// True when v > 0 and v is finite.
inline bool PositiveFinite(double v) { return v > 0.0 && std::isfinite(v); }

/// True when v ≥ 0 and v is finite.
inline bool NonNegativeFinite(double v) { return v >= 0.0 && std::isfinite(v); }

/// The relative and absolute tolerances of an error-controlled integrator: both positive finite.
inline std::string ToleranceProblem(double rtol, double atol) {
  std::ostringstream os;
  if (!PositiveFinite(rtol)) {
    os << "rtol = " << rtol << ": expected a positive finite number";
  } else if (!PositiveFinite(atol)) {
    os << "atol = " << atol << ": expected a positive finite number";
  }
  return os.str();
}

/// The start phase of CVODE Adams (driver and plugin; docs/sundials.md): its error tolerance
/// (named `tolerance_name`) positive finite, its step size ≥ 0 (0: automatic) and finite, and at
/// least one step.
inline std::string StartPhaseProblem(const char* tolerance_name, double tolerance,
                                     double start_step, int max_start_steps) {
  std::ostringstream os;
  if (!PositiveFinite(tolerance)) {
    os << tolerance_name << " = " << tolerance << ": expected a positive finite number";
  } else if (!NonNegativeFinite(start_step)) {
    os << "start_step = " << start_step << ": expected 0 (automatic) or a positive number";
  } else if (max_start_steps < 1) {
    os << "max_start_steps = " << max_start_steps << ": expected at least 1";
  }
  return os.str();
}

}  // namespace internal
}  // namespace dlm

#endif  // DLM_OPTION_CHECKS_H_
