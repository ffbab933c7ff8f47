/// \file
/// Options of the multiplier formulations (MechanicalRhs, FirstOrderRhs): which multiplier, the
/// Baumgarte gains, and the weighting matrices X, Y, Z of docs/method.md §2.
#ifndef DLM_MULTIPLIER_OPTIONS_H_
#define DLM_MULTIPLIER_OPTIONS_H_

#include <functional>
#include <string>

#include "dlm/formulation.h"
#include "dlm/mechanical_system.h"
#include "dlm/spd_solver.h"

namespace dlm {

/// W(x, t), n×n symmetric positive definite, written into W; must not allocate.
using WeightFn = std::function<void(double t, ConstVectorRef x, MatrixRef W)>;

/// Options of MechanicalRhs, SparseMechanicalRhs and FirstOrderRhs.
struct MultiplierOptions {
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
  /// models without a declared structure always use the dense path.
  SpdSolverOptions linear_solver;
  /// SparseMechanicalRhs with the banded back end (requested or chosen by auto): when the
  /// constraint graph is a path and the mass diagonal, fuse product, elimination and corrections
  /// into two sweeps (TridiagonalSweeps) instead of plan + LAPACK + passes. false: never.
  bool fuse_tridiagonal = true;

  /// True when the options are usable; otherwise *why names the field and what it needs.
  bool IsValid(std::string* why) const;
};

}  // namespace dlm

#endif  // DLM_MULTIPLIER_OPTIONS_H_
