// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// A block-diagonal mass matrix M = diag(M₁, …, M_{n/b}) with b×b SPD blocks (b = 1: diagonal),
/// factorised block by block and applied as M⁻¹ without any n×n storage. The explicit inverse
/// blocks are kept: they are what the product plan of J M⁻¹ Jᵀ multiplies with.
#ifndef DLM_BLOCK_DIAGONAL_MASS_H_
#define DLM_BLOCK_DIAGONAL_MASS_H_

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace dlm {

/// A block-diagonal SPD mass matrix, factorised and inverted block by block.
class BlockDiagonalMass {
 public:
  /// Largest block size (rigid bodies in 3D need 6).
  static constexpr int kMaxBlockSize = 16;

  /// n rows in blocks of b (n a multiple of b, 1 ≤ b ≤ kMaxBlockSize); throws Error(kIllInput).
  BlockDiagonalMass(int n, int b);

  /// Size n of M.
  int n() const { return n_; }
  /// Size b of each diagonal block (1: diagonal M).
  int block_size() const { return b_; }

  /// Inverts the blocks (n·b values, each block column-major, as MechanicalSystem::MassBlocks
  /// writes them). Returns false when a block is not positive definite; Diagnose() says which.
  bool Factorize(const double* blocks);
  /// v ← M⁻¹ v (n values).
  void SolveInPlace(double* v) const;
  /// The inverse blocks, n·b values in the layout of the input.
  const double* inverse_blocks() const { return inverse_.data(); }
  /// Which block was refused, and its smallest eigenvalue. Failure path only.
  std::string Diagnose() const;

 private:
  int n_, b_;
  std::vector<double> blocks_;   ///< the last blocks given
  std::vector<double> inverse_;  ///< their inverses
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd block_, identity_;
  int failed_block_ = -1;
};

}  // namespace dlm

#endif  // DLM_BLOCK_DIAGONAL_MASS_H_
