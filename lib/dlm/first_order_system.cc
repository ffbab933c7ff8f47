// SPDX-License-Identifier: BSD-3-Clause
// Defaults of first-order models.
#include "dlm/first_order_system.h"

namespace dlm {

void FirstOrderSystem::ConstraintTimeTerm(double, ConstVectorRef, VectorRef d) const {
  d.setZero();
}

}  // namespace dlm
