// Start states and right-hand sides of problem instances.
#include "problems/problem.h"

#include <sstream>

#include "dlm/error.h"
#include "dlm/first_order_rhs.h"
#include "dlm/mechanical_rhs.h"
#include "dlm/sparse_mechanical_rhs.h"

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
  if (is_mechanical()) {
    if (mechanical->HasSparseJacobian() && mechanical->MassBlockSize() > 0) {
      return std::make_unique<SparseMechanicalRhs>(*mechanical, options);
    }
    const LinearSolverKind kind = options.linear_solver.kind;
    if (kind != LinearSolverKind::kDense && kind != LinearSolverKind::kAuto) {
      throw Error(ReturnCode::kIllInput,
                  std::string("--linear-solver ") + ToString(kind) +
                      ": this model declares no sparsity pattern, so only the dense path "
                      "applies (--linear-solver dense or auto)");
    }
    return std::make_unique<MechanicalRhs>(*mechanical, options);
  }
  return std::make_unique<FirstOrderRhs>(*first_order, options);
}

}  // namespace dlm
