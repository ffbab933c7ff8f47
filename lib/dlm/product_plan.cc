// SPDX-License-Identifier: BSD-3-Clause
// Planning and evaluating J W Jᵀ.
#include "dlm/internal/product_plan.h"

#include <algorithm>
#include <limits>
#include <sstream>

#include "dlm/error.h"

namespace dlm {
namespace {

// One product J_ia W_ac J_jc that contributes to S_ij: the nonzeros a, c of J (indices into the
// pattern) in rows i, j and one block of columns, and the index w of W_ac in the blocks (−1 for
// W = I).
struct BlockPair {
  std::int64_t i, j;
  std::int32_t a, c, w;
};

// Every pair of nonzeros of J in rows < product_rows and in one block of b columns (W = I: in one
// column), after checking that each entry of the pattern lies in the rows × cols matrix.
std::vector<BlockPair> PairsInColumnBlocks(
    std::int64_t rows, std::int64_t cols,
    const std::vector<std::pair<std::int64_t, std::int64_t>>& pattern, int b, bool identity_weight,
    std::int64_t product_rows) {
  // The nonzeros of each block of columns.
  const std::int64_t blocks = cols / b;
  std::vector<std::vector<std::int32_t>> in_block(blocks);
  for (size_t e = 0; e < pattern.size(); ++e) {
    const auto [r, c] = pattern[e];
    if (r < 0 || r >= rows || c < 0 || c >= cols) {
      std::ostringstream os;
      os << "Jacobian pattern entry " << e << " (" << r << ", " << c << ") is outside the "
         << rows << "×" << cols << " matrix";
      throw Error(ReturnCode::kIllInput, os.str());
    }
    if (r < product_rows) in_block[c / b].push_back(static_cast<std::int32_t>(e));
  }
  std::vector<BlockPair> pairs;
  for (std::int64_t k = 0; k < blocks; ++k) {
    for (std::int32_t a : in_block[k]) {
      for (std::int32_t c : in_block[k]) {
        const std::int64_t ca = pattern[a].second - k * b, cc = pattern[c].second - k * b;
        std::int32_t w = -1;
        if (!identity_weight) {
          w = static_cast<std::int32_t>(k * b * b + cc * b + ca);
        } else if (ca != cc) {
          continue;  // W = I couples a column with itself only
        }
        pairs.push_back({pattern[a].first, pattern[c].first, a, c, w});
      }
    }
  }
  return pairs;
}

}  // namespace

ProductPlan::ProductPlan(std::int64_t rows, std::int64_t cols,
                         const std::vector<std::pair<std::int64_t, std::int64_t>>& pattern, int b,
                         bool identity_weight, std::int64_t product_rows)
    : identity_weight_(identity_weight) {
  const std::int64_t limit = std::numeric_limits<std::int32_t>::max();
  if (static_cast<std::int64_t>(pattern.size()) >= limit || cols * b >= limit) {
    throw Error(ReturnCode::kIllInput, "the constraint Jacobian has more than 2^31 nonzeros");
  }
  if (b < 1 || cols % b != 0 || product_rows > rows) {
    throw Error(ReturnCode::kIllInput, "ProductPlan: inconsistent sizes");
  }
  // Every pair of nonzeros in one block of columns contributes to S.
  const std::vector<BlockPair> raw =
      PairsInColumnBlocks(rows, cols, pattern, b, identity_weight, product_rows);
  std::vector<Eigen::Triplet<double, std::int64_t>> entries;
  entries.reserve(raw.size() + product_rows);
  for (const BlockPair& t : raw) entries.emplace_back(t.i, t.j, 0.0);
  for (std::int64_t i = 0; i < product_rows; ++i) entries.emplace_back(i, i, 0.0);  // diagonal
  S_.resize(product_rows, product_rows);
  S_.setFromTriplets(entries.begin(), entries.end());
  S_.makeCompressed();
  // S is symmetric: only the entries on and below the diagonal (i ≥ j) are summed; each entry
  // above is then copied from its mirror image.
  const std::int64_t* outer = S_.outerIndexPtr();
  const std::int64_t* inner = S_.innerIndexPtr();
  auto position = [&](std::int64_t i, std::int64_t j) {  // of (i, j) in column j of S
    return std::lower_bound(inner + outer[j], inner + outer[j + 1], i) - inner;
  };
  struct Placed {
    std::int64_t s;
    Term term;
  };
  std::vector<Placed> placed;
  placed.reserve(raw.size());
  for (const BlockPair& t : raw) {
    if (t.i >= t.j) placed.push_back({position(t.i, t.j), {t.a, t.c, t.w}});
  }
  std::sort(placed.begin(), placed.end(), [](const Placed& x, const Placed& y) {
    return x.s != y.s ? x.s < y.s : x.term.a < y.term.a;
  });
  if (S_.nonZeros() >= limit) {
    throw Error(ReturnCode::kIllInput, "C Z Cᵀ would have more than 2^31 nonzeros");
  }
  std::vector<std::int32_t> index_of(static_cast<size_t>(S_.nonZeros()), -1);  // in lower_
  for (std::int64_t j = 0; j < product_rows; ++j) {
    for (std::int64_t s = outer[j]; s < outer[j + 1]; ++s) {
      if (inner[s] >= j) {
        index_of[s] = static_cast<std::int32_t>(lower_.size());
        lower_.push_back(static_cast<std::int32_t>(s));
      } else {
        mirror_to_.push_back(static_cast<std::int32_t>(s));
        mirror_from_.push_back(static_cast<std::int32_t>(position(j, inner[s])));
      }
    }
  }
  first_.assign(lower_.size() + 1, 0);
  terms_.reserve(placed.size());
  for (const Placed& p : placed) {
    ++first_[index_of[p.s] + 1];
    terms_.push_back(p.term);
  }
  for (size_t k = 1; k < first_.size(); ++k) first_[k] += first_[k - 1];
}

namespace {

// GCC's vector code for these sums of one to a few terms costs more than it saves.
#if defined(__GNUC__) && !defined(__clang__)
#define DLM_SHORT_SUMS __attribute__((optimize("no-tree-vectorize")))
#else
#define DLM_SHORT_SUMS
#endif

// S[lower[e]] = Σ_k J[a_k] W[w_k] J[c_k] over the terms of lower entry e (W_kk = 1 with
// kIdentity), then S[to[m]] = S[from[m]] for the entries above the diagonal.
template <bool kIdentity, typename Term>
DLM_SHORT_SUMS void SumTerms(std::int64_t lower_entries, const std::int32_t* lower,
                             const std::int32_t* first, const Term* terms,
                             std::int64_t mirrored, const std::int32_t* to,
                             const std::int32_t* from, const double* J, const double* W,
                             double* S) {
  for (std::int64_t e = 0; e < lower_entries; ++e) {
    double sum = 0.0;
    for (std::int32_t k = first[e]; k < first[e + 1]; ++k) {
      const Term& t = terms[k];
      sum += kIdentity ? J[t.a] * J[t.c] : J[t.a] * W[t.w] * J[t.c];
    }
    S[lower[e]] = sum;
  }
  for (std::int64_t m = 0; m < mirrored; ++m) S[to[m]] = S[from[m]];
}

}  // namespace

void ProductPlan::Evaluate(const double* J_values, const double* W_blocks) {
  auto sum = identity_weight_ ? &SumTerms<true, Term> : &SumTerms<false, Term>;
  sum(static_cast<std::int64_t>(lower_.size()), lower_.data(), first_.data(), terms_.data(),
      static_cast<std::int64_t>(mirror_to_.size()), mirror_to_.data(), mirror_from_.data(),
      J_values, W_blocks, S_.valuePtr());
}

}  // namespace dlm
