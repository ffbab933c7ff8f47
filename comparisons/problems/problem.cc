// SPDX-License-Identifier: BSD-3-Clause
// Start states and right-hand sides of problem instances.
#include "problems/problem.h"

#include <sstream>

#include "dlm/constrained_rhs.h"
#include "dlm/error.h"

namespace dlm {

Vector ProblemInstance::StartState(const Vector& x, const Vector& y) const {
  if (is_mechanical()) {
    CheckState(*mechanical, x, y, "start value (--x0/--y0)");
    Vector state(x.size() + y.size());
    state << x, y;
    return state;
  }
  CheckState(first_order->nx(), x, "x", "start value (--x0)");
  if (y.size() != 0) {
    throw Error(ReturnCode::kIllInput,
                "start value (--y0): this is a first-order system; it has no velocities y");
  }
  return x;
}

std::unique_ptr<SteppedRhs> ProblemInstance::MakeRhs(const MultiplierOptions& options) const {
  if (is_mechanical()) return MakeConstrainedRhs(*mechanical, options);
  return MakeConstrainedRhs(*first_order, options);
}

}  // namespace dlm
