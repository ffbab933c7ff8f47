// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The sizes and stage vectors that every mechanical stepping RHS (MechanicalRhs,
/// SparseMechanicalRhs, AugmentedMechanicalRhs) works in, sized once from the model; each holds
/// it as a private base, so that the three name and size them in one place.
#ifndef DLM_MECHANICAL_WORKSPACE_H_
#define DLM_MECHANICAL_WORKSPACE_H_

#include <algorithm>

#include "dlm/mechanical_system.h"

namespace dlm {
namespace internal {

/// Sizes n = nq, m = nc, nv and nk = nc + nv of the model, and the vectors of one evaluation,
/// zeroed at those sizes (a negative size from a bad model counts as 0 here; the RHS's own
/// checks refuse the model afterwards).
struct MechanicalWorkspace {
  /// Sizes every vector for `system`.
  explicit MechanicalWorkspace(const MechanicalSystem& system)
      : nq_(system.nq()),
        nc_(system.nc()),
        nv_(system.nv()),
        nk_(system.nc() + system.nv()),
        f_(Vector::Zero(std::max(0, nq_))),
        acc_(Vector::Zero(std::max(0, nk_))),
        d_(Vector::Zero(std::max(0, nc_))),
        b_(Vector::Zero(std::max(0, nv_))),
        P_(Vector::Zero(std::max(0, nc_))),
        V_(Vector::Zero(std::max(0, nk_))),
        lambda_(Vector::Zero(std::max(0, nk_))),
        mu_(Vector::Zero(std::max(0, nc_))),
        scratch_dot_(Vector::Zero(2 * std::max(0, nq_))) {}

  const int nq_;        ///< n, positions
  const int nc_;        ///< m, holonomic constraints
  const int nv_;        ///< velocity-level constraints
  const int nk_;        ///< nc + nv
  Vector f_;            ///< n: B + F, then M⁻¹ (B + F)
  Vector acc_;          ///< nk: [Ċy − ḋ; Ȧy − ḃ]
  Vector d_;            ///< m: d = −P_t
  Vector b_;            ///< nv: b of A y = b
  Vector P_;            ///< m: P at the stage (Baumgarte)
  Vector V_;            ///< nk: V at the stage (Baumgarte)
  Vector lambda_;       ///< nk
  Vector mu_;           ///< m
  Vector scratch_dot_;  ///< 2n, for EvaluateForOutput
};

}  // namespace internal
}  // namespace dlm

#endif  // DLM_MECHANICAL_WORKSPACE_H_
