// SPDX-License-Identifier: BSD-3-Clause
// The Newton matrix J = ∂F/∂u + c_j ∂F/∂u̇ given to IDA (docs/notes/ida_baseline.md §4): the
// exactly known blocks and the grouped difference quotients of the x, y columns.
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "baselines/ida_baseline_internal.h"
#include "dlm/internal/callback_guard.h"

namespace dlm {

using ida_internal::Check;
using ida_internal::CheckFinite;
using ida_internal::NextUniform;

// Longer than ~80 lines: the grouped difference quotients and the exactly known blocks of the
// dense-model and the declared-sparsity paths fill the same values array in one pass each.
void IdaBaseline::Jacobian(double t, double cj, const double* u, const double* u_dot,
                           const double* F) {
  Workspace& w = *work_;
  SparsePattern& p = *pattern_;
  const int n = nq_;
  if (analytic_) {  // "klu": the analytic matrix gathered into the fixed pattern
    w.newton.setZero();
    AnalyticJacobian(t, cj, u, u_dot, w.newton.data());
    for (int j = 0; j < nu_; ++j) {
      for (sunindextype k = p.col_ptr[j]; k < p.col_ptr[j + 1]; ++k) {
        p.values[k] = w.newton(p.row_ind[k], j);
      }
    }
    return;
  }
  double h = 0.0;
  if (ida_mem_ != nullptr) Check(IDAGetCurrentStep(ida_mem_, &h), "IDAGetCurrentStep");

  // IDA's own increment (idaLsDenseDQJac), from the error weights and h.
  std::vector<double>& weights = w.weights;
  Weights(u, weights.data());
  const double srur = std::sqrt(std::numeric_limits<double>::epsilon());
  for (int j = 0; j < 2 * n; ++j) {
    double inc =
        std::max(srur * std::max(std::abs(u[j]), std::abs(h * u_dot[j])), 1.0 / weights[j]);
    if (h * u_dot[j] < 0.0) inc = -inc;
    w.inc[j] = (u[j] + inc) - u[j];
  }
  // The x, y columns by grouped forward differences of the residual, added to p.values.
  auto difference_quotients = [&] {
    std::copy(u, u + nu_, w.u_pert.begin());
    for (const std::vector<int>& group : p.groups) {
      for (int j : group) w.u_pert[j] = u[j] + w.inc[j];
      Residual(t, w.u_pert.data(), u_dot, w.F_pert.data());
      ++residual_evals_;
      ++stats_.residual_evals_jacobian;
      for (int j : group) {
        const double inv = 1.0 / w.inc[j];
        for (const auto& entry : p.fd_entries[j]) {
          p.values[entry.second] += (w.F_pert[entry.first] - F[entry.first]) * inv;
        }
        w.u_pert[j] = u[j];
      }
    }
  };

  // The exactly known blocks at the unperturbed x, then the difference quotients (which move
  // the workspace's evaluation point).
  std::fill(p.values.begin(), p.values.end(), 0.0);
  Eigen::Map<const Vector> x(u, n);
  if (sparse_) {
    if (!system_.HasConstantMass() || !w.mass_ready) {
      system_.MassBlocks(t, x, w.mass_blocks.data());
      w.mass_ready = system_.HasConstantMass();
    }
    if (nk_ > 0) system_.JacobianValues(t, x, w.jac_values.data());
    for (int i = 0; i < n; ++i) p.values[p.x_diag[i]] += cj;
    for (size_t q = 0; q < p.mass_entries.size(); ++q) {
      p.values[p.mass_entries[q]] += cj * w.mass_blocks[q];
    }
    for (size_t e = 0; e < w.jac_values.size(); ++e) {
      p.values[p.lambda_entries[e]] -= w.jac_values[e];
      if (p.mu_entries[e] >= 0) p.values[p.mu_entries[e]] -= w.jac_values[e];
      if (p.P_entries[e] >= 0) p.values[p.P_entries[e]] += w.jac_values[e];
    }
    difference_quotients();
    return;
  }
  EnsureEvaluatedAt(t, x);  // M and C of the residual IDA has just evaluated at u
  for (int i = 0; i < n; ++i) p.values[p.x_diag[i]] += cj;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const long k = p.mass[static_cast<size_t>(j) * n + i];
      if (k >= 0) {
        p.values[k] += cj * w.M(i, j);
      } else if (w.M(i, j) != 0.0) {
        ++stats_.pattern_misses;
      }
    }
    for (int i = 0; i < nk_; ++i) {
      const long k = p.lambda[static_cast<size_t>(j) * nk_ + i];
      if (k >= 0) {
        p.values[k] -= w.J(i, j);
      } else if (w.J(i, j) != 0.0) {
        ++stats_.pattern_misses;
      }
      if (options_.formulation == IdaFormulation::kGgl && i < nc_) {
        const long km = p.mu[static_cast<size_t>(j) * nc_ + i];
        if (km >= 0) {
          p.values[km] -= w.J(i, j);
        } else if (w.J(i, j) != 0.0) {
          ++stats_.pattern_misses;
        }
      }
      if (i < nc_ && !p.P_dense.empty()) {
        const long kp = p.P_dense[static_cast<size_t>(j) * nc_ + i];
        if (kp >= 0) {
          p.values[kp] += w.J(i, j);
        } else if (w.J(i, j) != 0.0 && DensePRow0() >= 0) {
          ++stats_.pattern_misses;
        }
      }
    }
  }
  difference_quotients();
}

