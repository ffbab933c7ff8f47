// SPDX-License-Identifier: BSD-3-Clause
// Planning and running the fused tridiagonal sweeps.
#include "dlm/internal/tridiagonal_sweeps.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "dlm/internal/compensated_rhs.h"
#include "dlm/internal/short_loops.h"
#include "dlm/internal/spd_solver_backends.h"

namespace dlm {
namespace {

// The elimination order of the rows of S (row r is eliminated at step perm[r]): the rows' own
// when S is already tridiagonal (*natural), else reverse Cuthill–McKee, which makes the graph of
// S banded with bandwidth 1 exactly when it is a union of paths. Returns "" or why there is none.
std::string EliminationOrder(const SparseMatrix& S, std::vector<std::int64_t>* perm,
                             bool* natural) {
  const std::int64_t rows = S.rows();
  const std::int64_t* outer = S.outerIndexPtr();
  const std::int64_t* inner = S.innerIndexPtr();
  std::int64_t bandwidth = 0;
  for (std::int64_t j = 0; j < rows; ++j) {
    for (std::int64_t p = outer[j]; p < outer[j + 1]; ++p) {
      bandwidth = std::max(bandwidth, std::abs(inner[p] - j));
    }
  }
  perm->resize(rows);
  std::iota(perm->begin(), perm->end(), 0);
  *natural = bandwidth <= 1;
  if (!*natural) {
    const std::int64_t kd = internal::ReverseCuthillMcKee(rows, outer, inner, perm);
    if (kd > 1) {
      std::ostringstream os;
      os << "the constraint graph is not a path: bandwidth " << kd
         << " after reverse Cuthill–McKee";
      return os.str();
    }
  }
  return "";
}

// For each entry e of J by rows in elimination order (row k: entries first[k] … first[k+1] − 1,
// columns col), the entry of the previous row in the same column, or the zero slot nnz, into
// *prev. False when a row repeats a column.
bool PreviousInColumn(std::int64_t rows, std::int64_t cols, const std::vector<std::int32_t>& first,
                      const std::vector<std::int32_t>& col, std::vector<std::int32_t>* prev) {
  std::vector<std::int32_t> owner(cols, -1), owner_entry(cols, -1);
  prev->assign(col.size(), static_cast<std::int32_t>(col.size()));
  for (std::int64_t k = 0; k < rows; ++k) {
    for (std::int32_t e = first[k]; e < first[k + 1]; ++e) {
      const std::int32_t c = col[e];
      if (owner[c] == k) return false;
      if (k > 0 && owner[c] == k - 1) (*prev)[e] = owner_entry[c];
    }
    for (std::int32_t e = first[k]; e < first[k + 1]; ++e) {
      owner[col[e]] = static_cast<std::int32_t>(k);
      owner_entry[col[e]] = e;
    }
  }
  return true;
}

}  // namespace

// Long (~90 lines): one pass per index list the kernels read (order, rows, previous entries,
// columns), each filling members of the plan; the two self-contained passes are functions above.
std::unique_ptr<TridiagonalSweeps> TridiagonalSweeps::Plan(
    std::int64_t rows, std::int64_t cols,
    const std::vector<std::pair<std::int64_t, std::int64_t>>& pattern, const SparseMatrix& S,
    bool weight_is_inverse_mass, double relative_pivot, std::string* why_not) {
  auto refuse = [&](const std::string& why) {
    if (why_not != nullptr) *why_not = why;
    return std::unique_ptr<TridiagonalSweeps>();
  };
  const std::int64_t nnz = static_cast<std::int64_t>(pattern.size());
  if (S.rows() != rows || S.cols() != rows || !S.isCompressed()) {
    return refuse("S does not match the rows of J");
  }
  if (nnz >= std::numeric_limits<std::int32_t>::max() ||
      rows >= std::numeric_limits<std::int32_t>::max() ||
      cols >= std::numeric_limits<std::int32_t>::max()) {
    return refuse("more than 2^31 rows, columns or nonzeros");
  }
  std::vector<std::int64_t> perm;
  bool natural = false;
  if (const std::string why = EliminationOrder(S, &perm, &natural); !why.empty()) {
    return refuse(why);
  }
  auto sweeps = std::unique_ptr<TridiagonalSweeps>(new TridiagonalSweeps());
  TridiagonalSweeps& s = *sweeps;
  s.m_ = rows;
  s.n_ = cols;
  s.y_mass_ = weight_is_inverse_mass;
  s.natural_ = natural;
  s.relative_pivot_ = relative_pivot;
  s.order_.assign(rows, 0);
  for (std::int64_t r = 0; r < rows; ++r) s.order_[perm[r]] = static_cast<std::int32_t>(r);
  // Rows in elimination order, each row's entries in pattern order.
  std::vector<std::int32_t> by_row(nnz);
  std::iota(by_row.begin(), by_row.end(), 0);
  std::stable_sort(by_row.begin(), by_row.end(), [&](std::int32_t a, std::int32_t b) {
    return perm[pattern[a].first] < perm[pattern[b].first];
  });
  s.first_.assign(rows + 1, 0);
  s.col_.resize(nnz);
  s.value_ = by_row;
  for (std::int64_t e = 0; e < nnz; ++e) {
    const auto [r, c] = pattern[by_row[e]];
    if (r < 0 || r >= rows || c < 0 || c >= cols) return refuse("a pattern entry is out of range");
    ++s.first_[perm[r] + 1];
    s.col_[e] = static_cast<std::int32_t>(c);
  }
  for (std::int64_t k = 0; k < rows; ++k) s.first_[k + 1] += s.first_[k];
  if (!PreviousInColumn(rows, cols, s.first_, s.col_, &s.prev_)) {
    return refuse("a row of J repeats a column");
  }
  // Columns: the entries in each, at most two (rows sharing a column are adjacent in S's
  // graph, which is a path), at consecutive steps; finished at the smaller step.
  std::vector<std::int32_t> count(cols, 0), here(cols, -1), next(cols, -1), step(cols, -1);
  for (std::int64_t k = 0; k < rows; ++k) {
    for (std::int32_t e = s.first_[k]; e < s.first_[k + 1]; ++e) {
      const std::int32_t c = s.col_[e];
      if (count[c] == 0) {
        here[c] = e;
        step[c] = static_cast<std::int32_t>(k);
      } else if (count[c] == 1 && step[c] == k - 1) {
        next[c] = e;
      } else {
        return refuse("a column of J couples rows that are not neighbours in the path");
      }
      ++count[c];
    }
  }
  std::vector<std::int32_t> by_column(cols);
  std::iota(by_column.begin(), by_column.end(), 0);
  std::stable_sort(by_column.begin(), by_column.end(),
                   [&](std::int32_t a, std::int32_t b) { return step[a] < step[b]; });
  s.done_first_.assign(rows + 1, 0);
  for (std::int32_t c : by_column) {
    if (count[c] == 0) {
      s.free_cols_.push_back(c);
      continue;
    }
    ++s.done_first_[step[c] + 1];
    s.done_.push_back({c, here[c], next[c] >= 0 ? next[c] : static_cast<std::int32_t>(nnz)});
  }
  for (std::int64_t k = 0; k < rows; ++k) s.done_first_[k + 1] += s.done_first_[k];
  s.values_in_order_ = s.natural_;
  for (std::int64_t e = 0; e < nnz; ++e) {
    if (s.value_[e] != e) s.values_in_order_ = false;
  }
  s.wj_.assign(nnz + 1, 0.0);
  s.l_.assign(rows + 1, 0.0);
  s.dinv_.assign(rows, 0.0);
  s.rl_.assign(rows + 1, 0.0);
  s.rm_.assign(rows + 1, 0.0);
  return sweeps;
}

// Long (~100 lines) on purpose: the fused hot path of one evaluation, forward and backward sweep
// in one function so that the step's running values stay in registers between them.
template <bool kMu, bool kYMass, bool kInOrder>
DLM_SHORT_LOOPS TridiagonalSweeps::Status TridiagonalSweeps::Sweep(const Inputs& in,
                                                                  const Outputs& out) {
  const std::int64_t m = m_;
  const std::int32_t* order = order_.data();
  const std::int32_t* first = first_.data();
  const std::int32_t* col = col_.data();
  const std::int32_t* value = value_.data();
  const std::int32_t* prev = prev_.data();
  const double* J = in.J;
  const double* w = in.inverse_mass;
  const double* f = in.f;
  const double* y = in.y;
  const double ih = in.inverse_h;
  double* wj = wj_.data();
  double* L = l_.data();
  double* dinv = dinv_.data();
  double* rl = rl_.data();
  double* rm = rm_.data();
  // Forward: S's row k, both right-hand sides, and the elimination. The right-hand sides are
  // negated (r = −(J M⁻¹ f + …), −(C y − …)), so that the solutions are λ and μ themselves.
  double prev_dinv = 0.0, prev_rl = 0.0, prev_rm = 0.0;
  double max_diagonal = 0.0, min_pivot = std::numeric_limits<double>::infinity();
  std::int64_t min_step = -1;
  for (std::int64_t k = 0; k < m; ++k) {
    const std::int64_t r = kInOrder ? k : order[k];
    double diag = 0.0, off = 0.0, r_l = 0.0, r_m = 0.0;
    for (std::int32_t e = first[k]; e < first[k + 1]; ++e) {
      const std::int32_t c = col[e];
      const double j = J[kInOrder ? e : value[e]];
      const double u = kYMass ? j * w[c] : j;  // (W Jᵀ)_c
      wj[e] = u;
      diag += u * j;
      off += wj[prev[e]] * j;  // (W Jᵀ)_c of row k − 1, or the zero slot
      r_l -= u * f[c];  // J M⁻¹ (B + F): f is B + F with W = M⁻¹, M⁻¹ (B + F) with W = I
      if (kMu) r_m -= j * y[c];
    }
    // classical (no μ): no compensation
    r_l -= VelocityCompensation<kMu>(in.acc[r], kMu ? in.Vn[r] : 0.0, ih);
    if (kMu) r_m -= PositionCompensation(in.d[r], in.Pn[r], ih);
    const double l = off * prev_dinv;
    const double pivot = diag - l * off;
    r_l -= l * prev_rl;
    if (kMu) r_m -= l * prev_rm;
    max_diagonal = std::max(max_diagonal, std::abs(diag));
    if (!(pivot >= min_pivot)) {  // NaN counts as the smallest
      min_pivot = pivot;
      min_step = k;
    }
    const double di = 1.0 / pivot;
    L[k] = l;
    dinv[k] = di;
    rl[k] = r_l;
    if (kMu) rm[k] = r_m;
    prev_dinv = di, prev_rl = r_l, prev_rm = r_m;
  }
  floor_ = relative_pivot_ * max_diagonal;
  if (m > 0 && !(min_pivot > floor_)) {
    pivot_step_ = min_step;
    pivot_ = min_pivot;
    return Status::kPivot;
  }
  pivot_step_ = -1;
  // Backward: z_k, then the columns finished at k.
  const std::int32_t* done_first = done_first_.data();
  const Column* done = done_.data();
  double* x_dot = out.x_dot;
  double* y_dot = out.y_dot;
  double check = 0.0;
  double next_l = 0.0, next_m = 0.0, next_L = 0.0;  // z and l at k + 1 (0 beyond the end)
  for (std::int64_t k = m - 1; k >= 0; --k) {
    const std::int64_t r = kInOrder ? k : order[k];
    const double zl = rl[k] * dinv[k] - next_L * next_l;  // λ
    out.lambda[r] = zl;
    double zm = 0.0;
    if (kMu) {
      zm = rm[k] * dinv[k] - next_L * next_m;  // μ
      out.mu[r] = zm;
    }
    next_L = L[k];
    for (std::int32_t j = done_first[k]; j < done_first[k + 1]; ++j) {
      const Column& d = done[j];
      const std::int32_t c = d.col;
      const double u = wj[d.here], v = wj[d.next];
      const double yd = (kYMass ? w[c] * f[c] : f[c]) + (u * zl + v * next_l);
      const double xd = kMu ? y[c] + (u * zm + v * next_m) : y[c];
      y_dot[c] = yd;
      x_dot[c] = xd;
      check += yd + xd;
    }
    next_l = zl;
    next_m = zm;
  }
  for (std::int32_t c : free_cols_) {
    const double yd = kYMass ? w[c] * f[c] : f[c];
    y_dot[c] = yd;
    x_dot[c] = y[c];
    check += yd + y[c];
  }
  // Not finite when a component is not, or (rarely) when the sum itself overflowed.
  return std::isfinite(check) ? Status::kOk : Status::kNonFinite;
}

TridiagonalSweeps::Status TridiagonalSweeps::Run(const Inputs& in, const Outputs& out,
                                                 bool with_mu) {
  using Kernel = Status (TridiagonalSweeps::*)(const Inputs&, const Outputs&);
  // [μ][W = M⁻¹][values in order]
  static constexpr Kernel kKernels[2][2][2] = {
      {{&TridiagonalSweeps::Sweep<false, false, false>,
        &TridiagonalSweeps::Sweep<false, false, true>},
       {&TridiagonalSweeps::Sweep<false, true, false>,
        &TridiagonalSweeps::Sweep<false, true, true>}},
      {{&TridiagonalSweeps::Sweep<true, false, false>,
        &TridiagonalSweeps::Sweep<true, false, true>},
       {&TridiagonalSweeps::Sweep<true, true, false>,
        &TridiagonalSweeps::Sweep<true, true, true>}}};
  return (this->*kKernels[with_mu][y_mass_][values_in_order_])(in, out);
}

}  // namespace dlm
