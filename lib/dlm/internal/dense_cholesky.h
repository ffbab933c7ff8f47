// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Dense Cholesky factorisation of the symmetric positive definite matrices of dlm (M, and
/// C Z Cᵀ of docs/method.md §3), storage sized once and a diagnosis of why a matrix is refused.
#ifndef DLM_DENSE_CHOLESKY_H_
#define DLM_DENSE_CHOLESKY_H_

#include <string>

#include <Eigen/Dense>

#include "dlm/mechanical_system.h"
#include "dlm/internal/spd_solver.h"

namespace dlm {

/// A = L Lᵀ with Eigen's LLT, allocation-free after Resize. A matrix is refused when Eigen
/// finds a non-positive pivot or when a pivot is so small (L_ii² ≤ relative_pivot · max_j A_jj)
/// that the solve would amplify round-off beyond use: a singular matrix in floating point.
class DenseCholesky {
 public:
  /// The default relative pivot threshold: dlm's one rank threshold (kDefaultRelativePivot).
  static constexpr double kRelativePivot = kDefaultRelativePivot;

  /// Storage for n×n matrices.
  explicit DenseCholesky(int n = 0) { Resize(n); }
  /// Resizes the storage for n×n matrices (allocates; not for the hot path).
  void Resize(int n);
  /// The n of the n×n matrices it factorises.
  int size() const { return static_cast<int>(llt_.matrixLLT().rows()); }

  /// Factorises A (n×n, only the lower triangle is read). Returns false when A is refused;
  /// Diagnose() then explains why.
  bool Factorize(const Eigen::Ref<const Matrix>& A, double relative_pivot = kRelativePivot);
  /// B ← A⁻¹ B for one or several right-hand sides.
  template <typename Derived>
  void SolveInPlace(Eigen::MatrixBase<Derived>& B) const {
    llt_.solveInPlace(B);
  }
  /// b ← A₁₁⁻¹ b for the leading k×k block A₁₁ of the factorised A, whose Cholesky factor is
  /// the leading block of L: one factorisation of [C; A] M⁻¹ [C; A]ᵀ also serves C M⁻¹ Cᵀ.
  template <typename Derived>
  void SolveLeadingInPlace(int k, Eigen::MatrixBase<Derived>& b) const {
    const auto L = llt_.matrixLLT().topLeftCorner(k, k);
    L.template triangularView<Eigen::Lower>().solveInPlace(b);
    L.transpose().template triangularView<Eigen::Upper>().solveInPlace(b);
  }
  /// One sentence on why `A` (the matrix passed to the failed Factorize, named `name`) was
  /// refused: the numerical rank found against the size expected, and the smallest eigenvalue.
  /// Allocates; call it on the failure path only.
  static std::string Diagnose(const Eigen::Ref<const Matrix>& A, const char* name,
                              double relative_pivot = kRelativePivot);

 private:
  Eigen::LLT<Matrix> llt_;
};

}  // namespace dlm

#endif  // DLM_DENSE_CHOLESKY_H_
