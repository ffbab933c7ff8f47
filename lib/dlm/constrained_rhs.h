// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The one entry point of the core: the stepping right-hand side for a model, dense or sparse,
/// chosen from what the model declares (docs/method.md §3 for the formulas, docs/architecture.md
/// for the layers). Every stepper — the drivers, the plugins, the C API and the `dlm` program —
/// gets its RHS here, so that a library user with a sparse model gets the same back end (KLU,
/// LDL, banded, the fused tridiagonal sweeps) as `dlm run`, named by LinearSolverDescription().
///
/// The choice for a MechanicalSystem:
///   - it declares its Jacobian pattern (HasSparseJacobian) and a block-diagonal mass
///     (MassBlockSize() > 0), and X, Y ∈ {identity, inverse-mass}: SparseMechanicalRhs, with the
///     back end of options.linear_solver (kAuto chooses from the pattern);
///   - it declares its Jacobian pattern and a sparse constant mass that is not block diagonal
///     (HasSparseMass): AugmentedMechanicalRhs, KLU on [M Jᵀ; J 0], for klu and auto;
///   - otherwise — no declared structure, or a user weighting (Weighting::kUser: X or Y is a
///     dense n×n matrix, so C X Cᵀ is formed densely anyway): MechanicalRhs (dense), through the
///     model's dense Mass and ConstraintJacobian; options.linear_solver must then be kDense or
///     kAuto.
/// A FirstOrderSystem always gets FirstOrderRhs (dense). Every result takes a free-motion
/// function (SteppedRhs::set_free_motion) in place of the model's forces.
#ifndef DLM_CONSTRAINED_RHS_H_
#define DLM_CONSTRAINED_RHS_H_

#include <memory>

#include "dlm/core_export.h"
#include "dlm/first_order_system.h"
#include "dlm/mechanical_system.h"
#include "dlm/multiplier_options.h"
#include "dlm/stepped_rhs.h"

namespace dlm {

/// The stepping RHS of a mechanical model (see the top of this file). The model must outlive
/// the result. Throws Error(kIllInput) for invalid options or a back end the model cannot use
/// (the message names the option and what would work).
DLM_CORE_EXPORT std::unique_ptr<SteppedRhs> MakeConstrainedRhs(const MechanicalSystem& system,
                                               const MultiplierOptions& options);

/// The stepping RHS of a first-order model (FirstOrderRhs). The model must outlive the result.
DLM_CORE_EXPORT std::unique_ptr<SteppedRhs> MakeConstrainedRhs(const FirstOrderSystem& system,
                                               const MultiplierOptions& options);

}  // namespace dlm

#endif  // DLM_CONSTRAINED_RHS_H_
