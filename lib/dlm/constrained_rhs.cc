// SPDX-License-Identifier: BSD-3-Clause
// The core's entry point: dense or sparse stepping RHS, chosen from the model.
#include "dlm/constrained_rhs.h"

#include <string>

#include "dlm/internal/augmented_mechanical_rhs.h"
#include "dlm/error.h"
#include "dlm/internal/first_order_rhs.h"
#include "dlm/internal/mechanical_rhs.h"
#include "dlm/internal/sparse_mechanical_rhs.h"

namespace dlm {

std::unique_ptr<SteppedRhs> MakeConstrainedRhs(const MechanicalSystem& system,
                                               const MultiplierOptions& options) {
  const bool user_weighting =
      options.x_weight == Weighting::kUser || options.y_weight == Weighting::kUser;
  const bool structured = system.HasSparseJacobian() && system.MassBlockSize() > 0;
  if (structured && !user_weighting) {
    return std::make_unique<SparseMechanicalRhs>(system, options);
  }
  const LinearSolverKind kind = options.linear_solver.kind;
  if (system.HasSparseJacobian() && system.HasSparseMass() && kind != LinearSolverKind::kDense) {
    if (kind == LinearSolverKind::kKlu || kind == LinearSolverKind::kAuto) {
      return std::make_unique<AugmentedMechanicalRhs>(system, options);
    }
    throw Error(ReturnCode::kIllInput,
                std::string("linear solver ") + ToString(kind) +
                    " (--linear-solver): this model declares a sparse mass that is not block "
                    "diagonal; its sparse path solves the indefinite augmented system "
                    "[M Jᵀ; J 0] with klu (or auto), and dense applies too");
  }
  if (kind != LinearSolverKind::kDense && kind != LinearSolverKind::kAuto) {
    const char* why = structured
                          ? ": a user weighting X or Y is a dense n×n matrix, which only the "
                            "dense path takes; use the dense or auto linear solver, or the "
                            "identity or inverse-mass weighting"
                          : ": this model declares no sparsity pattern with a block-diagonal "
                            "mass, so only the dense path applies (dense or auto)";
    throw Error(ReturnCode::kIllInput,
                std::string("linear solver ") + ToString(kind) + " (--linear-solver)" + why);
  }
  return std::make_unique<MechanicalRhs>(system, options);
}

std::unique_ptr<SteppedRhs> MakeConstrainedRhs(const FirstOrderSystem& system,
                                               const MultiplierOptions& options) {
  return std::make_unique<FirstOrderRhs>(system, options);
}

}  // namespace dlm