void IdaBaseline::AnalyticJacobian(double t, double cj, const double* u, const double* u_dot,
                                   double* J) {
  Workspace& w = *work_;
  const int n = nq_, m = nc_;
  Eigen::Map<const Vector> x(u, n), y(u + n, n);
  Eigen::Map<Matrix> newton(J, nu_, nu_);
  EnsureEvaluatedAt(t, x);  // M and C of the residual IDA has just evaluated at u
  const bool ggl = options_.formulation == IdaFormulation::kGgl;
  const bool has_V = options_.formulation != IdaFormulation::kIndex3;
  TangentOutputs tangents;
  tangents.a = u_dot + n;    // ẏ
  tangents.w = u + 2 * n;    // λ (the holonomic ones: nv = 0 here)
  tangents.K = w.K.data();
  tangents.f_y = w.f_y.data();
  tangents.H = w.H.data();
  if (has_V && m > 0) tangents.G = w.G.data();
  system_.EvaluateTangents(t, x, y, tangents);
  if (ggl && m > 0) {
    TangentOutputs mu_term;
    mu_term.w = u + 2 * n + nk_;  // μ
    mu_term.H = w.H_mu.data();
    system_.EvaluateTangents(t, x, y, mu_term);
  }
  const auto C = w.J.topRows(m);
  // Kinematic rows ẋ − y (− Cᵀμ): c_j I (− ∂(Cᵀμ)/∂x), −I, (−Cᵀ in the μ columns).
  newton.block(0, 0, n, n).diagonal().setConstant(cj);
  newton.block(0, n, n, n).diagonal().setConstant(-1.0);
  if (ggl && m > 0) {
    newton.block(0, 0, n, n) -= w.H_mu;
    newton.block(0, 2 * n + nk_, n, m) = -C.transpose();
  }
  // Dynamic rows M ẏ − f − Cᵀλ: K − ∂(Cᵀλ)/∂x, c_j M − ∂f/∂y, −Cᵀ.
  newton.block(n, 0, n, n) = w.K - w.H;
  newton.block(n, n, n, n) = cj * w.M - w.f_y;
  newton.block(n, 2 * n, n, m) = -C.transpose();
  // Constraint rows: V = C y − d (index 2, GGL) and P (index 3, GGL).
  if (has_V && m > 0) {
    newton.block(2 * n, 0, m, n) = w.G;
    newton.block(2 * n, n, m, n) = C;
  }
  if (DensePRow0() >= 0 && m > 0) newton.block(DensePRow0(), 0, m, n) = C;
}

