// SPDX-License-Identifier: BSD-3-Clause
// The IDA baseline's formulation names and the checks of IdaOptions (ida_baseline.h).
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "baselines/ida_baseline.h"
#include "dlm/internal/option_checks.h"

namespace dlm {

const char* ToString(IdaFormulation formulation) {
  switch (formulation) {
    case IdaFormulation::kIndex3:
      return "ida-index3";
    case IdaFormulation::kIndex2:
      return "ida-index2";
    case IdaFormulation::kGgl:
      return "ida-ggl";
  }
  return "unknown";
}

bool FromString(const std::string& name, IdaFormulation* formulation) {
  for (IdaFormulation f :
       {IdaFormulation::kIndex3, IdaFormulation::kIndex2, IdaFormulation::kGgl}) {
    if (name == ToString(f)) {
      *formulation = f;
      return true;
    }
  }
  return false;
}

std::vector<std::string> IdaFormulationNames() {
  return {ToString(IdaFormulation::kIndex3), ToString(IdaFormulation::kIndex2),
          ToString(IdaFormulation::kGgl)};
}

bool IdaOptions::IsValid(std::string* why) const {
  std::ostringstream os;
  auto non_negative = internal::NonNegativeFinite;
  if (const std::string tolerances = internal::ToleranceProblem(rtol, atol); !tolerances.empty()) {
    os << tolerances;
  } else if (!non_negative(multiplier_atol)) {
    os << "multiplier_atol = " << multiplier_atol
       << ": expected 0 (same as atol) or a positive finite number";
  } else if (!non_negative(mu_atol)) {
    os << "mu_atol = " << mu_atol << ": expected 0 (same as multiplier_atol) or a positive "
       << "finite number";
  } else if (formulation == IdaFormulation::kIndex3 && exclude_index3_velocities && !suppress_alg) {
    os << "exclude_index3_velocities needs suppress_alg = true (IDA leaves out of the error "
          "test exactly the components its id vector marks 0, the multipliers included)";
  } else if (max_order < 1 || max_order > 5) {
    os << "max_order = " << max_order << ": expected 1 … 5 (BDF orders of IDA)";
  } else if (max_steps <= 0) {
    os << "max_steps = " << max_steps << ": expected a positive number";
  } else if (!(fixed_step_max > 1.0) || !std::isfinite(fixed_step_max)) {
    os << "fixed_step_max = " << fixed_step_max << ": expected a finite number > 1";
  } else if (!non_negative(initial_step)) {
    os << "initial_step = " << initial_step << ": expected 0 (automatic) or a positive number";
  } else if (!non_negative(max_step)) {
    os << "max_step = " << max_step << ": expected 0 (unlimited) or a positive number";
  } else if (linear_solver != "dense" && linear_solver != "klu") {
    os << "linear_solver = \"" << linear_solver << "\": expected \"dense\" or \"klu\"";
  } else {
    return true;
  }
  *why = os.str();
  return false;
}

}  // namespace dlm
