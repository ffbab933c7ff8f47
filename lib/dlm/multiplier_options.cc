// SPDX-License-Identifier: BSD-3-Clause
// Validation of the multiplier options.
#include "dlm/multiplier_options.h"

#include <cmath>
#include <sstream>

namespace dlm {

const char* ToString(RankDeficient mode) {
  return mode == RankDeficient::kLeastSquares ? "least-squares" : "error";
}

bool FromString(const std::string& name, RankDeficient* mode) {
  if (name == "error" || name == "least-squares") {
    *mode = name == "error" ? RankDeficient::kError : RankDeficient::kLeastSquares;
    return true;
  }
  return false;
}

std::vector<std::string> RankDeficientNames() { return {"error", "least-squares"}; }

bool MultiplierOptions::IsValid(std::string* why) const {
  std::ostringstream os;
  if (!(alpha >= 0.0) || !std::isfinite(alpha) || !(beta >= 0.0) || !std::isfinite(beta)) {
    os << "Baumgarte gains alpha = " << alpha << ", beta = " << beta
       << ": expected finite numbers >= 0";
  } else if (x_weight == Weighting::kUser && !x_matrix) {
    os << "x_weight is 'user' but no x_matrix callback is set";
  } else if (y_weight == Weighting::kUser && !y_matrix) {
    os << "y_weight is 'user' but no y_matrix callback is set";
  } else if (z_weight == Weighting::kUser && !z_matrix) {
    os << "z_weight is 'user' but no z_matrix callback is set";
  } else if (rank_deficient != RankDeficient::kError &&
             rank_deficient != RankDeficient::kLeastSquares) {
    os << "rank_deficient " << static_cast<int>(rank_deficient)
       << " is not a RankDeficient value (error, least-squares)";
  } else if (!(inconsistency_tolerance > 0.0) || !std::isfinite(inconsistency_tolerance)) {
    os << "inconsistency_tolerance = " << inconsistency_tolerance
       << ": expected a finite number > 0";
  } else if (!linear_solver.IsValid(why)) {
    return false;
  } else {
    return true;
  }
  if (why != nullptr) *why = os.str();
  return false;
}

}  // namespace dlm