Matrix IdaBaseline::GeneratedJacobian(double t, double cj, ConstVectorRef u, ConstVectorRef u_dot) {
  return GeneratedJacobian(t, u, u_dot, t, cj, u, u_dot);
}

Matrix IdaBaseline::GeneratedJacobian(double t_pattern, ConstVectorRef u_pattern,
                                      ConstVectorRef u_dot_pattern, double t, double cj,
                                      ConstVectorRef u, ConstVectorRef u_dot) {
  for (ConstVectorRef v : {u_pattern, u_dot_pattern, u, u_dot}) {
    CheckState(nu_, v, "u, u_dot", "GeneratedJacobian");
  }
  const Vector u_probe = u_pattern, u_dot_probe = u_dot_pattern;
  const Vector u_copy = u, u_dot_copy = u_dot;
  Vector F(nu_);
  Matrix dense = Matrix::Zero(nu_, nu_);
  if (analytic_ && options_.linear_solver == "dense") {  // no pattern: what IDA is given
    Residual(t, u_copy.data(), u_dot_copy.data(), F.data());
    AnalyticJacobian(t, cj, u_copy.data(), u_dot_copy.data(), dense.data());
    return dense;
  }
  ProbePattern(t_pattern, u_probe.data(), u_dot_probe.data());
  Residual(t, u_copy.data(), u_dot_copy.data(), F.data());
  Jacobian(t, cj, u_copy.data(), u_dot_copy.data(), F.data());
  const SparsePattern& p = *pattern_;
  for (int j = 0; j < nu_; ++j) {
    for (sunindextype k = p.col_ptr[j]; k < p.col_ptr[j + 1]; ++k) {
      dense(p.row_ind[k], j) = p.values[k];
    }
  }
  return dense;
}

int IdaBaseline::JacobianFn(double t, double cj, N_Vector u, N_Vector u_dot, N_Vector F,
                            SUNMatrix J, void* user_data, N_Vector /*tmp1*/, N_Vector /*tmp2*/,
                            N_Vector /*tmp3*/) {
  auto* self = static_cast<IdaBaseline*>(user_data);
  return GuardCallback(&self->error_, [&] {
    if (self->analytic_ && SUNMatGetID(J) == SUNMATRIX_DENSE) {
      // IDA zeroes the matrix before every call: write the entries in place (column-major).
      self->AnalyticJacobian(t, cj, N_VGetArrayPointer(u), N_VGetArrayPointer(u_dot),
                             SUNDenseMatrix_Data(J));
      return;
    }
    self->Jacobian(t, cj, N_VGetArrayPointer(u), N_VGetArrayPointer(u_dot), N_VGetArrayPointer(F));
    const SparsePattern& p = *self->pattern_;
    if (SUNMatGetID(J) == SUNMATRIX_DENSE) {
      // IDA zeroes the matrix before every call; scatter the pattern's values, column-major.
      for (int j = 0; j < self->nu_; ++j) {
        double* column = SUNDenseMatrix_Column(J, j);
        for (sunindextype k = p.col_ptr[j]; k < p.col_ptr[j + 1]; ++k) {
          column[p.row_ind[k]] = p.values[k];
        }
      }
      return;
    }
    // IDA zeroes the matrix (pattern included) before every call: write all of it.
    std::copy(p.col_ptr.begin(), p.col_ptr.end(), SUNSparseMatrix_IndexPointers(J));
    std::copy(p.row_ind.begin(), p.row_ind.end(), SUNSparseMatrix_IndexValues(J));
    std::copy(p.values.begin(), p.values.end(), SUNSparseMatrix_Data(J));
  });
}

}  // namespace dlm
