// SPDX-License-Identifier: BSD-3-Clause
// Dense Cholesky with a singularity check.
#include "dlm/internal/dense_cholesky.h"

#include <sstream>

namespace dlm {

void DenseCholesky::Resize(int n) {
  // Factorising the identity sizes the internal storage once.
  llt_.compute(Matrix::Identity(n, n));
}

bool DenseCholesky::Factorize(const Eigen::Ref<const Matrix>& A, double relative_pivot) {
  llt_.compute(A);
  if (llt_.info() != Eigen::Success) return false;
  const double scale = A.diagonal().cwiseAbs().maxCoeff();
  const auto& L = llt_.matrixLLT();
  for (int i = 0; i < L.rows(); ++i) {
    if (L(i, i) * L(i, i) <= relative_pivot * scale) return false;
  }
  return true;
}

std::string DenseCholesky::Diagnose(const Eigen::Ref<const Matrix>& A, const char* name,
                                    double relative_pivot) {
  std::ostringstream os;
  const int n = static_cast<int>(A.rows());
  if (!A.allFinite()) {
    os << name << " (" << n << "×" << n << ") has non-finite entries";
    return os.str();
  }
  Eigen::SelfAdjointEigenSolver<Matrix> eig(A, Eigen::EigenvaluesOnly);
  const Vector& ev = eig.eigenvalues();
  const double largest = ev.cwiseAbs().maxCoeff();
  int rank = 0;
  for (int i = 0; i < n; ++i) {
    if (ev[i] > relative_pivot * largest) ++rank;
  }
  os << name << " (" << n << "×" << n << ") is "
     << (ev.minCoeff() < 0 ? "not positive definite" : "singular") << ": numerical rank "
     << rank << " of " << n << ", eigenvalues from " << ev.minCoeff() << " to " << ev.maxCoeff();
  return os.str();
}

}  // namespace dlm
