// Planning and evaluating J W Jᵀ.
#include "dlm/product_plan.h"

#include <algorithm>
#include <limits>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

ProductPlan::ProductPlan(std::int64_t rows, std::int64_t cols,
                         const std::vector<std::pair<std::int64_t, std::int64_t>>& pattern,
                         int b, bool identity_weight, std::int64_t product_rows)
    : identity_weight_(identity_weight) {
  const std::int64_t limit = std::numeric_limits<std::int32_t>::max();
  if (static_cast<std::int64_t>(pattern.size()) >= limit || cols * b >= limit) {
    throw Error(ReturnCode::kIllInput, "the constraint Jacobian has more than 2^31 nonzeros");
  }
  if (b < 1 || cols % b != 0 || product_rows > rows) {
    throw Error(ReturnCode::kIllInput, "ProductPlan: inconsistent sizes");
  }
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
  // Every pair of nonzeros in one block of columns contributes to S.
  struct Raw {
    std::int64_t i, j;
    std::int32_t a, c, w;
  };
  std::vector<Raw> raw;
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
        raw.push_back({pattern[a].first, pattern[c].first, a, c, w});
      }
    }
  }
  std::vector<Eigen::Triplet<double, std::int64_t>> entries;
  entries.reserve(raw.size() + product_rows);
  for (const Raw& t : raw) entries.emplace_back(t.i, t.j, 0.0);
  for (std::int64_t i = 0; i < product_rows; ++i) entries.emplace_back(i, i, 0.0);  // diagonal
  S_.resize(product_rows, product_rows);
  S_.setFromTriplets(entries.begin(), entries.end());
  S_.makeCompressed();
  struct Placed {
    std::int64_t s;
    Term term;
  };
  std::vector<Placed> placed;
  placed.reserve(raw.size());
  for (const Raw& t : raw) {
    // Position of (i, j) in column j of the compressed S.
    const std::int64_t* begin = S_.innerIndexPtr() + S_.outerIndexPtr()[t.j];
    const std::int64_t* end = S_.innerIndexPtr() + S_.outerIndexPtr()[t.j + 1];
    const std::int64_t s = std::lower_bound(begin, end, t.i) - S_.innerIndexPtr();
    placed.push_back({s, {t.a, t.c, t.w}});
  }
  std::sort(placed.begin(), placed.end(), [](const Placed& x, const Placed& y) {
    return x.s != y.s ? x.s < y.s : x.term.a < y.term.a;
  });
  if (S_.nonZeros() >= limit) {
    throw Error(ReturnCode::kIllInput, "C Z Cᵀ would have more than 2^31 nonzeros");
  }
  first_.assign(static_cast<size_t>(S_.nonZeros()) + 1, 0);
  terms_.reserve(placed.size());
  for (const Placed& p : placed) {
    ++first_[p.s + 1];
    terms_.push_back(p.term);
  }
  for (size_t s = 1; s < first_.size(); ++s) first_[s] += first_[s - 1];
}

namespace {

// GCC's vector code for these sums of one to a few terms costs more than it saves.
#if defined(__GNUC__) && !defined(__clang__)
#define DLM_SHORT_SUMS __attribute__((optimize("no-tree-vectorize")))
#else
#define DLM_SHORT_SUMS
#endif

// S[s] = Σ_k J[a_k] W[w_k] J[c_k] over the terms of s (W_kk = 1 with kIdentity).
template <bool kIdentity, typename Term>
DLM_SHORT_SUMS void SumTerms(std::int64_t nnz, const std::int32_t* first, const Term* terms,
                             const double* J, const double* W, double* S) {
  for (std::int64_t s = 0; s < nnz; ++s) {
    double sum = 0.0;
    for (std::int32_t k = first[s]; k < first[s + 1]; ++k) {
      const Term& t = terms[k];
      sum += kIdentity ? J[t.a] * J[t.c] : J[t.a] * W[t.w] * J[t.c];
    }
    S[s] = sum;
  }
}

}  // namespace

void ProductPlan::Evaluate(const double* J_values, const double* W_blocks) {
  if (identity_weight_) {
    SumTerms<true>(S_.nonZeros(), first_.data(), terms_.data(), J_values, W_blocks,
                   S_.valuePtr());
  } else {
    SumTerms<false>(S_.nonZeros(), first_.data(), terms_.data(), J_values, W_blocks,
                    S_.valuePtr());
  }
}

}  // namespace dlm
