// SPDX-License-Identifier: BSD-3-Clause
// The KLU SpdSolver back end (SuiteSparse KLU, 64-bit klu_l_* interface), used the SUNDIALS way
// (sunlinsol_klu.c): analyse once with AMD, refactor with the previous pivot sequence for every
// new set of values, watch the reciprocal condition estimate klu_l_rcond and fall back to a
// full factorisation with pivoting when it drops below options.klu_rcond_threshold.
//
// KLU is an LU code; three settings make it certify positive definiteness like the Cholesky
// back ends. No BTF pre-ordering (a symmetric S only splits into diagonal blocks, which AMD
// handles anyway) and no row scaling, so that U_kk is the pivot d_k of S = L D Lᵀ in the AMD
// order whenever KLU pivots on the diagonal. And a diagonal-preference tolerance
// tol = √relative_pivot: KLU leaves the diagonal only when |d_k| < tol · max_i |s_ik| for the
// Schur complement s; for positive definite S, |s_ik| ≤ √(d_k s_ii), so that happens only when
// d_k < tol² max_i s_ii ≤ relative_pivot · max_j S_jj, i.e. when every other back end would
// refuse S as well. An off-diagonal pivot therefore refuses S, and a full factorisation is also
// forced whenever the kept pivot sequence is not the diagonal one.
//
// Allocation: Analyze ends with a first full factorisation of diagonally dominant placeholder
// values in the pattern (counted in factorizations and full_factorizations), so that the
// numeric object exists and every later Factorize that keeps the diagonal pivot sequence is an
// allocation-free klu_l_refactor. The rcond fallback allocates (KLU frees and rebuilds its
// numeric object); for SPD input it only happens on the way to refusing S, and after a refusal
// a refactor whose diagonal pivots refuse S again skips it (a persistently redundant set
// evaluated with least squares allocates nothing per evaluation).
#include <klu.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <type_traits>
#include <vector>

#include "dlm/error.h"
#include "dlm/internal/spd_solver_backends.h"

namespace dlm {
namespace internal {
namespace {

static_assert(std::is_same<SuiteSparse_long, std::int64_t>::value,
              "SparseMatrix indices must be SuiteSparse_long for klu_l_*");

class KluSpdSolver final : public SpdSolverBackend {
 public:
  explicit KluSpdSolver(const LinearSolverOptions& options) : SpdSolverBackend(options) {
    klu_l_defaults(&common_);
  }
  ~KluSpdSolver() override { Free(); }
  KluSpdSolver(const KluSpdSolver&) = delete;
  KluSpdSolver& operator=(const KluSpdSolver&) = delete;

  const char* name() const override { return ToString(LinearSolverKind::kKlu); }

 protected:
  void AnalyzePattern() override {
    Free();
    klu_l_defaults(&common_);
    common_.ordering = 0;  // AMD: 3× faster than COLAMD (docs/sundials.md "KLU orderings")
    common_.btf = 0;
    common_.scale = 0;
    common_.tol = std::min(1e-3, std::sqrt(options_.relative_pivot));
    common_.halt_if_singular = 0;  // keep the numeric object; the pivots are checked here
    symbolic_ = klu_l_analyze(n(), outer().data(), inner().data(), &common_);
    if (symbolic_ == nullptr) {
      throw Error(ReturnCode::kInternal, "SpdSolver(klu): klu_l_analyze failed with status " +
                                             std::to_string(common_.status));
    }
    // Placeholder values: S_jj = 1 + (entries off the diagonal in column j), S_ij = −1 / 2
    // elsewhere; strictly diagonally dominant, hence positive definite.
    std::vector<double> placeholder(nnz(), -0.5);
    for (std::int64_t j = 0; j < n(); ++j) {
      if (diagonal()[j] >= 0) {
        placeholder[diagonal()[j]] = 1.0 + static_cast<double>(outer()[j + 1] - outer()[j]);
      }
    }
    FullFactorization(placeholder.data());
    if (numeric_ == nullptr) {
      throw Error(ReturnCode::kInternal, "SpdSolver(klu): klu_l_factor failed with status " +
                                             std::to_string(common_.status));
    }
  }

  bool FactorizeValues(const double* values, double floor, Refusal* refusal) override {
    refused_last_ = !Factor(values, floor, refusal);
    return !refused_last_;
  }

