// SPDX-License-Identifier: BSD-3-Clause
// The discrete, classical and Baumgarte multipliers for first-order constrained systems.
#include "dlm/internal/first_order_rhs.h"

#include <cmath>
#include <sstream>

#include "dlm/internal/compensated_rhs.h"
#include "dlm/error.h"
#include "dlm/internal/finite_check.h"

namespace dlm {

FirstOrderRhs::FirstOrderRhs(const FirstOrderSystem& system, const MultiplierOptions& options)
    : system_(system),
      options_(options),
      nx_(system.nx()),
      nc_(system.nc()),
      symmetric_S_(options.z_weight != Weighting::kInverseMass) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  const bool least_squares = options_.rank_deficient == RankDeficient::kLeastSquares;
  // More constraints than states can only be redundant: accepted with least squares.
  if (nx_ <= 0 || nc_ < 0 || (nc_ > nx_ && !least_squares)) {
    std::ostringstream os;
    os << "the first-order model has nx = " << nx_ << " states and nc = " << nc_
       << " constraints; expected nx > 0 and 0 <= nc <= nx"
       << (nc_ > nx_ ? kRankDeficientHint : "");
    throw Error(ReturnCode::kIllInput, os.str());
  }
  InitStepStart(nc_, 0);
  G_ = Matrix::Zero(nx_, nx_);
  lu_G_.Resize(nx_);
  C_ = Matrix::Zero(nc_, nx_);
  W_ = Matrix::Zero(nx_, nc_);
  S_ = Matrix::Zero(nc_, nc_);
  lu_S_.Resize(nc_);
  if (least_squares) {
    if (symmetric_S_) {
      least_squares_.Resize(nc_);
    } else {
      orthogonal_.Resize(nc_);
    }
  }
  if (options_.z_weight == Weighting::kUser) user_weight_ = Matrix::Zero(nx_, nx_);
  f_ = Vector::Zero(nx_);
  d_ = Vector::Zero(nc_);
  P_ = Vector::Zero(nc_);
  lambda_ = Vector::Zero(nc_);
  scratch_dot_ = Vector::Zero(nx_);
  corrector_w_ = Vector::Zero(nx_);
  if (system_.HasConstantLeadingMatrix()) FactorizeG(0.0, Vector::Zero(nx_), /*count=*/false);
}

