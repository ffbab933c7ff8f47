// SPDX-License-Identifier: BSD-3-Clause
// The banded SpdSolver back end: the reverse Cuthill–McKee order of the graph of S
// (Boost.Graph, via ReverseCuthillMcKee) gives P S Pᵀ the bandwidth kd; its lower band is
// stored in LAPACK's band format and factorised P S Pᵀ = L Lᵀ by dpbtrf, solved by dpbtrs: about
// n·kd(kd+1)/2 multiply-subtracts per factorisation and 2 n (2 kd + 1) per right-hand side,
// without the index arithmetic of a general sparse code. For kd ≤ 1 (chains: S tridiagonal)
// LAPACK's tridiagonal specialisation dpttrf/dpttrs (P S Pᵀ = L D Lᵀ with unit bidiagonal L)
// is used instead: dpbtrf with kd = 1 spends most of its time calling BLAS on 1×1 blocks
// (55 against 17 ns per row for n = 20000, factorisation and a 2-column solve). Analyze fixes
// the scatter map from S's value array into the band, so Factorize is a scatter and a LAPACK
// call; when the RCM order is the identity, Solve works on B in place.
#include <algorithm>
#include <climits>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <vector>

#include "dlm/error.h"
#include "dlm/internal/spd_solver_backends.h"

// LAPACK (Fortran, 32-bit integers; the trailing arguments are the hidden lengths of the
// character arguments that gfortran passes by value).
extern "C" {
void dpbtrf_(const char* uplo, const int* n, const int* kd, double* ab, const int* ldab, int* info,
             std::size_t uplo_length);
void dpbtrs_(const char* uplo, const int* n, const int* kd, const int* nrhs, const double* ab,
             const int* ldab, double* b, const int* ldb, int* info, std::size_t uplo_length);
void dpttrf_(const int* n, double* d, double* e, int* info);
void dpttrs_(const int* n, const int* nrhs, const double* d, const double* e, double* b,
             const int* ldb, int* info);
}

namespace dlm {
namespace internal {
namespace {

// The most right-hand sides one dpbtrs call handles; Solve works through B in such chunks.
constexpr Eigen::Index kRhsChunk = 2;

class BandedSpdSolver final : public SpdSolverBackend {
 public:
  using SpdSolverBackend::SpdSolverBackend;

  const char* name() const override { return ToString(LinearSolverKind::kBanded); }

 protected:
  void AnalyzePattern() override {
    const std::int64_t n = this->n();
    kd_ = ReverseCuthillMcKee(n, outer().data(), inner().data(), &perm_);
    // The natural order when it is as narrow (chains usually are): Solve then needs no
    // permutation of B.
    std::int64_t natural = 0;
    for (std::int64_t j = 0; j < n; ++j) {
      for (std::int64_t p = outer()[j]; p < outer()[j + 1]; ++p) {
        natural = std::max(natural, std::abs(inner()[p] - j));
      }
    }
    if (natural <= kd_) {
      kd_ = natural;
      for (std::int64_t i = 0; i < n; ++i) perm_[i] = i;
    }
    const double entries = static_cast<double>(kd_ + 1) * static_cast<double>(n);
    const double limit = static_cast<double>(DenseLimit()) * static_cast<double>(DenseLimit());
    if (entries > limit || entries > static_cast<double>(INT_MAX)) {
      std::ostringstream os;
      os << "SpdSolver(banded): S (" << n << "×" << n << ") has bandwidth " << kd_
         << " after reverse Cuthill–McKee; its band would hold " << entries
         << " entries, more than the " << std::min(limit, static_cast<double>(INT_MAX))
         << " this back end stores: use cholesky or klu (or auto)";
      throw Error(ReturnCode::kIllInput, os.str());
    }
    tridiagonal_ = kd_ <= 1;
    ldab_ = kd_ + 1;
    band_.assign(static_cast<std::size_t>(tridiagonal_ ? 2 * n : ldab_ * n), 0.0);
    // Band: AB(1 + i − j, j) = A(i, j) for j ≤ i ≤ j + kd (1-based), in the permuted indices.
    // Tridiagonal: the diagonal in band_[0, n), the subdiagonal in band_[n, 2n − 1).
    source_.clear();
    target_.clear();
    for (std::int64_t j = 0; j < n; ++j) {
      for (std::int64_t p = outer()[j]; p < outer()[j + 1]; ++p) {
        const std::int64_t pi = perm_[inner()[p]];
        const std::int64_t pj = perm_[j];
        if (pi >= pj) {
          source_.push_back(static_cast<std::int32_t>(p));
          target_.push_back(static_cast<std::int32_t>(tridiagonal_ ? (pi == pj ? pj : n + pj)
                                                                   : (pi - pj) + pj * ldab_));
        }
      }
    }
    // The scatter writes every band position when the pattern fills the band (a chain's
    // tridiagonal S does): then Factorize needs no zero fill before it.
    std::vector<char> written(band_.size(), 0);
    for (std::int32_t target : target_) written[target] = 1;
    if (tridiagonal_ && n > 0) written[2 * n - 1] = 1;  // e has n − 1 entries
    covers_band_ = std::all_of(written.begin(), written.end(), [](char w) { return w != 0; });
    inverse_.assign(n, 0);
    identity_ = true;
    for (std::int64_t i = 0; i < n; ++i) {
      inverse_[perm_[i]] = i;
      if (perm_[i] != i) identity_ = false;
    }
    work_.resize(identity_ ? 0 : n, identity_ ? 0 : kRhsChunk);
  }

