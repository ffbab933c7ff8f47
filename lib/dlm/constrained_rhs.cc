// The discrete and classical multipliers of method.md §3, dense linear algebra.
#include "dlm/constrained_rhs.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

bool ConstrainedRhsOptions::IsValid(std::string* why) const {
  (void)why;  // Every enumerator is valid; kept for options added later.
  return true;
}

ConstrainedRhs::ConstrainedRhs(const MechanicalSystem& system,
                               const ConstrainedRhsOptions& options)
    : system_(system), options_(options), nq_(system.nq()), nc_(system.nc()) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  if (nq_ <= 0 || nc_ < 0 || nc_ > nq_) {
    std::ostringstream os;
    os << "the model has nq = " << nq_ << " positions and nc = " << nc_
       << " constraints; expected nq > 0 and 0 <= nc <= nq";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  start_.P = Vector::Zero(nc_);
  start_.V = Vector::Zero(nc_);
  M_ = Matrix::Zero(nq_, nq_);
  chol_M_.Resize(nq_);
  C_ = Matrix::Zero(nc_, nq_);
  W_ = Matrix::Zero(nq_, nc_);
  S_ = Matrix::Zero(nc_, nc_);
  chol_S_.Resize(nc_);
  if (options_.x_weight == Weighting::kIdentity) {
    S_x_ = Matrix::Zero(nc_, nc_);
    chol_S_x_.Resize(nc_);
  }
  rhs_ = Matrix::Zero(nc_, 2);
  f_ = Vector::Zero(nq_);
  acc_ = Vector::Zero(nc_);
  d_ = Vector::Zero(nc_);
  lambda_ = Vector::Zero(nc_);
  mu_ = Vector::Zero(nc_);
  scratch_dot_ = Vector::Zero(2 * nq_);
  if (system_.HasConstantMass()) {
    // Factorised once here; Compute then only solves with it.
    FactorizeMass(0.0, Vector::Zero(nq_), /*count=*/false);
  }
}

void ConstrainedRhs::FactorizeOrThrow(DenseCholesky& chol, const Matrix& A, const char* name,
                                      double t, bool count) {
  if (count) ++counters_.factorizations;
  if (chol.Factorize(A)) return;
  std::ostringstream os;
  os << "at t = " << t << ": " << DenseCholesky::Diagnose(A, name)
     << ". Check for redundant constraints, a degenerate configuration or a start value far "
        "from the constraint manifold";
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

void ConstrainedRhs::FactorizeMass(double t, ConstVectorRef x, bool count) {
  system_.Mass(t, x, M_);
  FactorizeOrThrow(chol_M_, M_, "the mass matrix M", t, count);
}

void ConstrainedRhs::BeginStep(double t_n, const double* state_n, double h) {
  if (!(h > 0.0) || !std::isfinite(h)) {
    std::ostringstream os;
    os << "the step size at t = " << t_n << " is " << h << "; it must be positive and finite";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  start_.t = t_n;
  start_.h = h;
  Violations(t_n, state_n, start_.P, start_.V);
  ++counters_.step_starts;
  if (nc_ > 0) {
    counters_.max_abs_P = std::max(counters_.max_abs_P, start_.P.cwiseAbs().maxCoeff());
    counters_.max_abs_V = std::max(counters_.max_abs_V, start_.V.cwiseAbs().maxCoeff());
  }
}

void ConstrainedRhs::SetStepSize(double h) {
  if (!(h > 0.0) || !std::isfinite(h)) {
    std::ostringstream os;
    os << "the step size is " << h << "; it must be positive and finite";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  start_.h = h;
}

void ConstrainedRhs::Violations(double t, const double* state, VectorRef P, VectorRef V) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  if (nc_ == 0) return;
  system_.Constraint(t, x, P);
  system_.ConstraintJacobian(t, x, C_);
  system_.ConstraintTimeTerm(t, x, d_);
  V.noalias() = C_ * y;
  V -= d_;
}

void ConstrainedRhs::Evaluate(double t, const double* state, double* state_dot) {
  ++counters_.rhs_evals;
  Compute(t, state, state_dot, /*count=*/true);
}

void ConstrainedRhs::EvaluateForOutput(double t, const double* state) {
  Compute(t, state, scratch_dot_.data(), /*count=*/false);
}

void ConstrainedRhs::Compute(double t, const double* state, double* state_dot, bool count) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  Eigen::Map<Vector> x_dot(state_dot, nq_), y_dot(state_dot + nq_, nq_);

  if (!system_.HasConstantMass()) FactorizeMass(t, x, count);
  system_.Forces(t, x, y, f_);
  chol_M_.SolveInPlace(f_);  // f_ = M⁻¹ (B + F)

  x_dot = y;
  y_dot = f_;
  if (nc_ > 0) {
    system_.ConstraintJacobian(t, x, C_);
    system_.AccelerationTerm(t, x, y, acc_);
    W_ = C_.transpose();
    chol_M_.SolveInPlace(W_);  // W = M⁻¹ Cᵀ
    S_.noalias() = C_ * W_;    // C M⁻¹ Cᵀ
    FactorizeOrThrow(chol_S_, S_, "C M⁻¹ Cᵀ", t, count);

    auto rhs_mu = rhs_.col(0);
    auto rhs_lambda = rhs_.col(1);
    rhs_lambda.noalias() = C_ * f_;
    rhs_lambda += acc_;
    if (options_.formulation == Formulation::kDiscrete) {
      const double inv_h = 1.0 / start_.h;
      rhs_lambda += inv_h * start_.V;
      system_.ConstraintTimeTerm(t, x, d_);
      rhs_mu.noalias() = C_ * y;
      rhs_mu += inv_h * start_.P - d_;
      if (options_.x_weight == Weighting::kInverseMass) {
        // One factorisation serves μ and λ. Two vector solves: for the small dense m of this
        // back end they are cheaper than one two-column (blocked) triangular solve.
        mu_ = -rhs_mu;
        lambda_ = -rhs_lambda;
        chol_S_.SolveInPlace(mu_);
        chol_S_.SolveInPlace(lambda_);
        x_dot.noalias() += W_ * mu_;
      } else {
        S_x_.noalias() = C_ * C_.transpose();
        FactorizeOrThrow(chol_S_x_, S_x_, "C Cᵀ", t, count);
        chol_S_x_.SolveInPlace(rhs_mu);
        chol_S_.SolveInPlace(rhs_lambda);
        mu_ = -rhs_mu;
        lambda_ = -rhs_lambda;
        x_dot.noalias() += C_.transpose() * mu_;
      }
    } else {
      chol_S_.SolveInPlace(rhs_lambda);
      lambda_ = -rhs_lambda;
      mu_.setZero();
    }
    y_dot.noalias() += W_ * lambda_;
  }

  for (int i = 0; i < 2 * nq_; ++i) {
    if (!std::isfinite(state_dot[i])) {
      std::ostringstream os;
      os << "at t = " << t << ": the right-hand side component " << i << " ("
         << (i < nq_ ? "x_dot[" : "y_dot[") << (i < nq_ ? i : i - nq_) << "]) is "
         << state_dot[i];
      throw Error(ReturnCode::kNonFinite, os.str());
    }
  }
}

}  // namespace dlm
