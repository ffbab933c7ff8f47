// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Dense LU factorisation with partial pivoting for the non-symmetric matrices of the first-order
/// class (G, and C Z Cᵀ when Z = G⁻¹), storage sized once, with a singularity diagnosis.
#ifndef DLM_DENSE_LU_H_
#define DLM_DENSE_LU_H_

#include <string>

#include <Eigen/Dense>

#include "dlm/mechanical_system.h"

namespace dlm {

/// A = P⁻¹ L U (Eigen's PartialPivLU), allocation-free after Resize. A matrix is refused when a
/// pivot is tiny: |U_ii| ≤ kRelativePivot · max_j |U_jj|, or not finite.
class DenseLu {
 public:
  /// A pivot |U_ii| at or below this times the largest |U_jj| counts as singular.
  static constexpr double kRelativePivot = 1e-13;

  /// Storage for n×n matrices.
  explicit DenseLu(int n = 0) { Resize(n); }
  /// Resizes the storage for n×n matrices (allocates; not for the hot path).
  void Resize(int n);

  /// Factorises A (n×n). Returns false when A is refused.
  bool Factorize(const Eigen::Ref<const Matrix>& A);
  /// b ← A⁻¹ b (n entries). Goes through a scratch copy: Eigen permutes an aliased right-hand
  /// side in place with a heap-allocated mask.
  void SolveInPlace(VectorRef b) const {
    scratch_ = b;
    b.noalias() = lu_.solve(scratch_);
  }
  /// One sentence on why A (named `name`) was refused: its numerical rank against its size and
  /// its singular values. Allocates; call it on the failure path only.
  static std::string Diagnose(const Eigen::Ref<const Matrix>& A, const char* name);

 private:
  Eigen::PartialPivLU<Matrix> lu_;
  mutable Vector scratch_;
};

}  // namespace dlm

#endif  // DLM_DENSE_LU_H_