  void SolveInPlace(MatrixRef B) override {
    // In place, all columns at once (KLU works through them four at a time in its own
    // workspace); B's leading dimension is its outer stride.
    klu_l_solve(symbolic_, numeric_, B.outerStride(), B.cols(), B.data(), &common_);
  }

 private:
  // FactorizeValues without the bookkeeping of refused_last_.
  bool Factor(const double* values, double floor, Refusal* refusal) {
    // KLU reads Ax only; its interface is not const-correct.
    double* Ax = const_cast<double*>(values);
    bool full = numeric_ == nullptr || !diagonal_pivots_;
    if (!full) {
      ++stats_.factorizations;
      const bool ok =
          klu_l_refactor(outer().data(), inner().data(), Ax, symbolic_, numeric_, &common_) != 0 &&
          klu_l_rcond(symbolic_, numeric_, &common_) != 0;
      // Persistent rank loss (S refused last time too, e.g. a redundant set evaluated with
      // least squares): a diagonal pivot at or below the floor refuses S by the rule of every
      // back end (the pivots of S = L D Lᵀ in the AMD order), so it is refused here with the
      // numeric object kept, without the full factorisation that would rebuild it (allocating)
      // only to refuse S as well. After an accepted S the rcond fallback runs as before.
      if (ok && refused_last_ && RefusePivot(floor, refusal)) return false;
      full = !ok || !(common_.rcond >= options_.klu_rcond_threshold);
    }
    if (full) {
      FullFactorization(Ax);
      if (numeric_ == nullptr) {
        refusal->kind = Refusal::Kind::kBackEnd;
        refusal->detail = "klu_l_factor failed";
        return false;
      }
    }
    const SuiteSparse_long* Q = symbolic_->Q;
    const SuiteSparse_long* Pnum = numeric_->Pnum;
    if (!diagonal_pivots_) {
      for (std::int64_t k = 0; k < n(); ++k) {
        if (Pnum[k] != Q[k]) {
          refusal->kind = Refusal::Kind::kOffDiagonalPivot;
          refusal->step = k;
          refusal->row = Q[k];
          return false;
        }
      }
    }
    return !RefusePivot(floor, refusal);
  }

  // True (and `refusal` filled) when a pivot U_kk of the numeric object is at or below `floor`.
  bool RefusePivot(double floor, Refusal* refusal) const {
    const double* Udiag = static_cast<const double*>(numeric_->Udiag);
    for (std::int64_t k = 0; k < n(); ++k) {
      if (!(Udiag[k] > floor)) {
        refusal->kind = Refusal::Kind::kPivot;
        refusal->step = k;
        refusal->row = symbolic_->Q[k];
        refusal->pivot = Udiag[k];
        return true;
      }
    }
    return false;
  }

  // Frees the previous numeric object, factorises with pivoting and records whether every
  // pivot was taken on the diagonal.
  void FullFactorization(double* Ax) {
    if (numeric_ != nullptr) klu_l_free_numeric(&numeric_, &common_);
    ++stats_.factorizations;
    ++stats_.full_factorizations;
    numeric_ = klu_l_factor(outer().data(), inner().data(), Ax, symbolic_, &common_);
    diagonal_pivots_ = false;
    if (numeric_ == nullptr) return;
    diagonal_pivots_ = true;
    for (std::int64_t k = 0; k < n(); ++k) {
      if (numeric_->Pnum[k] != symbolic_->Q[k]) diagonal_pivots_ = false;
    }
  }

  void Free() {
    if (numeric_ != nullptr) klu_l_free_numeric(&numeric_, &common_);
    if (symbolic_ != nullptr) klu_l_free_symbolic(&symbolic_, &common_);
    diagonal_pivots_ = false;
  }

  klu_l_common common_;
  klu_l_symbolic* symbolic_ = nullptr;
  klu_l_numeric* numeric_ = nullptr;
  // Whether the pivot sequence in numeric_ is the diagonal of the AMD order.
  bool diagonal_pivots_ = false;
  // Whether the last FactorizeValues refused S.
  bool refused_last_ = false;
};

}  // namespace

std::unique_ptr<SpdSolver> CreateKluSpdSolver(const LinearSolverOptions& options) {
  return std::make_unique<KluSpdSolver>(options);
}

}  // namespace internal
}  // namespace dlm
