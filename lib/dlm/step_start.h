// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// The step start of docs/method.md §3: what the discrete multiplier freezes at the beginning of a
/// step and holds for every stage of it.
/// \code
///   rhs->BeginStep(t_n, state_n, h);               // rhs: a dlm::SteppedRhs
///   const dlm::StepStart& start = rhs->step_start();
///   double max_abs_P = start.P.lpNorm<Eigen::Infinity>();  // ‖P_n‖∞
/// \endcode
// clang-format on
#ifndef DLM_STEP_START_H_
#define DLM_STEP_START_H_

#include "dlm/core_export.h"
#include "dlm/mechanical_system.h"

namespace dlm {

/// (t_n, h) and the compensation terms of the step [t_n, t_n + h]:
///   P_n = P(x_n, t_n),   V_n = [C(x_n, t_n) y_n − d(x_n, t_n); A(x_n, t_n) y_n − b(x_n, t_n)]
/// (the nonholonomic rows A y − b after the holonomic ones). The discrete multipliers use P_n/h
/// and V_n/h at every stage of the step.
struct DLM_CORE_EXPORT StepStart {
  double t = 0.0;  ///< t_n
  double h = 0.0;  ///< size of the step being served, > 0
  Vector P;        ///< P_n (m = nc)
  Vector V;        ///< V_n (m + nv: holonomic, then velocity-level rows)
};

}  // namespace dlm

#endif  // DLM_STEP_START_H_
