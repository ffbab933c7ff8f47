// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// The choice of linear solver for the multipliers, `--linear-solver` on the command line: which
/// back end solves with S = C Z Cᵀ (docs/method.md §3) and its rank threshold.
/// \code
///   dlm::MultiplierOptions options;
///   options.linear_solver.kind = dlm::LinearSolverKind::kKlu;
/// \endcode
// clang-format on
#ifndef DLM_LINEAR_SOLVER_H_
#define DLM_LINEAR_SOLVER_H_

#include <string>
#include <vector>

#include "dlm/core_export.h"

namespace dlm {

/// The default of the one rank threshold of dlm (LinearSolverOptions::relative_pivot): a pivot d_k
/// of a factorisation of S counts as zero when d_k ≤ kDefaultRelativePivot · max_j S_jj.
constexpr double kDefaultRelativePivot = 1e-13;

/// The linear solver of the multiplier solve with S = C Z Cᵀ: dense (a dense Cholesky), klu
/// (SuiteSparse KLU, refactored each evaluation), cholesky (sparse L D Lᵀ, SuiteSparse LDL),
/// banded (LAPACK after a reverse Cuthill–McKee ordering), or auto (chosen by size and structure).
enum class LinearSolverKind { kDense, kKlu, kCholesky, kBanded, kAuto };

/// "dense", "klu", "cholesky", "banded" or "auto".
DLM_CORE_EXPORT const char* ToString(LinearSolverKind kind);
/// Parses "dense", "klu", "cholesky", "banded", "auto"; false on an unknown name.
DLM_CORE_EXPORT bool FromString(const std::string& name, LinearSolverKind* kind);
/// The names FromString accepts for a LinearSolverKind.
DLM_CORE_EXPORT std::vector<std::string> LinearSolverNames();

/// Options of the multiplier's linear solver (MultiplierOptions::linear_solver): the back end and
/// its thresholds.
struct DLM_CORE_EXPORT LinearSolverOptions {
  /// Which back end; kAuto chooses by size and structure.
  LinearSolverKind kind = LinearSolverKind::kAuto;
  /// KLU: a refactorisation whose reciprocal condition estimate (klu_l_rcond) falls below this
  /// is redone as a full factorisation with pivoting.
  double klu_rcond_threshold = 1e-12;
  /// The rank threshold: S counts as singular (rank-deficient) when a pivot d_k is not above
  /// relative_pivot · max_j S_jj. Every path uses it: these back ends, the fused sweeps, the
  /// dense MechanicalRhs and the least-squares solves (MultiplierOptions::rank_deficient).
  double relative_pivot = kDefaultRelativePivot;

  /// True when usable; otherwise *why names the field and the valid values.
  bool IsValid(std::string* why) const;
};

}  // namespace dlm

#endif  // DLM_LINEAR_SOLVER_H_
