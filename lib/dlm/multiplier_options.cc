// Validation of the multiplier options.
#include "dlm/multiplier_options.h"

#include <cmath>
#include <sstream>

namespace dlm {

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
  } else if (!linear_solver.IsValid(why)) {
    return false;
  } else {
    return true;
  }
  if (why != nullptr) *why = os.str();
  return false;
}

}  // namespace dlm
