// SPDX-License-Identifier: BSD-3-Clause
// The fixed CSC pattern of the IDA Newton matrix and the column groups of its difference
// quotients (docs/notes/ida_baseline.md §4, "The Jacobian" and "Declared sparsity"): probed from
// dense evaluations, or derived from the model's declared sparsity.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "baselines/ida_baseline_internal.h"

namespace dlm {
namespace {

// The time of pattern probe `probe` (0: the start): a nearby time for the perturbed probes, so
// that a term whose time factor vanishes at t0 (an excitation sin ω t at t0 = 0) still shows.
double ProbeTime(double t0, int probe) {
  return probe == 0 ? t0 : t0 + 1e-3 * probe * std::max(1.0, std::abs(t0));
}

}  // namespace

using ida_internal::Check;
using ida_internal::CheckFinite;
using ida_internal::NextUniform;

// Longer than ~80 lines because the probe, the structural blocks, the CSC layout and the
// positions of each block are four passes over the same local dense masks; split, they would
// pass those masks between functions that have no meaning of their own.
void IdaBaseline::ProbePattern(double t0, const double* u0, const double* u_dot0) {
  if (sparse_) {
    DeclaredPattern(t0, u0, u_dot0);
    return;
  }
  const int n = nq_, nu = nu_, nxy = 2 * nq_;
  Workspace& w = *work_;
  SparsePattern& p = *pattern_;
  // dense[col * nu + row]: 1 where the entry is structurally nonzero.
  std::vector<char> dense(static_cast<size_t>(nu) * nu, 0);
  std::vector<char> fd(static_cast<size_t>(nxy) * nu, 0);  // difference-quotient part
  std::vector<char> mass(static_cast<size_t>(n) * n, 0);
  std::vector<char> jac(static_cast<size_t>(nk_) * n, 0);

  std::vector<double> u(u0, u0 + nu), u_dot(u_dot0, u_dot0 + nu), F(nu), F_pert(nu);
  std::uint64_t seed = 0x9E3779B97F4A7C15ULL;
  for (int probe = 0; probe < 3; ++probe) {
    const double tp = ProbeTime(t0, probe);
    if (probe > 0) {
      // A nearby generic point, so that entries vanishing at the start (at rest, at x₂ = 0,
      // with μ = 0, or at t0 = 0 for a time-dependent term) are found; the derivatives are
      // perturbed too (M(x) ẏ).
      for (int j = 0; j < nu; ++j) {
        u[j] = u0[j] + 1e-3 * std::max(1.0, std::abs(u0[j])) * NextUniform(&seed);
        u_dot[j] = u_dot0[j] + 1e-3 * std::max(1.0, std::abs(u_dot0[j])) * NextUniform(&seed);
      }
    }
    Residual(tp, u.data(), u_dot.data(), F.data());
    for (int j = 0; j < nxy; ++j) {
      const double saved = u[j];
      const double inc = 1e-6 * std::max(1.0, std::abs(saved));
      u[j] = saved + inc;
      // A non-finite value here would be a dependence too; the residual then throws, which
      // fails the run with the model's message.
      Residual(tp, u.data(), u_dot.data(), F_pert.data());
      u[j] = saved;
      for (int i = 0; i < nu; ++i) {
        if (F_pert[i] != F[i]) fd[static_cast<size_t>(j) * nu + i] = 1;
      }
    }
    Eigen::Map<const Vector> x(u.data(), n);
    system_.Mass(tp, x, w.M);
    if (nc_ > 0) system_.ConstraintJacobian(tp, x, w.J.topRows(nc_));
    if (nv_ > 0) system_.VelocityConstraintMatrix(tp, x, w.J.bottomRows(nv_));
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        if (w.M(i, j) != 0.0) mass[static_cast<size_t>(j) * n + i] = 1;
      }
      for (int i = 0; i < nk_; ++i) {
        if (w.J(i, j) != 0.0) jac[static_cast<size_t>(j) * nk_ + i] = 1;
      }
    }
  }
  w.mass_ready = false;  // M and J were overwritten at the probe points
  w.evaluated = false;
  // The P rows (index 3, GGL) get C exactly (ConstraintJacobian; automatic differentiation for
  // the models derived from AutoDiffMechanicalSystem), not by a difference quotient.
  const int P_row0 = DensePRow0();
  if (P_row0 >= 0) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < nc_; ++i) fd[static_cast<size_t>(j) * nu + P_row0 + i] = 0;
    }
  }

  auto at = [&](int row, int col) -> char& { return dense[static_cast<size_t>(col) * nu + row]; };
  for (int j = 0; j < nxy; ++j) {
    for (int i = 0; i < nu; ++i) {
      if (fd[static_cast<size_t>(j) * nu + i]) at(i, j) = 1;
    }
  }
  for (int i = 0; i < n; ++i) at(i, i) = 1;  // c_j I
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (mass[static_cast<size_t>(j) * n + i]) at(n + i, n + j) = 1;  // c_j M
    }
    for (int i = 0; i < nk_; ++i) {
      if (!jac[static_cast<size_t>(j) * nk_ + i]) continue;
      at(n + j, 2 * n + i) = 1;  // −Jᵀ
      if (options_.formulation == IdaFormulation::kGgl && i < nc_) {
        at(j, 2 * n + nk_ + i) = 1;  // −Cᵀ
      }
      if (P_row0 >= 0 && i < nc_) at(P_row0 + i, j) = 1;  // C
    }
  }

  // CSC, rows ascending within a column.
  p.col_ptr.assign(nu + 1, 0);
  p.row_ind.clear();
  std::vector<long> position(static_cast<size_t>(nu) * nu, -1);
  for (int j = 0; j < nu; ++j) {
    for (int i = 0; i < nu; ++i) {
      if (!at(i, j)) continue;
      position[static_cast<size_t>(j) * nu + i] = static_cast<long>(p.row_ind.size());
      p.row_ind.push_back(i);
    }
    p.col_ptr[j + 1] = static_cast<sunindextype>(p.row_ind.size());
  }
  p.values.assign(p.row_ind.size(), 0.0);
  auto pos = [&](int row, int col) { return position[static_cast<size_t>(col) * nu + row]; };

  p.fd_entries.assign(nxy, {});
  for (int j = 0; j < nxy; ++j) {
    for (int i = 0; i < nu; ++i) {
      if (fd[static_cast<size_t>(j) * nu + i]) p.fd_entries[j].emplace_back(i, pos(i, j));
    }
  }
  p.x_diag.resize(n);
  for (int i = 0; i < n; ++i) p.x_diag[i] = pos(i, i);
  p.mass.assign(static_cast<size_t>(n) * n, -1);
  p.lambda.assign(static_cast<size_t>(nk_) * n, -1);
  p.mu.assign(static_cast<size_t>(nc_) * n, -1);
  p.P_dense.assign(static_cast<size_t>(nc_) * n, -1);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) p.mass[static_cast<size_t>(j) * n + i] = pos(n + i, n + j);
    for (int i = 0; i < nk_; ++i) {
      p.lambda[static_cast<size_t>(j) * nk_ + i] = pos(n + j, 2 * n + i);
      if (options_.formulation == IdaFormulation::kGgl && i < nc_) {
        p.mu[static_cast<size_t>(j) * nc_ + i] = pos(j, 2 * n + nk_ + i);
      }
      if (P_row0 >= 0 && i < nc_) p.P_dense[static_cast<size_t>(j) * nc_ + i] = pos(P_row0 + i, j);
    }
  }

  GroupColumns();
  stats_.jacobian_nonzeros = static_cast<long>(p.row_ind.size());
}

