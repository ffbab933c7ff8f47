// SPDX-License-Identifier: BSD-3-Clause
// Dense LU with a singularity check.
#include "dlm/internal/dense_lu.h"

#include <cmath>
#include <sstream>

namespace dlm {

void DenseLu::Resize(int n) {
  lu_.compute(Matrix::Identity(n, n));
  scratch_ = Vector::Zero(n);
}

bool DenseLu::Factorize(const Eigen::Ref<const Matrix>& A) {
  lu_.compute(A);
  const auto& U = lu_.matrixLU();
  double largest = 0.0;
  for (int i = 0; i < U.rows(); ++i) largest = std::max(largest, std::abs(U(i, i)));
  if (!std::isfinite(largest)) return false;
  for (int i = 0; i < U.rows(); ++i) {
    if (!(std::abs(U(i, i)) > kRelativePivot * largest)) return false;
  }
  return true;
}

std::string DenseLu::Diagnose(const Eigen::Ref<const Matrix>& A, const char* name) {
  std::ostringstream os;
  const int n = static_cast<int>(A.rows());
  if (!A.allFinite()) {
    os << name << " (" << n << "×" << n << ") has non-finite entries";
    return os.str();
  }
  Eigen::JacobiSVD<Matrix> svd(A);
  const Vector& sv = svd.singularValues();
  int rank = 0;
  for (int i = 0; i < n; ++i) rank += sv[i] > kRelativePivot * sv[0];
  os << name << " (" << n << "×" << n << ") is singular: numerical rank " << rank << " of " << n
     << ", singular values from " << (n > 0 ? sv[n - 1] : 0.0) << " to " << (n > 0 ? sv[0] : 0.0);
  return os.str();
}

}  // namespace dlm
