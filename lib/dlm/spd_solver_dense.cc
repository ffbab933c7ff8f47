// The dense SpdSolver back end: S is scattered into an n×n matrix sized by Analyze and
// factorised S = L Lᵀ in place by a right-looking Cholesky over tiles of kTile columns whose
// kernels are Eigen's (in-place LLT of a diagonal tile, triangular solve, matrix product). The
// tiling is what keeps Factorize allocation-free at every n: Eigen's own blocked LLT calls
// matrix products whose packing buffers leave the stack (EIGEN_STACK_ALLOCATION_LIMIT, 128 KiB)
// for n ≳ 400 and then allocate on every call; with tiles of 128 each product packs at most
// 128 × 128 doubles (128 KiB), which stays on the stack.
#include <algorithm>
#include <memory>
#include <sstream>

#include <Eigen/Dense>

#include "dlm/error.h"
#include "dlm/spd_solver_backends.h"

namespace dlm {
namespace internal {
namespace {

// Tile width of the blocked Cholesky: kTile² doubles is Eigen's stack-allocation limit.
constexpr Eigen::Index kTile = 128;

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
    for (Eigen::Index k = 0; k < n; k += kTile) {
      const Eigen::Index b = std::min(kTile, n - k);
      const Eigen::Index rest = n - k - b;
      // L_kk L_kkᵀ = A_kk (Eigen's in-place LLT on the tile).
      Eigen::Ref<Matrix> diagonal_tile = L_.block(k, k, b, b);
      Eigen::LLT<Eigen::Ref<Matrix>> llt(diagonal_tile);
      if (llt.info() != Eigen::Success) {
        // Some pivot of this tile is not positive; Eigen does not say which.
        refusal->kind = Refusal::Kind::kPivot;
        refusal->step = k;
        refusal->row = k;
        refusal->detail = "Eigen's LLT met a non-positive pivot in the tile of 128 rows that starts there";
        return false;
      }
      if (rest == 0) break;
      // A_ik ← A_ik L_kk⁻ᵀ for the panel below, kTile rows at a time.
      const auto Lkk = L_.block(k, k, b, b).triangularView<Eigen::Lower>();
      for (Eigen::Index i = k + b; i < n; i += kTile) {
        const Eigen::Index h = std::min(kTile, n - i);
        Lkk.adjoint().solveInPlace<Eigen::OnTheRight>(L_.block(i, k, h, b));
      }
      // A_ij ← A_ij − L_ik L_jkᵀ for the tiles on and below the diagonal of the trailing
      // matrix (the upper half of each diagonal tile is computed and ignored).
      for (Eigen::Index j = k + b; j < n; j += kTile) {
        const Eigen::Index w = std::min(kTile, n - j);
        for (Eigen::Index i = j; i < n; i += kTile) {
          const Eigen::Index h = std::min(kTile, n - i);
          L_.block(i, j, h, w).noalias() -=
              L_.block(i, k, h, b) * L_.block(j, k, w, b).transpose();
        }
      }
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
    // Column by column: Eigen's triangular solve with a matrix right-hand side packs it into an
    // allocated buffer; with a vector it works in place.
    const auto L = L_.triangularView<Eigen::Lower>();
    for (Eigen::Index c = 0; c < B.cols(); ++c) {
      auto x = B.col(c);
      L.solveInPlace(x);
      L.adjoint().solveInPlace(x);
    }
  }

 private:
  Matrix L_;
};

}  // namespace

std::unique_ptr<SpdSolver> CreateDenseSpdSolver(const SpdSolverOptions& options) {
  return std::make_unique<DenseSpdSolver>(options);
}

}  // namespace internal
}  // namespace dlm
