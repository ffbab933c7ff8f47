// SPDX-License-Identifier: BSD-3-Clause
// Block-diagonal mass matrices.
#include "dlm/internal/block_diagonal_mass.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

BlockDiagonalMass::BlockDiagonalMass(int n, int b) : n_(n), b_(b) {
  if (b < 1 || b > kMaxBlockSize || n < 0 || n % b != 0) {
    std::ostringstream os;
    os << "a block-diagonal mass needs n (" << n << ") to be a multiple of the block size b ("
       << b << ", from 1 to " << kMaxBlockSize << "; larger blocks: declare a dense mass)";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  blocks_.assign(static_cast<size_t>(n) * b, 0.0);
  inverse_.assign(static_cast<size_t>(n) * b, 0.0);
  if (b > 1) {
    identity_ = Eigen::MatrixXd::Identity(b, b);
    block_ = identity_;
    llt_.compute(identity_);
  }
}

bool BlockDiagonalMass::Factorize(const double* blocks) {
  std::copy(blocks, blocks + blocks_.size(), blocks_.begin());
  const int count = n_ / b_;
  if (b_ == 1) {
    for (int i = 0; i < count; ++i) {
      if (!(blocks[i] > 0.0) || !std::isfinite(blocks[i])) {
        failed_block_ = i;
        return false;
      }
      inverse_[i] = 1.0 / blocks[i];
    }
    return true;
  }
  const int bb = b_ * b_;
  for (int k = 0; k < count; ++k) {
    block_ = Eigen::Map<const Eigen::MatrixXd>(blocks + k * bb, b_, b_);
    llt_.compute(block_);
    if (llt_.info() != Eigen::Success) {
      failed_block_ = k;
      return false;
    }
    Eigen::Map<Eigen::MatrixXd> inverse(inverse_.data() + k * bb, b_, b_);
    inverse = identity_;
    llt_.solveInPlace(inverse);
  }
  return true;
}

void BlockDiagonalMass::SolveInPlace(double* v) const {
  const int count = n_ / b_;
  if (b_ == 1) {
    for (int i = 0; i < count; ++i) v[i] *= inverse_[i];
    return;
  }
  double w[kMaxBlockSize];
  for (int k = 0; k < count; ++k) {
    const double* inv = inverse_.data() + k * b_ * b_;
    double* vk = v + k * b_;
    for (int r = 0; r < b_; ++r) {
      double sum = 0.0;
      for (int c = 0; c < b_; ++c) sum += inv[c * b_ + r] * vk[c];
      w[r] = sum;
    }
    for (int r = 0; r < b_; ++r) vk[r] = w[r];
  }
}

std::string BlockDiagonalMass::Diagnose() const {
  std::ostringstream os;
  os << "mass block " << failed_block_ << " (rows " << failed_block_ * b_ << " to "
     << failed_block_ * b_ + b_ - 1 << ") is not positive definite";
  if (failed_block_ >= 0) {
    Eigen::Map<const Eigen::MatrixXd> block(blocks_.data() + failed_block_ * b_ * b_, b_, b_);
    os << ": smallest eigenvalue "
       << Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(block, Eigen::EigenvaluesOnly)
              .eigenvalues()
              .minCoeff();
  }
  return os.str();
}

}  // namespace dlm