int IdaBaseline::DensePRow0() const {
  if (options_.formulation == IdaFormulation::kIndex3) return 2 * nq_;
  if (options_.formulation == IdaFormulation::kGgl) return 2 * nq_ + nk_;
  return -1;
}

void IdaBaseline::GroupColumns() {
  SparsePattern& p = *pattern_;
  const int nu = nu_, nxy = 2 * nq_;
  // Greedy grouping of the x, y columns: a column joins the first group none of whose columns
  // has a difference-quotient row in common with it.
  p.groups.clear();
  std::vector<std::vector<char>> used;
  for (int j = 0; j < nxy; ++j) {
    size_t g = 0;
    for (; g < p.groups.size(); ++g) {
      bool clash = false;
      for (const auto& entry : p.fd_entries[j]) {
        if (used[g][entry.first]) {
          clash = true;
          break;
        }
      }
      if (!clash) break;
    }
    if (g == p.groups.size()) {
      p.groups.emplace_back();
      used.emplace_back(nu, 0);
    }
    p.groups[g].push_back(j);
    for (const auto& entry : p.fd_entries[j]) used[g][entry.first] = 1;
  }
  stats_.jacobian_groups = static_cast<int>(p.groups.size());
}

// Longer than ~80 lines for the reason of ProbePattern: the structural rules, the probe of the
// undeclared dependences, the pruning and the CSC positions work on the same column lists.
void IdaBaseline::DeclaredPattern(double t0, const double* u0, const double* u_dot0) {
  const int n = nq_, nxy = 2 * nq_, b = work_->block;
  Workspace& w = *work_;
  SparsePattern& p = *pattern_;
  const bool ggl = options_.formulation == IdaFormulation::kGgl;
  const bool index3 = options_.formulation == IdaFormulation::kIndex3;
  // The rows of J at each position column, and the columns (support) of each row of J.
  std::vector<std::vector<int>> rows_at(n), support(nk_);
  for (const auto& e : w.jac_entries) {
    rows_at[e.second].push_back(static_cast<int>(e.first));
    support[e.first].push_back(static_cast<int>(e.second));
  }
  // columns[j]: the rows of column j of the IDA Jacobian; fd[j] (j < 2n): those that the
  // difference quotient of column j fills.
  std::vector<std::vector<int>> columns(nu_), fd(nxy);
  for (int k = 0; k < n; ++k) {
    for (int r : rows_at[k]) {
      // Row r of J depends on x only through the positions of its support (C = P_x: the Hessian
      // of P_r lives in support × support; assumed for the rows of A too).
      for (int j : support[r]) {
        fd[k].push_back(n + j);  // ∂(M ẏ − f − Jᵀλ)_j/∂x_k through Jᵀλ
        if (ggl && r < nc_) fd[k].push_back(j);  // ∂(Cᵀμ)_j/∂x_k
      }
      // V_r (index 2, GGL; index 3: the rows of A) by differences; the P rows get C exactly
      // (below): a forward difference of P errs by O(increment), and the Newton matrix of a
      // long chain amplifies that by the condition of C Cᵀ (∝ N²) until Newton diverges.
      if (!(index3 && r < nc_)) fd[k].push_back(2 * n + r);
      if (!(index3 && r < nc_)) fd[n + k].push_back(2 * n + r);  // ∂V_r/∂y_k = J(r, k)
    }
    fd[n + k].push_back(k);  // ∂(ẋ − y)_k/∂y_k = −1
  }
  // What the model does not declare: the dependence of the forces on x and y, and (when M is not
  // constant) of the mass blocks on x, probed at the start and two nearby points.
  std::vector<double> u(u0, u0 + nxy);
  std::uint64_t seed = 0x9E3779B97F4A7C15ULL;
  auto perturb = [&](int probe) {
    for (int j = 0; j < nxy; ++j) {
      u[j] =
          probe == 0 ? u0[j] : u0[j] + 1e-3 * std::max(1.0, std::abs(u0[j])) * NextUniform(&seed);
    }
  };
  Vector f0(n), f1(n);
  bool forces_constant = true;
  for (int probe = 0; probe < 3 && forces_constant; ++probe) {
    const double tp = ProbeTime(t0, probe);
    perturb(probe);
    Eigen::Map<const Vector> x(u.data(), n), y(u.data() + n, n);
    system_.Forces(tp, x, y, probe == 0 ? f0 : f1);
    if (probe > 0 && f1 != f0) forces_constant = false;
  }
  std::vector<double> blocks0(w.mass_blocks.size()), blocks1(w.mass_blocks.size());
  for (int probe = 0; probe < 3; ++probe) {
    if (forces_constant && system_.HasConstantMass()) break;
    const double tp = ProbeTime(t0, probe);
    perturb(probe);
    Eigen::Map<Vector> x(u.data(), n), y(u.data() + n, n);
    system_.Forces(tp, x, y, f0);
    if (!system_.HasConstantMass()) system_.MassBlocks(tp, x, blocks0.data());
    for (int j = 0; j < nxy; ++j) {
      const double saved = u[j];
      u[j] = saved + 1e-6 * std::max(1.0, std::abs(saved));
      if (!forces_constant) {
        system_.Forces(tp, x, y, f1);
        for (int i = 0; i < n; ++i) {
          if (f1[i] != f0[i]) fd[j].push_back(n + i);
        }
      }
      if (j < n && !system_.HasConstantMass()) {
        system_.MassBlocks(tp, x, blocks1.data());
        for (size_t q = 0; q < blocks1.size(); ++q) {
          if (blocks1[q] != blocks0[q]) {
            const int beta = static_cast<int>(q / (b * b));
            fd[j].push_back(n + beta * b + static_cast<int>(q % b));  // row a of block β
          }
        }
      }
      u[j] = saved;
    }
  }
  for (int j = 0; j < nxy; ++j) {
    std::sort(fd[j].begin(), fd[j].end());
    fd[j].erase(std::unique(fd[j].begin(), fd[j].end()), fd[j].end());
  }
  // The rules above over-approximate (the chain's Hessian of |e|² couples only like coordinates):
  // keep the entries whose difference quotient is nonzero at the start or at one of two nearby
  // points, every component of u and u̇ perturbed (so that entries vanishing at rest or at
  // μ = 0 are kept). Grouped: the columns of a group share no structural row, so each change is
  // that of one column. O(groups · nnz) per point.
  p.fd_entries.assign(nxy, {});
  for (int j = 0; j < nxy; ++j) {
    for (int i : fd[j]) p.fd_entries[j].emplace_back(i, -1);
  }
  GroupColumns();
  std::vector<std::vector<char>> keep(nxy);
  for (int j = 0; j < nxy; ++j) keep[j].assign(fd[j].size(), 0);
  std::vector<double> uu(nu_), ud(nu_), F(nu_), F_pert(nu_);
  for (int probe = 0; probe < 3; ++probe) {
    const double tp = ProbeTime(t0, probe);
    for (int j = 0; j < nu_; ++j) {
      uu[j] = u0[j], ud[j] = u_dot0[j];
      if (probe > 0) {
        uu[j] += 1e-3 * std::max(1.0, std::abs(u0[j])) * NextUniform(&seed);
        ud[j] += 1e-3 * std::max(1.0, std::abs(u_dot0[j])) * NextUniform(&seed);
      }
    }
    Residual(tp, uu.data(), ud.data(), F.data());
    const std::vector<double> saved = uu;
    for (const std::vector<int>& group : p.groups) {
      for (int j : group) uu[j] += 1e-6 * std::max(1.0, std::abs(uu[j]));
      Residual(tp, uu.data(), ud.data(), F_pert.data());
      for (int j : group) {
        uu[j] = saved[j];
        for (size_t q = 0; q < fd[j].size(); ++q) {
          if (F_pert[fd[j][q]] != F[fd[j][q]]) keep[j][q] = 1;
        }
      }
    }
  }
  w.mass_ready = false;
  for (int j = 0; j < nxy; ++j) {
    size_t kept = 0;
    for (size_t q = 0; q < fd[j].size(); ++q) {
      if (keep[j][q]) fd[j][kept++] = fd[j][q];
    }
    fd[j].resize(kept);
    columns[j] = fd[j];
  }
  // The exactly known blocks: c_j I, c_j M (the mass blocks), −Jᵀ, −Cᵀ (GGL), C in the P rows.
  for (int k = 0; k < n; ++k) columns[k].push_back(k);
  const int P_row0 = index3 ? 2 * n : ggl ? 2 * n + nk_ : -1;
  if (P_row0 >= 0) {
    for (const auto& e : w.jac_entries) {
      if (e.first < nc_) columns[e.second].push_back(P_row0 + static_cast<int>(e.first));
    }
  }
  for (int k = 0; k < n; ++k) {
    const int first = k - k % b;
    for (int a = 0; a < b; ++a) columns[n + k].push_back(n + first + a);
  }
  for (int r = 0; r < nk_; ++r) {
    for (int j : support[r]) {
      columns[2 * n + r].push_back(n + j);
      if (ggl && r < nc_) columns[2 * n + nk_ + r].push_back(j);
    }
  }
  p.col_ptr.assign(nu_ + 1, 0);
  p.row_ind.clear();
  for (int j = 0; j < nu_; ++j) {
    std::vector<int>& rows = columns[j];
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    p.row_ind.insert(p.row_ind.end(), rows.begin(), rows.end());
    p.col_ptr[j + 1] = static_cast<sunindextype>(p.row_ind.size());
  }
  p.values.assign(p.row_ind.size(), 0.0);
  auto pos = [&](int row, int col) -> long {
    const auto begin = p.row_ind.begin() + p.col_ptr[col];
    const auto end = p.row_ind.begin() + p.col_ptr[col + 1];
    const auto it = std::lower_bound(begin, end, static_cast<sunindextype>(row));
    return (it != end && *it == row) ? static_cast<long>(it - p.row_ind.begin()) : -1;
  };
  p.fd_entries.assign(nxy, {});
  for (int j = 0; j < nxy; ++j) {
    for (int i : fd[j]) p.fd_entries[j].emplace_back(i, pos(i, j));
  }
  p.x_diag.resize(n);
  for (int i = 0; i < n; ++i) p.x_diag[i] = pos(i, i);
  p.mass_entries.assign(static_cast<size_t>(n) * b, -1);
  for (int beta = 0; beta < n / b; ++beta) {
    for (int c = 0; c < b; ++c) {
      for (int a = 0; a < b; ++a) {
        p.mass_entries[(static_cast<size_t>(beta) * b + c) * b + a] =
            pos(n + beta * b + a, n + beta * b + c);
      }
    }
  }
  p.lambda_entries.resize(w.jac_entries.size());
  p.mu_entries.assign(w.jac_entries.size(), -1);
  p.P_entries.assign(w.jac_entries.size(), -1);
  for (size_t e = 0; e < w.jac_entries.size(); ++e) {
    const int r = static_cast<int>(w.jac_entries[e].first);
    const int c = static_cast<int>(w.jac_entries[e].second);
    p.lambda_entries[e] = pos(n + c, 2 * n + r);
    if (ggl && r < nc_) p.mu_entries[e] = pos(c, 2 * n + nk_ + r);
    if (P_row0 >= 0 && r < nc_) p.P_entries[e] = pos(P_row0 + r, c);
  }
  GroupColumns();
  stats_.jacobian_nonzeros = static_cast<long>(p.row_ind.size());
}

}  // namespace dlm
