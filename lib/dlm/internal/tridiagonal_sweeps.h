// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The structure-exploiting multiplier kernel of a path-shaped constraint graph (docs/method.md
/// §3): when every row of J couples only with its predecessor and successor in some order of the
/// rows (S = J W Jᵀ tridiagonal after that order: chains) and W is diagonal, the product S, both
/// right-hand sides and the elimination S = L D Lᵀ (unit bidiagonal L, as LAPACK dpttrf) are
/// done in ONE forward sweep over the rows, and the back substitution and the corrections ẋ, ẏ
/// in ONE backward sweep:
///
///     forward, row k:  (W Jᵀ)_k = W J_kᵀ,  S_kk = J_k W J_kᵀ,  S_k,k−1 = J_k W J_{k−1}ᵀ,
///                      r_λ = −(J_k M⁻¹ f + acc_k (+ V_n,k/h)),  r_μ = −(C_k y − d_k + P_n,k/h),
///                      l_k = S_k,k−1 / D_{k−1},  D_k = S_kk − l_k S_k,k−1,  r ← r − l_k r_{k−1}
///     backward, row k: λ_k = r_λ,k / D_k − l_{k+1} λ_{k+1}  (μ likewise)
///                      for the columns c finished at k (no row after k in the backward order
///                      touches them):  ẏ_c = (M⁻¹f)_c + Σ_r (W Jᵀ)_cr λ_r,
///                                      ẋ_c = y_c + Σ_r (W Jᵀ)_cr μ_r            (X = Y = W)
///
/// W is Y = M⁻¹ (diagonal) or the identity. The sweeps allocate nothing.
#ifndef DLM_TRIDIAGONAL_SWEEPS_H_
#define DLM_TRIDIAGONAL_SWEEPS_H_

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dlm/internal/spd_solver.h"

namespace dlm {

/// Both multipliers of a path-graph constraint set with diagonal weights in two sweeps (see the top
/// of this file). The classical formulation runs the same sweeps with one right-hand side and
/// without the compensation term V_n/h. Pivots are held to the rule of every back end of the
/// linear solver: D_k above relative_pivot · max_j S_jj (checked after the forward sweep, before
/// any output is written). On a path with diagonal W, rows that share a column are neighbours,
/// so every column has at most two nonzeros, at consecutive steps: that is what makes the
/// backward sweep a fixed two-term update per column. Qualification is decided from the pattern
/// alone (Plan returns nothing when it fails).
class TridiagonalSweeps {
 public:
  /// What one evaluation reads (n = columns of J, m = rows) and writes.
  struct Inputs {
    const double* J;           ///< J's values, in pattern order
    const double* inverse_mass;  ///< the diagonal of M⁻¹ (n)
    const double* f;           ///< B + F (n) when W = M⁻¹; M⁻¹ (B + F) when W = I
    const double* y;           ///< velocities (n)
    const double* acc;         ///< acceleration terms (m)
    const double* d;           ///< −P_t (m; read only with μ)
    const double* Pn;          ///< P_n (m; with μ)
    const double* Vn;          ///< V_n (m; with μ)
    double inverse_h;          ///< 1/h, or 0 without compensation
  };
  /// Where one evaluation writes (n = columns of J, m = rows).
  struct Outputs {
    double* x_dot;   ///< n
    double* y_dot;   ///< n
    double* lambda;  ///< m
    double* mu;      ///< m (with μ)
  };
  /// The outcome of Run().
  enum class Status { kOk, kPivot, kNonFinite };

  /// The sweeps for J (rows×cols, nonzeros `pattern` in value order) with W = M⁻¹ when
  /// `weight_is_inverse_mass`, else the identity, given the full symmetric pattern of
  /// S = J W Jᵀ. Returns nullptr, with the reason in *why_not, when the graph of S is not a union
  /// of paths (reverse Cuthill–McKee bandwidth above 1) or a row of J repeats a column.
  static std::unique_ptr<TridiagonalSweeps> Plan(
      std::int64_t rows, std::int64_t cols,
      const std::vector<std::pair<std::int64_t, std::int64_t>>& pattern,
      const SparseMatrix& S, bool weight_is_inverse_mass, double relative_pivot,
      std::string* why_not);

  /// One evaluation; with `with_mu` also μ and ẋ's correction (else ẋ = y). kPivot: a pivot
  /// D_k is not above the floor (nothing written; pivot_step() says where); kNonFinite: a
  /// component of ẋ or ẏ is not finite (or, rarely, their sum overflowed: the caller then finds
  /// every component finite).
  Status Run(const Inputs& in, const Outputs& out, bool with_mu);

  /// The elimination step (0-based) of the last refusal.
  std::int64_t pivot_step() const { return pivot_step_; }
  /// The row of S of that pivot (−1 when none).
  std::int64_t pivot_row() const { return pivot_step_ >= 0 ? order_[pivot_step_] : -1; }
  /// The refused pivot D_k.
  double pivot() const { return pivot_; }
  /// The floor it was compared with (relative_pivot times the largest diagonal entry).
  double pivot_floor() const { return floor_; }
  /// Whether the rows are eliminated in their own order (no reverse Cuthill–McKee permutation).
  bool natural_order() const { return natural_; }

 private:
  TridiagonalSweeps() = default;
  template <bool kMu, bool kYMass, bool kInOrder>
  Status Sweep(const Inputs& in, const Outputs& out);

  std::int64_t m_ = 0, n_ = 0;
  bool y_mass_ = false, natural_ = false;
  /// The rows in their own order and value_[e] = e: neither the rows nor J's values need a
  /// gather (the kInOrder kernels).
  bool values_in_order_ = false;
  double relative_pivot_ = 0.0;
  /// Rows in elimination order: order_[k] = row of J. Row k's nonzeros are the entries
  /// [first_[k], first_[k+1]) at columns col_[e] with J values J[value_[e]].
  std::vector<std::int32_t> order_, first_, col_, value_;
  /// S_k,k−1 = Σ_e (W Jᵀ)[prev_[e]] · J_e over row k's entries e: prev_[e] is the entry of row
  /// k − 1 in the same column, or the zero slot nnz when row k − 1 does not touch it.
  std::vector<std::int32_t> prev_;
  /// A column of J and its (at most two) nonzeros: on a path with diagonal W, rows that share a
  /// column are neighbours, so the column is touched by the rows of steps k and k + 1 only.
  struct Column {
    std::int32_t col;
    std::int32_t here;  ///< its entry in the row of step k
    std::int32_t next;  ///< its entry in the row of step k + 1, or nnz (a slot that stays 0)
  };
  /// The columns finished at step k of the backward sweep (no earlier step touches them):
  /// done_[j], j in [done_first_[k], done_first_[k+1]). Columns that no row touches are listed
  /// in free_cols_.
  std::vector<std::int32_t> done_first_;
  std::vector<Column> done_;
  std::vector<std::int32_t> free_cols_;
  /// Per evaluation: W J by entry (nnz + 1: the last stays 0); l_k, 1/D_k, the right-hand sides, then z, by step (m + 1:
  /// entry m stays 0 for the back substitution).
  std::vector<double> wj_, l_, dinv_, rl_, rm_;
  std::int64_t pivot_step_ = -1;
  double pivot_ = 0.0, floor_ = 0.0;
};

}  // namespace dlm

#endif  // DLM_TRIDIAGONAL_SWEEPS_H_
