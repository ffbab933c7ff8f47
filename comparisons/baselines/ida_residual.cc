// SPDX-License-Identifier: BSD-3-Clause
// The DAE residual of the three IDA formulations (the top of ida_baseline.h),
// dense and from the declared sparsity, the violations ‖P‖∞, ‖V‖∞, and the start values from
// the classical multiplier.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <sstream>

#include "baselines/ida_baseline_internal.h"
#include "dlm/error.h"
#include "dlm/internal/mechanical_rhs.h"
#include "dlm/multiplier_options.h"
#include "dlm/internal/sparse_mechanical_rhs.h"

namespace dlm {

using ida_internal::Check;
using ida_internal::CheckFinite;
using ida_internal::NextUniform;

namespace ida_internal {

void CheckFinite(double t, const double* F, int size) {
  // A sum is finite unless a term is not (or it overflows, which a residual does not near
  // 1e308): one comparison per residual, the component searched only then.
  double sum = 0.0;
  for (int i = 0; i < size; ++i) sum += F[i];
  if (std::isfinite(sum)) return;
  for (int i = 0; i < size; ++i) {
    if (!std::isfinite(F[i])) {
      std::ostringstream os;
      os << "at t = " << t << ": the IDA residual component " << i
         << " is not finite; the model produced a non-finite value";
      throw Error(ReturnCode::kNonFinite, os.str());
    }
  }
}

}  // namespace ida_internal

namespace {

// y ← y + s A x for the column-major rows × cols matrix A with leading dimension ld: plain loops,
// since for the small models of the dense path the dispatch of Eigen's run-time-sized products
// costs more than their arithmetic (Andrews' residual: 3 300 instructions with them, 3 200 without).
void MultiplyAdd(const double* A, int rows, int cols, int ld, const double* x, double s,
                 double* y) {
  for (int j = 0; j < cols; ++j) {
    const double xj = s * x[j];
    const double* column = A + static_cast<std::ptrdiff_t>(j) * ld;
    for (int i = 0; i < rows; ++i) y[i] += column[i] * xj;
  }
}

// y ← y + s Aᵀ x, A as in MultiplyAdd (x has rows entries, y cols).
void MultiplyAddTransposed(const double* A, int rows, int cols, int ld, const double* x, double s,
                           double* y) {
  for (int j = 0; j < cols; ++j) {
    const double* column = A + static_cast<std::ptrdiff_t>(j) * ld;
    double sum = 0.0;
    for (int i = 0; i < rows; ++i) sum += column[i] * x[i];
    y[j] += s * sum;
  }
}

}  // namespace

void IdaBaseline::SubtractTimeTerms(double t, ConstVectorRef x) {
  Workspace& w = *work_;
  if (nc_ > 0 && rheonomic_) w.V.head(nc_) -= w.d;
  if (nv_ > 0) {
    system_.VelocityConstraintRhs(t, x, w.b);
    w.V.tail(nv_) -= w.b;
  }
}

void IdaBaseline::ConstraintRows(VectorRef rows) {
  const Workspace& w = *work_;
  switch (options_.formulation) {
    case IdaFormulation::kIndex3:
      if (nc_ > 0) rows.head(nc_) = w.P;
      if (nv_ > 0) rows.segment(nc_, nv_) = w.V.tail(nv_);
      break;
    case IdaFormulation::kIndex2:
      rows = w.V;
      break;
    case IdaFormulation::kGgl:
      rows.head(nk_) = w.V;
      if (nc_ > 0) rows.tail(nc_) = w.P;
      break;
  }
}

void IdaBaseline::EvaluateModel(double t, ConstVectorRef x, ConstVectorRef y, bool forces) {
  Workspace& w = *work_;
  EvaluationOutputs out;
  if (!system_.HasConstantMass() || !w.mass_ready) out.M = w.M.data();
  if (forces) out.f = w.f.data();
  if (nc_ > 0) {
    out.C = w.J.data();
    out.ld_C = nk_;
    if (options_.formulation != IdaFormulation::kIndex2) out.P = w.P.data();
    if (rheonomic_ && options_.formulation != IdaFormulation::kIndex3) out.d = w.d.data();
  }
  system_.Evaluate(t, x, y, out);
  w.mass_ready = system_.HasConstantMass();
  if (nv_ > 0) system_.VelocityConstraintMatrix(t, x, w.J.bottomRows(nv_));
  w.x_evaluated = x;
  w.t_evaluated = t;
  w.evaluated = true;
}

void IdaBaseline::EnsureEvaluatedAt(double t, ConstVectorRef x) {
  const Workspace& w = *work_;
  if (w.evaluated && w.t_evaluated == t && w.x_evaluated == x) return;
  EvaluateModel(t, x, x, /*forces=*/false);  // y is not used without f
}

void IdaBaseline::Residual(double t, const double* u, const double* u_dot, double* F) {
  if (sparse_) {
    SparseResidual(t, u, u_dot, F);
    return;
  }
  Workspace& w = *work_;
  Eigen::Map<const Vector> x(u, nq_), y(u + nq_, nq_);
  Eigen::Map<Vector> F_c(F + 2 * nq_, nu_ - 2 * nq_);

  EvaluateModel(t, x, y, /*forces=*/true);

  // ẋ − y (− Cᵀμ) = 0 and M ẏ − (B + F) − Jᵀλ = 0.
  const int n = nq_;
  for (int i = 0; i < n; ++i) F[i] = u_dot[i] - u[n + i];
  if (options_.formulation == IdaFormulation::kGgl && nc_ > 0) {
    MultiplyAddTransposed(w.J.data(), nc_, n, nk_, u + 2 * n + nk_, -1.0, F);
  }
  for (int i = 0; i < n; ++i) F[n + i] = -w.f[i];
  MultiplyAdd(w.M.data(), n, n, n, u_dot + n, 1.0, F + n);
  MultiplyAddTransposed(w.J.data(), nk_, n, nk_, u + 2 * n, -1.0, F + n);

  // The constraint rows: V = [C y − d; A y − b] where the formulation uses it.
  if (options_.formulation != IdaFormulation::kIndex3 || nv_ > 0) {
    w.V.setZero();
    MultiplyAdd(w.J.data(), nk_, n, nk_, u + n, 1.0, w.V.data());
    SubtractTimeTerms(t, x);
  }
  ConstraintRows(F_c);

  CheckFinite(t, F, nu_);
}

void IdaBaseline::SparseResidual(double t, const double* u, const double* u_dot, double* F) {
  Workspace& w = *work_;
  const int n = nq_, b = w.block;
  Eigen::Map<const Vector> x(u, n), y(u + n, n);
  const double* lambda = u + 2 * n;
  const double* mu = u + 2 * n + nk_;
  double* F_x = F;
  double* F_y = F + n;
  double* F_c = F + 2 * n;
  if (!system_.HasConstantMass() || !w.mass_ready) {
    system_.MassBlocks(t, x, w.mass_blocks.data());
    w.mass_ready = system_.HasConstantMass();
  }
  Eigen::Map<Vector> f_map(F_y, n);
  system_.Forces(t, x, y, f_map);  // F_y = f, then F_y = M ẏ − f below
  if (nk_ > 0) system_.JacobianValues(t, x, w.jac_values.data());

  // M ẏ − (B + F), block by block.
  for (int beta = 0; beta < n / b; ++beta) {
    const double* block = w.mass_blocks.data() + static_cast<size_t>(beta) * b * b;
    const double* y_dot = u_dot + n + beta * b;
    for (int a = 0; a < b; ++a) {
      double sum = 0.0;
      for (int c = 0; c < b; ++c) sum += block[c * b + a] * y_dot[c];
      F_y[beta * b + a] = sum - F_y[beta * b + a];
    }
  }
  for (int i = 0; i < n; ++i) F_x[i] = u_dot[i] - u[n + i];  // ẋ − y
  const bool ggl = options_.formulation == IdaFormulation::kGgl;
  const bool uses_V = options_.formulation != IdaFormulation::kIndex3 || nv_ > 0;
  if (uses_V) w.V.setZero();
  // − Jᵀλ, − Cᵀμ (GGL) and V = J y, one pass over the nonzeros of J.
  for (size_t e = 0; e < w.jac_entries.size(); ++e) {
    const int r = static_cast<int>(w.jac_entries[e].first);
    const int c = static_cast<int>(w.jac_entries[e].second);
    const double v = w.jac_values[e];
    F_y[c] -= v * lambda[r];
    if (ggl && r < nc_) F_x[c] -= v * mu[r];
    if (uses_V) w.V[r] += v * u[n + c];
  }
  if (uses_V) {
    if (nc_ > 0 && rheonomic_) system_.ConstraintTimeTerm(t, x, w.d);
    SubtractTimeTerms(t, x);
  }
  if (nc_ > 0 && options_.formulation != IdaFormulation::kIndex2) system_.Constraint(t, x, w.P);
  Eigen::Map<Vector> constraint_rows(F_c, nu_ - 2 * n);
  ConstraintRows(constraint_rows);
  CheckFinite(t, F, nu_);
}

void IdaBaseline::Violations(double t, const double* u, double* max_P, double* max_V) {
  Workspace& w = *work_;
  Eigen::Map<const Vector> x(u, nq_), y(u + nq_, nq_);
  *max_P = 0.0;
  *max_V = 0.0;
  if (nk_ == 0) return;
  w.d.setZero();
  if (sparse_) {
    if (nc_ > 0) {
      system_.Constraint(t, x, w.P);
      if (rheonomic_) system_.ConstraintTimeTerm(t, x, w.d);
    }
    if (nv_ > 0) system_.VelocityConstraintRhs(t, x, w.b);
    system_.JacobianValues(t, x, w.jac_values.data());
    w.V.setZero();
    for (size_t e = 0; e < w.jac_entries.size(); ++e) {
      w.V[w.jac_entries[e].first] += w.jac_values[e] * y[w.jac_entries[e].second];
    }
  } else {
    // One pass for P, C and (rheonomic constraints) d; A and b per quantity.
    EvaluationOutputs out;
    if (nc_ > 0) {
      out.P = w.P.data();
      out.C = w.J.data();
      out.ld_C = nk_;
      if (rheonomic_) out.d = w.d.data();
      system_.Evaluate(t, x, y, out);
    }
    if (nv_ > 0) {
      system_.VelocityConstraintMatrix(t, x, w.J.bottomRows(nv_));
      system_.VelocityConstraintRhs(t, x, w.b);
    }
    w.evaluated = false;  // J was overwritten away from the residual's point
    w.V.noalias() = w.J * y;
  }
  if (nc_ > 0) {
    *max_P = w.P.cwiseAbs().maxCoeff();
    w.V.head(nc_) -= w.d;
  }
  if (nv_ > 0) w.V.tail(nv_) -= w.b;
  *max_V = w.V.cwiseAbs().maxCoeff();
}

void IdaBaseline::StartValues(double t0, ConstVectorRef x0, ConstVectorRef y0, VectorRef u0,
                              VectorRef u_dot0) const {
  CheckState(system_, x0, y0, "IdaBaseline start value");
  if (u0.size() != nu_ || u_dot0.size() != nu_) {
    std::ostringstream os;
    os << "IdaBaseline::StartValues: u0 and u_dot0 have " << u0.size() << " and " << u_dot0.size()
       << " components; the IDA state has " << nu_;
    throw Error(ReturnCode::kIllInput, os.str());
  }
  const int n = nq_;
  MultiplierOptions classical_options;
  classical_options.formulation = Formulation::kClassical;
  classical_options.x_weight = Weighting::kInverseMass;
  classical_options.y_weight = Weighting::kInverseMass;
  std::unique_ptr<SteppedRhs> classical;
  if (sparse_) {
    classical = std::make_unique<SparseMechanicalRhs>(system_, classical_options);
  } else {
    classical = std::make_unique<MechanicalRhs>(system_, classical_options);
  }
  Vector state(2 * n), state_dot(2 * n);
  state << x0, y0;
  classical->Evaluate(t0, state.data(), state_dot.data());
  classical->EvaluateForOutput(t0, state.data());
  u0.setZero();
  u_dot0.setZero();
  u0.head(n) = x0;
  u0.segment(n, n) = y0;
  u0.segment(2 * n, nk_) = classical->lambda();
  u_dot0.head(n) = y0;  // ẋ = y + Cᵀμ with μ₀ = 0
  u_dot0.segment(n, n) = state_dot.tail(n);
}

}  // namespace dlm
