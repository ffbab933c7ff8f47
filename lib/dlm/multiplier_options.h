// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// Options of the multiplier formulations (MechanicalRhs, FirstOrderRhs): which multiplier, the
/// Baumgarte gains, and the weighting matrices X, Y, Z of docs/method.md §2.
/// \code
///   dlm::MultiplierOptions options;  // the discrete multiplier, X = Y = M⁻¹
///   options.x_weight = dlm::Weighting::kIdentity;
///   options.rank_deficient = dlm::RankDeficient::kLeastSquares;
///   std::string why;
///   if (!options.IsValid(&why)) std::fprintf(stderr, "%s\n", why.c_str());
/// \endcode
// clang-format on
#ifndef DLM_MULTIPLIER_OPTIONS_H_
#define DLM_MULTIPLIER_OPTIONS_H_

#include <functional>
#include <string>
#include <vector>

#include "dlm/core_export.h"
#include "dlm/formulation.h"
#include "dlm/mechanical_system.h"
#include "dlm/linear_solver.h"

namespace dlm {

/// W(x, t), n×n symmetric positive definite, written into W; must not allocate.
using WeightFn = std::function<void(double t, ConstVectorRef x, MatrixRef W)>;

/// What the multiplier solve does when J Z Jᵀ is rank-deficient: its numerical rank, the number of
/// pivots above the one rank threshold τ = linear_solver.relative_pivot · max_j S_jj (the
/// largest pivot of a pivoted factorisation), is below its size (redundant constraints, a
/// singular configuration; docs/notes/rank_deficient.md).
enum class RankDeficient {
  kError,         ///< stop with Error(kSingularMatrix) naming the rank, the size and the time
  kLeastSquares,  ///< the minimum-norm least-squares multipliers z = S⁺ b (LeastSquaresSolver)
};

/// "error" or "least-squares".
DLM_CORE_EXPORT const char* ToString(RankDeficient mode);
/// Parses "error", "least-squares"; false on an unknown name.
DLM_CORE_EXPORT bool FromString(const std::string& name, RankDeficient* mode);
/// The names FromString accepts for a RankDeficient.
DLM_CORE_EXPORT std::vector<std::string> RankDeficientNames();

/// Options of MechanicalRhs, SparseMechanicalRhs and FirstOrderRhs.
struct DLM_CORE_EXPORT MultiplierOptions {
  /// Which multiplier: discrete (docs/method.md §3, the method), classical, or Baumgarte.
  Formulation formulation = Formulation::kDiscrete;
  /// Baumgarte damping α ≥ 0 in P̈ + 2α Ṗ + β² P = 0 (kBaumgarte only).
  double alpha = 0.0;
  /// Baumgarte stiffness β ≥ 0 in P̈ + 2α Ṗ + β² P = 0 (kBaumgarte only).
  double beta = 0.0;
  /// X in ẋ = y + X Cᵀ μ (mechanical systems). Inverse mass = Y shares Y's factorisation.
  Weighting x_weight = Weighting::kInverseMass;
  /// Y in M ẏ = B + F + M Y Cᵀ λ (mechanical systems). With M⁻¹, Cᵀλ is the constraint force.
  Weighting y_weight = Weighting::kInverseMass;
  /// Z in G ẋ = B + F + G Z Cᵀ λ (first-order systems); kInverseMass means G⁻¹.
  Weighting z_weight = Weighting::kInverseMass;
  /// The matrices for the weights set to kUser.
  ///@{
  WeightFn x_matrix, y_matrix, z_matrix;
  ///@}

  /// The back end for C Z Cᵀ of models that declare their sparsity (SparseMechanicalRhs);
  /// models without a declared structure always use the dense path. Its relative_pivot is the
  /// ONE rank threshold of every path, dense and sparse: S counts as rank-deficient when a pivot
  /// of its factorisation is not above relative_pivot · max_j S_jj (default 1e-13).
  LinearSolverOptions linear_solver;
  /// At rank loss of J Z Jᵀ: stop (the default) or use the minimum-norm multipliers.
  RankDeficient rank_deficient = RankDeficient::kError;
  /// With kLeastSquares: the set is INCONSISTENT, and the evaluation stops with
  /// Error(kSingularMatrix) stating the residual, when a multiplier's least-squares residual
  /// ‖S z − b‖₂, relative to the size of the terms b is summed from, exceeds this. The default
  /// 1e-3 lies above what a consistent redundant set leaves and far below a contradicting one
  /// (docs/notes/rank_deficient.md).
  double inconsistency_tolerance = 1e-3;
  /// SparseMechanicalRhs with the banded back end (requested or chosen by auto): when the
  /// constraint graph is a path and the mass diagonal, fuse product, elimination and corrections
  /// into two sweeps (TridiagonalSweeps) instead of plan + LAPACK + passes. false: never.
  bool fuse_tridiagonal = true;

  /// True when the options are usable; otherwise *why names the field and what it needs.
  bool IsValid(std::string* why) const;
};

}  // namespace dlm

#endif  // DLM_MULTIPLIER_OPTIONS_H_
