// SPDX-License-Identifier: BSD-3-Clause
// A user's own ERKStep program as the plugin tests meet it: a unit point mass in free fall, its
// SUNDIALS context, state vector and ERKStep memory, before dlm is attached.
#ifndef DLM_TESTS_SUPPORT_ERK_PROGRAM_H_
#define DLM_TESTS_SUPPORT_ERK_PROGRAM_H_

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>

#include <string>

#include "dlm/internal/butcher_tables.h"
#include "dlm/internal/sundials_compat.h"
#include "dlm/internal/sundials_handles.h"

namespace dlm {
namespace testing {

// The program's free-motion RHS: ẋ = y, ẏ = (0, −g) (unit mass), g read from the user data,
// a Data with a member g.
template <typename Data>
int FreeFall(double, N_Vector y, N_Vector ydot, void* user_data) {
  const double* s = N_VGetArrayPointer(y);
  double* d = N_VGetArrayPointer(ydot);
  d[0] = s[2];
  d[1] = s[3];
  d[2] = 0.0;
  d[3] = -static_cast<Data*>(user_data)->g;
  return 0;
}

// ERKStep with `rhs` from x = (x1, 0), y = (0, y2): Butcher table `method`, fixed step h, or for
// h = 0 ERKStep's adaptive steps with rtol = atol = tol.
struct ErkProgram {
  internal::ContextHandle ctx = internal::MakeContext();
  internal::NVectorHandle y;
  internal::ErkStepHandle mem;

  ErkProgram(ARKRhsFn rhs, const std::string& method, double h, double tol, double x1 = 1.0,
             double y2 = 0.0) {
    y.reset(N_VNew_Serial(4, ctx.get()));
    double* s = N_VGetArrayPointer(y.get());
    s[0] = x1, s[1] = 0.0, s[2] = 0.0, s[3] = y2;
    mem.reset(ERKStepCreate(rhs, 0.0, y.get(), ctx.get()));
    internal::ButcherTableHandle table = MakeButcherTable(method);
    ERKStepSetTable(mem.get(), table.get());
    if (h > 0.0) {
      sun::erk::SetFixedStep(mem.get(), h);
    } else {
      sun::erk::SStolerances(mem.get(), tol, tol);
    }
  }
  const double* state() { return N_VGetArrayPointer(y.get()); }
};

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_ERK_PROGRAM_H_
