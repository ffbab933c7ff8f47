// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// The one entry point of the core: the stepping right-hand side for a model, dense or sparse,
/// chosen from what the model declares (docs/method.md §3 for the formulas, docs/architecture.md
/// for the layers). Every stepper — the drivers, the plugins, the C API and the `dlm` program —
/// gets its RHS here, so that a library user with a sparse model gets the same back end as
/// `dlm run` (the choice: MakeConstrainedRhs; model: a dlm::MechanicalSystem):
/// \code
///   dlm::MultiplierOptions options;  // discrete multiplier, X = Y = M⁻¹, linear solver auto
///   std::unique_ptr<dlm::SteppedRhs> rhs = dlm::MakeConstrainedRhs(model, options);
///   std::printf("%s\n", rhs->LinearSolverDescription().c_str());  // the back end, and why
/// \endcode
// clang-format on
#ifndef DLM_CONSTRAINED_RHS_H_
#define DLM_CONSTRAINED_RHS_H_

#include <memory>

#include "dlm/core_export.h"
#include "dlm/first_order_system.h"
#include "dlm/mechanical_system.h"
#include "dlm/multiplier_options.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

/// The stepping RHS of a mechanical model. The model must outlive the result. Throws
/// Error(kIllInput) for invalid options or a back end the model cannot use (the message names the
/// option and what would work). The choice:
///   - the model declares its Jacobian pattern (HasSparseJacobian) and a block-diagonal mass
///     (MassBlockSize() > 0), and X, Y ∈ {identity, inverse-mass}: the sparse path
///     (SparseMechanicalRhs) with the back end of options.linear_solver — dense, klu, cholesky
///     or banded (two fused sweeps on a path graph); kAuto chooses from the pattern;
///   - it declares its Jacobian pattern and a sparse constant mass that is not block diagonal
///     (HasSparseMass): KLU on the augmented matrix [M Jᵀ; J 0] (AugmentedMechanicalRhs), for
///     klu and auto;
///   - otherwise — no declared structure, or a user weighting (Weighting::kUser: X or Y is a
///     dense n×n matrix, so C X Cᵀ is formed densely anyway): the dense path (MechanicalRhs),
///     through the model's dense Mass and ConstraintJacobian; options.linear_solver must then be
///     kDense or kAuto.
/// Every result takes a free-motion function (SteppedRhs::set_free_motion) in place of the
/// model's forces.
DLM_CORE_EXPORT std::unique_ptr<SteppedRhs> MakeConstrainedRhs(const MechanicalSystem& system,
                                               const MultiplierOptions& options);

/// The stepping RHS of a first-order model (FirstOrderRhs, always dense). The model must outlive
/// the result.
DLM_CORE_EXPORT std::unique_ptr<SteppedRhs> MakeConstrainedRhs(const FirstOrderSystem& system,
                                               const MultiplierOptions& options);

}  // namespace dlm

#endif  // DLM_CONSTRAINED_RHS_H_
