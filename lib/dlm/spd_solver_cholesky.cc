// SPDX-License-Identifier: BSD-3-Clause
// The sparse Cholesky SpdSolver back end: S = P ᵀ L D Lᵀ P with the AMD ordering P
// (amd_l_order) and SuiteSparse's LDL (ldl_l_*: Davis's up-looking simplicial L D Lᵀ, the
// algorithm behind Eigen's SimplicialLDLT). Analyze computes the ordering, the elimination tree
// and the column counts of L and sizes every array; Factorize and Solve then work in that
// storage only. LDL rather than Eigen's SimplicialLDLT because the latter allocates in every
// factorize() (a permuted copy of S, and above n = 16384 its three work vectors leave the
// stack) and in every solve() with a permutation; the numeric kernels are the same.
#include <memory>
#include <type_traits>
#include <vector>

#include <amd.h>

// ldl.h has no C++ guard of its own.
extern "C" {
#include <ldl.h>
}

#include "dlm/error.h"
#include "dlm/internal/spd_solver_backends.h"

namespace dlm {
namespace internal {
namespace {

static_assert(std::is_same<SuiteSparse_long, std::int64_t>::value,
              "SparseMatrix indices must be SuiteSparse_long for ldl_l_* and amd_l_*");

class CholeskySpdSolver final : public SpdSolverBackend {
 public:
  using SpdSolverBackend::SpdSolverBackend;

  const char* name() const override { return ToString(LinearSolverKind::kCholesky); }

 protected:
  void AnalyzePattern() override {
    const std::int64_t n = this->n();
    P_.resize(n);
    Pinv_.resize(n);
    double control[AMD_CONTROL];
    double info[AMD_INFO];
    amd_l_defaults(control);
    const SuiteSparse_long status =
        amd_l_order(n, outer().data(), inner().data(), P_.data(), control, info);
    if (status != AMD_OK && status != AMD_OK_BUT_JUMBLED) {
      throw Error(ReturnCode::kInternal,
                  "SpdSolver(cholesky): amd_l_order failed with status " + std::to_string(status));
    }
    Lp_.resize(n + 1);
    parent_.resize(n);
    Lnz_.resize(n);
    flag_.resize(n);
    // Only the entries S_ij with P⁻¹(i) ≤ P⁻¹(j) (the upper triangle of P S Pᵀ) are read.
    ldl_l_symbolic(n, outer().data(), inner().data(), Lp_.data(), parent_.data(), Lnz_.data(),
                   flag_.data(), P_.data(), Pinv_.data());
    Li_.resize(Lp_[n]);
    Lx_.resize(Lp_[n]);
    D_.resize(n);
    Y_.resize(n);
    pattern_.resize(n);
  }

  bool FactorizeValues(const double* values, double floor, Refusal* refusal) override {
    ++stats_.factorizations;
    const std::int64_t n = this->n();
    // LDL reads Ax only; its interface is not const-correct. It returns n, or the first k
    // with D_kk = 0 (where it stops).
    const SuiteSparse_long done =
        ldl_l_numeric(n, outer().data(), inner().data(), const_cast<double*>(values), Lp_.data(),
                      parent_.data(), Lnz_.data(), Li_.data(), Lx_.data(), D_.data(), Y_.data(),
                      pattern_.data(), flag_.data(), P_.data(), Pinv_.data());
    const std::int64_t checked = done < n ? done + 1 : n;
    for (std::int64_t k = 0; k < checked; ++k) {
      if (!(D_[k] > floor)) {
        refusal->kind = Refusal::Kind::kPivot;
        refusal->step = k;
        refusal->row = P_[k];
        refusal->pivot = D_[k];
        return false;
      }
    }
    return true;
  }

  void SolveInPlace(MatrixRef B) override {
    const std::int64_t n = this->n();
    for (Eigen::Index c = 0; c < B.cols(); ++c) {
      double* b = B.col(c).data();
      ldl_l_perm(n, Y_.data(), b, P_.data());  // y = P b
      ldl_l_lsolve(n, Y_.data(), Lp_.data(), Li_.data(), Lx_.data());
      ldl_l_dsolve(n, Y_.data(), D_.data());
      ldl_l_ltsolve(n, Y_.data(), Lp_.data(), Li_.data(), Lx_.data());
      ldl_l_permt(n, b, Y_.data(), P_.data());  // b = Pᵀ y
    }
  }

 private:
  std::vector<SuiteSparse_long> P_, Pinv_;  // P_[k] = row of S eliminated at step k
  std::vector<SuiteSparse_long> Lp_, parent_, Lnz_, flag_, Li_, pattern_;
  std::vector<double> Lx_, D_, Y_;
};

}  // namespace

std::unique_ptr<SpdSolver> CreateCholeskySpdSolver(const LinearSolverOptions& options) {
  return std::make_unique<CholeskySpdSolver>(options);
}

}  // namespace internal
}  // namespace dlm
