// SPDX-License-Identifier: BSD-3-Clause
// The DAE residual of the three IDA formulations (the top of ida_baseline.h),
// dense and from the declared sparsity, the violations ‖P‖∞, ‖V‖∞, and the start values from
// the classical multiplier.
#include <algorithm>
#include <cmath>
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

void IdaBaseline::SubtractTimeTerms(double t, ConstVectorRef x) {
  Workspace& w = *work_;
  if (nc_ > 0) {
    system_.ConstraintTimeTerm(t, x, w.d);
    w.V.head(nc_) -= w.d;
  }
  if (nv_ > 0) {
    system_.VelocityConstraintRhs(t, x, w.b);
    w.V.tail(nv_) -= w.b;
  }
}

void IdaBaseline::ConstraintRows(double t, ConstVectorRef x, VectorRef rows) {
  const Vector& V = work_->V;
  switch (options_.formulation) {
    case IdaFormulation::kIndex3:
      if (nc_ > 0) system_.Constraint(t, x, rows.head(nc_));
      if (nv_ > 0) rows.segment(nc_, nv_) = V.tail(nv_);
      break;
    case IdaFormulation::kIndex2:
      rows = V;
      break;
    case IdaFormulation::kGgl:
      rows.head(nk_) = V;
      if (nc_ > 0) system_.Constraint(t, x, rows.tail(nc_));
      break;
  }
}

void IdaBaseline::Residual(double t, const double* u, const double* u_dot, double* F) {
  if (sparse_) {
    SparseResidual(t, u, u_dot, F);
    return;
  }
  Workspace& w = *work_;
  Eigen::Map<const Vector> x(u, nq_), y(u + nq_, nq_), lambda(u + 2 * nq_, nk_);
  Eigen::Map<const Vector> x_dot(u_dot, nq_), y_dot(u_dot + nq_, nq_);
  Eigen::Map<Vector> F_x(F, nq_), F_y(F + nq_, nq_), F_c(F + 2 * nq_, nu_ - 2 * nq_);

  if (!system_.HasConstantMass() || !w.mass_ready) {
    system_.Mass(t, x, w.M);
    w.mass_ready = system_.HasConstantMass();
  }
  system_.Forces(t, x, y, w.f);
  if (nc_ > 0) system_.ConstraintJacobian(t, x, w.J.topRows(nc_));
  if (nv_ > 0) system_.VelocityConstraintMatrix(t, x, w.J.bottomRows(nv_));

  // ẋ − y (− Cᵀμ) = 0 and M ẏ − (B + F) − Jᵀλ = 0.
  F_x = x_dot - y;
  if (options_.formulation == IdaFormulation::kGgl && nc_ > 0) {
    Eigen::Map<const Vector> mu(u + 2 * nq_ + nk_, nc_);
    F_x.noalias() -= w.J.topRows(nc_).transpose() * mu;
  }
  F_y.noalias() = w.M * y_dot;
  F_y -= w.f;
  F_y.noalias() -= w.J.transpose() * lambda;

  // The constraint rows: V = [C y − d; A y − b] where the formulation uses it.
  if (options_.formulation != IdaFormulation::kIndex3 || nv_ > 0) {
    w.V.noalias() = w.J * y;
    SubtractTimeTerms(t, x);
  }
  ConstraintRows(t, x, F_c);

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
    SubtractTimeTerms(t, x);
  }
  Eigen::Map<Vector> constraint_rows(F_c, nu_ - 2 * n);
  ConstraintRows(t, x, constraint_rows);
  CheckFinite(t, F, nu_);
}

void IdaBaseline::Violations(double t, const double* u, double* max_P, double* max_V) {
  Workspace& w = *work_;
  Eigen::Map<const Vector> x(u, nq_), y(u + nq_, nq_);
  *max_P = 0.0;
  *max_V = 0.0;
  if (nk_ == 0) return;
  if (sparse_) {
    if (nc_ > 0) {
      system_.Constraint(t, x, w.P);
      *max_P = w.P.cwiseAbs().maxCoeff();
      system_.ConstraintTimeTerm(t, x, w.d);
    }
    if (nv_ > 0) system_.VelocityConstraintRhs(t, x, w.b);
    system_.JacobianValues(t, x, w.jac_values.data());
    w.V.setZero();
    for (size_t e = 0; e < w.jac_entries.size(); ++e) {
      w.V[w.jac_entries[e].first] += w.jac_values[e] * y[w.jac_entries[e].second];
    }
    if (nc_ > 0) w.V.head(nc_) -= w.d;
    if (nv_ > 0) w.V.tail(nv_) -= w.b;
    *max_V = w.V.cwiseAbs().maxCoeff();
    return;
  }
  if (nc_ > 0) {
    system_.Constraint(t, x, w.P);
    *max_P = w.P.cwiseAbs().maxCoeff();
    system_.ConstraintJacobian(t, x, w.J.topRows(nc_));
    system_.ConstraintTimeTerm(t, x, w.d);
  }
  if (nv_ > 0) {
    system_.VelocityConstraintMatrix(t, x, w.J.bottomRows(nv_));
    system_.VelocityConstraintRhs(t, x, w.b);
  }
  w.V.noalias() = w.J * y;
  if (nc_ > 0) w.V.head(nc_) -= w.d;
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