  bool FactorizeValues(const double* values, double floor, Refusal* refusal) override {
    ++stats_.factorizations;
    if (!covers_band_) std::fill(band_.begin(), band_.end(), 0.0);
    for (std::size_t e = 0; e < source_.size(); ++e) band_[target_[e]] = values[source_[e]];
    const int n = static_cast<int>(this->n());
    const int kd = static_cast<int>(kd_);
    const int ldab = static_cast<int>(ldab_);
    int info = 0;
    if (tridiagonal_) {
      dpttrf_(&n, band_.data(), band_.data() + n, &info);
    } else {
      dpbtrf_("L", &n, &kd, band_.data(), &ldab, &info, 1);
    }
    if (info != 0) {
      refusal->kind = Refusal::Kind::kPivot;
      refusal->step = info > 0 ? info - 1 : -1;
      refusal->row = info > 0 ? inverse_[info - 1] : -1;
      refusal->detail = info > 0 ? "LAPACK: the leading minor of this order is not positive"
                                 : "LAPACK rejected an argument";
      return false;
    }
    for (std::int64_t j = 0; j < this->n(); ++j) {
      // d_j: D_jj from dpttrf, L_jj² from dpbtrf.
      const double l = band_[tridiagonal_ ? j : j * ldab_];
      const double d = tridiagonal_ ? l : l * l;
      if (!(d > floor)) {
        refusal->kind = Refusal::Kind::kPivot;
        refusal->step = j;
        refusal->row = inverse_[j];
        refusal->pivot = d;
        return false;
      }
    }
    return true;
  }

  void SolveInPlace(MatrixRef B) override {
    const std::int64_t n = this->n();
    const int n32 = static_cast<int>(n);
    const int kd = static_cast<int>(kd_);
    const int ldab = static_cast<int>(ldab_);
    int info = 0;
    if (identity_) {
      const int nrhs = static_cast<int>(B.cols());
      const int ldb = static_cast<int>(B.outerStride());
      if (tridiagonal_) {
        dpttrs_(&n32, &nrhs, band_.data(), band_.data() + n, B.data(), &ldb, &info);
      } else {
        dpbtrs_("L", &n32, &kd, &nrhs, band_.data(), &ldab, B.data(), &ldb, &info, 1);
      }
      return;
    }
    for (Eigen::Index c0 = 0; c0 < B.cols(); c0 += kRhsChunk) {
      const Eigen::Index m = std::min(kRhsChunk, B.cols() - c0);
      for (Eigen::Index c = 0; c < m; ++c) {
        for (std::int64_t i = 0; i < n; ++i) work_(perm_[i], c) = B(i, c0 + c);
      }
      const int nrhs = static_cast<int>(m);
      if (tridiagonal_) {
        dpttrs_(&n32, &nrhs, band_.data(), band_.data() + n, work_.data(), &n32, &info);
      } else {
        dpbtrs_("L", &n32, &kd, &nrhs, band_.data(), &ldab, work_.data(), &n32, &info, 1);
      }
      for (Eigen::Index c = 0; c < m; ++c) {
        for (std::int64_t i = 0; i < n; ++i) B(i, c0 + c) = work_(perm_[i], c);
      }
    }
  }

 private:
  std::int64_t kd_ = 0;
  std::int64_t ldab_ = 1;
  bool tridiagonal_ = false;           // kd ≤ 1: dpttrf/dpttrs
  bool identity_ = false;              // the RCM order is the identity: no permutation in Solve
  bool covers_band_ = false;           // the scatter writes every entry of band_
  std::vector<std::int64_t> perm_;     // perm_[row of S] = row of P S Pᵀ
  std::vector<std::int64_t> inverse_;  // inverse_[row of P S Pᵀ] = row of S
  // 32-bit: the band holds at most DenseLimit()² = 10⁸ entries (checked), S at most twice that.
  std::vector<std::int32_t> source_;   // positions in S's value array (lower band entries)
  std::vector<std::int32_t> target_;   // their positions in band_
  std::vector<double> band_;           // (kd + 1) × n LAPACK lower band, or d and e
  Matrix work_;                        // n × kRhsChunk, P B (empty when identity_)
};

}  // namespace

std::unique_ptr<SpdSolver> CreateBandedSpdSolver(const LinearSolverOptions& options) {
  return std::make_unique<BandedSpdSolver>(options);
}

}  // namespace internal
}  // namespace dlm