void FirstOrderRhs::Factorize(DenseLu& lu, const Matrix& A, const char* name, double t,
                              bool count) {
  if (count) ++mutable_counters().factorizations;
  if (lu.Factorize(A)) return;
  std::ostringstream os;
  os << "at t = " << t << ": " << DenseLu::Diagnose(A, name)
     << ". Check for redundant constraints or a degenerate configuration";
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

bool FirstOrderRhs::FactorizeS(double t, bool count) {
  if (count) ++mutable_counters().factorizations;
  if (lu_S_.Factorize(S_)) return false;
  return FactorizeSRefused(t, count);
}

bool FirstOrderRhs::FactorizeSRefused(double t, bool count) {
  const double relative_pivot = options_.linear_solver.relative_pivot;
  if (options_.rank_deficient == RankDeficient::kLeastSquares) {
    const int rank = LeastSquares().Factorize(S_, relative_pivot);
    if (count) RecordRankDeficiency(t, rank);
    return true;
  }
  std::ostringstream os;
  os << "at t = " << t << ": " << DenseLu::Diagnose(S_, "C Z Cᵀ")
     << ". Check for redundant constraints or a degenerate configuration" << kRankDeficientHint;
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

void FirstOrderRhs::LambdaAtRankLoss(double t) {
  double beta = C_.norm() * f_.norm() + d_.norm();
  if (options_.formulation == Formulation::kDiscrete) {
    beta += inverse_step() * compensation_P().norm();
  } else if (options_.formulation == Formulation::kBaumgarte) {
    beta += options_.alpha * P_.norm();
  }
  SolveMinimumNorm(LeastSquares(), lambda_, &beta, options_.inconsistency_tolerance, "C Z Cᵀ",
                   "the multiplier lambda", t);
}

void FirstOrderRhs::FactorizeG(double t, ConstVectorRef x, bool count) {
  system_.LeadingMatrix(t, x, G_);
  Factorize(lu_G_, G_, "the leading matrix G", t, count);
}

void FirstOrderRhs::Violations(double t, const double* state, VectorRef P, VectorRef) {
  if (nc_ > 0) system_.Constraint(t, Eigen::Map<const Vector>(state, nx_), P);
}

void FirstOrderRhs::EvaluateForOutput(double t, const double* state) {
  Compute(t, state, scratch_dot_.data(), /*count=*/false);
}

void FirstOrderRhs::CorrectorTerms(double t, const double* state, const double* a, double gamma,
                                   VectorRef P_eff, VectorRef) {
  if (nc_ == 0) return;
  Eigen::Map<const Vector> x(state, nx_);
  system_.Constraint(t, x, P_eff);
  system_.ConstraintJacobian(t, x, C_);
  system_.ConstraintTimeTerm(t, x, d_);
  corrector_w_ = x - Eigen::Map<const Vector>(a, nx_);
  P_eff.noalias() -= C_ * corrector_w_;
  P_eff += gamma * d_;
}

void FirstOrderRhs::ProjectOntoTangent(double t, const double* state, const double* w,
                                       double* out) {
  SizeCorrectorStorage();
  // ρ = C w − d + P_eff with P_eff = d.
  if (nc_ > 0) system_.ConstraintTimeTerm(t, Eigen::Map<const Vector>(state, nx_), projection_P());
  ComputeProjection(t, state, w, out);
}

void FirstOrderRhs::Compute(double t, const double* state, double* state_dot, bool count) {
  Eigen::Map<const Vector> x(state, nx_);
  Eigen::Map<Vector> x_dot(state_dot, nx_);
  if (!system_.HasConstantLeadingMatrix()) FactorizeG(t, x, count);
  if (has_free_motion()) {
    EvaluateFreeMotion(t, state, state_dot);  // G⁻¹ (B + F)
    f_ = x_dot;
  } else {
    system_.Forces(t, x, f_);
    lu_G_.SolveInPlace(f_);  // f_ = G⁻¹ (B + F)
    x_dot = f_;
  }
  if (nc_ > 0) {
    system_.ConstraintJacobian(t, x, C_);
    system_.ConstraintTimeTerm(t, x, d_);
    switch (options_.z_weight) {
      case Weighting::kIdentity:
        W_ = C_.transpose();
        break;
      case Weighting::kInverseMass:
        W_ = C_.transpose();
        for (int j = 0; j < nc_; ++j) lu_G_.SolveInPlace(W_.col(j));
        break;
      case Weighting::kUser:
        options_.z_matrix(t, x, user_weight_);
        W_.noalias() = user_weight_ * C_.transpose();
        break;
    }
    S_.noalias() = C_ * W_;
    const bool rank_loss = FactorizeS(t, count);
    lambda_.noalias() = C_ * f_;
    const bool discrete = options_.formulation == Formulation::kDiscrete;
    AddPositionCompensation(nc_, d_.data(), compensation_P().data(),
                            discrete ? inverse_step() : 0.0, lambda_.data());
    if (options_.formulation == Formulation::kBaumgarte) {
      system_.Constraint(t, x, P_);
      lambda_ += options_.alpha * P_;
    }
    if (rank_loss) {
      LambdaAtRankLoss(t);
    } else {
      lu_S_.SolveInPlace(lambda_);
    }
    lambda_ = -lambda_;
    x_dot.noalias() += W_ * lambda_;
  }
  internal::CheckFinite(t, state_dot, nx_, nx_);
}

}  // namespace dlm
