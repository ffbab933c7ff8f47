// SPDX-License-Identifier: BSD-3-Clause
// The dense SpdSolver back end: S is scattered into an n×n matrix sized by Analyze and
// factorised S = L Lᵀ in place by LAPACK's blocked Cholesky (dpotrf), solved by dpotrs. Neither
// allocates, at any n (Eigen's own blocked LLT allocates packing buffers above n ≈ 400).
#include <algorithm>
#include <memory>
#include <sstream>

#include <Eigen/Dense>

#include "dlm/error.h"
#include "dlm/internal/spd_solver_backends.h"

namespace dlm {
namespace internal {
namespace {

extern "C" {
// LAPACK: Cholesky factorisation of an SPD matrix and the solve with it.
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
void dpotrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             double* b, const int* ldb, int* info);
}

class DenseSpdSolver final : public SpdSolverBackend {
 public:
  using SpdSolverBackend::SpdSolverBackend;

  const char* name() const override { return ToString(LinearSolverKind::kDense); }

 protected:
  void AnalyzePattern() override {
    if (n() > DenseLimit()) {
      std::ostringstream os;
      os << "SpdSolver(dense): S has " << n() << " rows, more than the " << DenseLimit()
         << " the dense back end accepts (it stores 8 n² bytes and factorises in n³/3 flops); "
            "use a sparse back end: cholesky, klu or banded (or auto)";
      throw Error(ReturnCode::kIllInput, os.str());
    }
    L_.resize(n(), n());
  }

  bool FactorizeValues(const double* values, double floor, Refusal* refusal) override {
    const Eigen::Index n = L_.rows();
    // The lower triangle of S; the strict upper triangle of L_ is scratch (never read).
    for (Eigen::Index j = 0; j < n; ++j) L_.col(j).tail(n - j).setZero();
    const std::vector<std::int64_t>& outer = this->outer();
    const std::vector<std::int64_t>& inner = this->inner();
    for (Eigen::Index j = 0; j < n; ++j) {
      for (std::int64_t p = outer[j]; p < outer[j + 1]; ++p) {
        if (inner[p] >= j) L_(inner[p], j) = values[p];
      }
    }
    ++stats_.factorizations;
    // LAPACK's blocked Cholesky, in place on the lower triangle; it allocates nothing.
    const int size = static_cast<int>(n), info_lda = std::max(1, size);
    int info = 0;
    const char lower = 'L';
    dpotrf_(&lower, &size, L_.data(), &info_lda, &info);
    if (info > 0) {
      refusal->kind = Refusal::Kind::kPivot;
      refusal->step = info - 1;
      refusal->row = info - 1;
      refusal->detail = "LAPACK dpotrf met a non-positive pivot there";
      return false;
    }
    // d_j = L_jj², held to the floor like every back end's pivots.
    for (Eigen::Index j = 0; j < n; ++j) {
      const double d = L_(j, j) * L_(j, j);
      if (!(d > floor)) {
        refusal->kind = Refusal::Kind::kPivot;
        refusal->step = j;
        refusal->row = j;
        refusal->pivot = d;
        return false;
      }
    }
    return true;
  }

  void SolveInPlace(MatrixRef B) override {
    const int size = static_cast<int>(L_.rows()), lda = std::max(1, size);
    const int columns = static_cast<int>(B.cols()), ldb = static_cast<int>(B.outerStride());
    int info = 0;
    const char lower = 'L';
    dpotrs_(&lower, &size, &columns, L_.data(), &lda, B.data(), &ldb, &info);
  }

 private:
  Matrix L_;
};

}  // namespace

std::unique_ptr<SpdSolver> CreateDenseSpdSolver(const LinearSolverOptions& options) {
  return std::make_unique<DenseSpdSolver>(options);
}

}  // namespace internal
}  // namespace dlm
