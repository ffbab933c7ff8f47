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

  std::fill(p.values.begin(), p.values.end(), 0.0);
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

  // The exactly known blocks, at the unperturbed x.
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
    return;
  }
  if (!system_.HasConstantMass() || !w.mass_ready) {
    system_.Mass(t, x, w.M);
    w.mass_ready = system_.HasConstantMass();
  }
  if (nc_ > 0) system_.ConstraintJacobian(t, x, w.J.topRows(nc_));
  if (nv_ > 0) system_.VelocityConstraintMatrix(t, x, w.J.bottomRows(nv_));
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
  ProbePattern(t_pattern, u_probe.data(), u_dot_probe.data());
  const Vector u_copy = u, u_dot_copy = u_dot;
  Vector F(nu_);
  Residual(t, u_copy.data(), u_dot_copy.data(), F.data());
  Jacobian(t, cj, u_copy.data(), u_dot_copy.data(), F.data());
  const SparsePattern& p = *pattern_;
  Matrix dense = Matrix::Zero(nu_, nu_);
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
