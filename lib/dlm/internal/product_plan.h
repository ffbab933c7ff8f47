// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The product S = J W Jᵀ (docs/method.md §3: C Z Cᵀ) for a sparse J with a fixed pattern and a
/// block-diagonal W (M⁻¹ with b×b blocks, or the identity), planned once from the patterns:
/// every contribution J_ik W_kl J_jl to an entry S_ij is listed with the positions of its three
/// factors, so that each evaluation only multiplies and adds numbers (docs/style.md: "the product
/// C Z Cᵀ gets a pattern and a plan once, then only numbers").
#ifndef DLM_PRODUCT_PLAN_H_
#define DLM_PRODUCT_PLAN_H_

#include <cstdint>
#include <utility>
#include <vector>

#include "dlm/internal/spd_solver.h"

namespace dlm {

/// The plan of S = J W Jᵀ for fixed patterns, and S itself (see the top of this file).
class ProductPlan {
 public:
  /// J is rows×cols with nonzeros `pattern` (row, col) in value order; W is block diagonal with
  /// b×b blocks (cols a multiple of b), or the identity when `identity_weight`. Only the rows
  /// [0, product_rows) of J enter S (product_rows ≤ rows: the holonomic rows for C X Cᵀ).
  ProductPlan(std::int64_t rows, std::int64_t cols,
              const std::vector<std::pair<std::int64_t, std::int64_t>>& pattern, int b,
              bool identity_weight, std::int64_t product_rows);

  /// S with the full symmetric pattern (both triangles, sorted); values zero until Evaluate.
  const SparseMatrix& S() const { return S_; }
  /// S for in-place changes of its values by the caller (the pattern must stay).
  SparseMatrix& mutable_S() { return S_; }
  /// S ← J W Jᵀ for J's values (in pattern order) and W's blocks (ignored for the identity).
  void Evaluate(const double* J_values, const double* W_blocks);
  /// Number of contributions (the work of one Evaluate, in multiply-adds; entries above the
  /// diagonal are copies).
  std::int64_t contributions() const { return static_cast<std::int64_t>(terms_.size()); }

 private:
  struct Term {
    std::int32_t a;  ///< J value index of J_ik
    std::int32_t c;  ///< J value index of J_jl
    std::int32_t w;  ///< W block value index of W_kl (unused for the identity: W_kk = 1)
  };
  SparseMatrix S_;
  bool identity_weight_;
  /// The entries of S on and below the diagonal, lower_[e] (positions in S's value array), are
  /// sums written once (no zero fill): the contributions to lower_[e] are terms_[first_[e]], …,
  /// terms_[first_[e + 1] − 1]. Each entry above the diagonal, mirror_to_[m], is then a copy of
  /// its mirror image mirror_from_[m] (S is symmetric): a quarter fewer terms on a chain.
  std::vector<std::int32_t> lower_, first_;
  std::vector<Term> terms_;
  std::vector<std::int32_t> mirror_to_, mirror_from_;
};

}  // namespace dlm

#endif  // DLM_PRODUCT_PLAN_H_
