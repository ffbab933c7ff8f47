// The discrete, classical and Baumgarte multipliers of docs/method.md §3 and §6 for mechanical
// systems, dense linear algebra.
#include "dlm/mechanical_rhs.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {
namespace {

// X = Y can share one factorisation unless a weight is user-supplied (two callbacks cannot be
// told apart).
bool SharesFactorization(const MultiplierOptions& o) {
  return o.x_weight == o.y_weight && o.x_weight != Weighting::kUser;
}

[[noreturn]] void ThrowNonFinite(double t, int i, int nq, double value) {
  std::ostringstream os;
  os << "at t = " << t << ": the right-hand side component " << i << " ("
     << (i < nq ? "x_dot[" : "y_dot[") << (i < nq ? i : i - nq) << "]) is " << value
     << "; the model produced a non-finite value";
  throw Error(ReturnCode::kNonFinite, os.str());
}

// The model's own output, named before the multiplier solve spreads it over every component.
[[noreturn]] void ThrowNonFiniteForce(double t, int i, double value) {
  std::ostringstream os;
  os << "at t = " << t << ": the model's force component " << i << " (Forces f[" << i
     << "], B + F) is " << value << "; the model produced a non-finite value";
  throw Error(ReturnCode::kNonFinite, os.str());
}

}  // namespace

MechanicalRhs::MechanicalRhs(const MechanicalSystem& system, const MultiplierOptions& options)
    : system_(system),
      options_(options),
      nq_(system.nq()),
      nc_(system.nc()),
      nv_(system.nv()),
      nk_(system.nc() + system.nv()),
      x_shares_y_(SharesFactorization(options)) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  if (nq_ <= 0 || nc_ < 0 || nv_ < 0 || nk_ > nq_) {
    std::ostringstream os;
    os << "the model has nq = " << nq_ << " positions, nc = " << nc_ << " holonomic and nv = "
       << nv_ << " velocity-level constraints; expected nq > 0 and nc + nv <= nq";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  const char* weight = options_.y_weight == Weighting::kInverseMass ? " M⁻¹ "
                       : options_.y_weight == Weighting::kIdentity  ? " "
                                                                    : " Y ";
  s_y_name_ = nv_ == 0   ? std::string("C") + weight + "Cᵀ"
              : nc_ == 0 ? std::string("A") + weight + "Aᵀ"
                         : std::string("[C; A]") + weight + "[C; A]ᵀ";
  InitStepStart(nc_, nk_);
  M_ = Matrix::Zero(nq_, nq_);
  chol_M_.Resize(nq_);
  J_ = Matrix::Zero(nk_, nq_);
  W_y_ = Matrix::Zero(nq_, nk_);
  S_y_ = Matrix::Zero(nk_, nk_);
  chol_S_y_.Resize(nk_);
  if (!x_shares_y_) {
    W_x_ = Matrix::Zero(nq_, nc_);
    S_x_ = Matrix::Zero(nc_, nc_);
    chol_S_x_.Resize(nc_);
  }
  if (options_.x_weight == Weighting::kUser || options_.y_weight == Weighting::kUser) {
    user_weight_ = Matrix::Zero(nq_, nq_);
  }
  f_ = Vector::Zero(nq_);
  acc_ = Vector::Zero(nk_);
  d_ = Vector::Zero(nc_);
  b_ = Vector::Zero(nv_);
  P_ = Vector::Zero(nc_);
  V_ = Vector::Zero(nk_);
  lambda_ = Vector::Zero(nk_);
  mu_ = Vector::Zero(nc_);
  scratch_dot_ = Vector::Zero(2 * nq_);
  if (system_.HasConstantMass()) {
    // Factorised once here; Compute then only solves with it.
    FactorizeMass(0.0, Vector::Zero(nq_), /*count=*/false);
  }
}

void MechanicalRhs::Factorize(DenseCholesky& chol, const Matrix& A, const char* name, double t,
                              bool count) {
  if (count) ++mutable_counters().factorizations;
  if (chol.Factorize(A)) return;
  std::ostringstream os;
  os << "at t = " << t << ": " << DenseCholesky::Diagnose(A, name)
     << ". Check for redundant constraints, a degenerate configuration or a start value far "
        "from the constraint manifold";
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

void MechanicalRhs::FactorizeMass(double t, ConstVectorRef x, bool count) {
  system_.Mass(t, x, M_);
  Factorize(chol_M_, M_, "the mass matrix M", t, count);
}

void MechanicalRhs::Jacobian(double t, ConstVectorRef x) {
  if (nc_ > 0) system_.ConstraintJacobian(t, x, J_.topRows(nc_));
  if (nv_ > 0) system_.VelocityConstraintMatrix(t, x, J_.bottomRows(nv_));
}

void MechanicalRhs::ApplyWeight(Weighting weighting, const WeightFn& matrix, double t,
                                ConstVectorRef x, const Eigen::Ref<const Matrix>& B,
                                MatrixRef out) {
  switch (weighting) {
    case Weighting::kIdentity:
      out = B.transpose();
      break;
    case Weighting::kInverseMass:
      out = B.transpose();
      chol_M_.SolveInPlace(out);
      break;
    case Weighting::kUser:
      matrix(t, x, user_weight_);
      out.noalias() = user_weight_ * B.transpose();
      break;
  }
}

void MechanicalRhs::Violations(double t, const double* state, VectorRef P, VectorRef V) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  if (nk_ == 0) return;
  if (nc_ > 0) system_.Constraint(t, x, P);
  VelocityResiduals(system_, t, x, y, J_, d_, b_, V);
}

void MechanicalRhs::EvaluateForOutput(double t, const double* state) {
  Compute(t, state, scratch_dot_.data(), /*count=*/false);
}

void MechanicalRhs::Compute(double t, const double* state, double* state_dot, bool count) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  Eigen::Map<Vector> x_dot(state_dot, nq_), y_dot(state_dot + nq_, nq_);

  if (!system_.HasConstantMass()) FactorizeMass(t, x, count);
  if (free_motion_) {
    const int flag = free_motion_(t, state, state_dot);
    if (flag != 0) {
      std::ostringstream os;
      os << "at t = " << t << ": the free-motion right-hand side returned " << flag;
      throw Error(flag > 0 ? ReturnCode::kRecoverable : ReturnCode::kCallbackFailed, os.str());
    }
    f_ = y_dot;  // M⁻¹ (B + F)
  } else {
    system_.Forces(t, x, y, f_);
    for (int i = 0; i < nq_; ++i) {
      if (!std::isfinite(f_[i])) ThrowNonFiniteForce(t, i, f_[i]);
    }
    chol_M_.SolveInPlace(f_);  // f_ = M⁻¹ (B + F)
    x_dot = y;
    y_dot = f_;
  }
  if (nk_ > 0) {
    Jacobian(t, x);
    if (nc_ > 0) system_.AccelerationTerm(t, x, y, acc_.head(nc_));
    if (nv_ > 0) system_.VelocityAccelerationTerm(t, x, y, acc_.tail(nv_));
    ApplyWeight(options_.y_weight, options_.y_matrix, t, x, J_, W_y_);  // Y Jᵀ
    S_y_.noalias() = J_ * W_y_;
    Factorize(chol_S_y_, S_y_, s_y_name_.c_str(), t, count);

    lambda_.noalias() = J_ * f_;
    lambda_ += acc_;
    mu_.setZero();
    switch (options_.formulation) {
      case Formulation::kDiscrete: {
        const double inv_h = inverse_step();
        lambda_ += inv_h * step_start().V;
        if (nc_ == 0) break;
        system_.ConstraintTimeTerm(t, x, d_);
        mu_.noalias() = J_.topRows(nc_) * y;
        mu_ += inv_h * step_start().P - d_;
        if (x_shares_y_) {
          // C X Cᵀ is the leading block of J Y Jᵀ: its factor is the leading block of L.
          chol_S_y_.SolveLeadingInPlace(nc_, mu_);
          mu_ = -mu_;
          x_dot.noalias() += W_y_.leftCols(nc_) * mu_;
        } else {
          ApplyWeight(options_.x_weight, options_.x_matrix, t, x, J_.topRows(nc_), W_x_);
          S_x_.noalias() = J_.topRows(nc_) * W_x_;
          Factorize(chol_S_x_, S_x_, "C X Cᵀ", t, count);
          chol_S_x_.SolveInPlace(mu_);
          mu_ = -mu_;
          x_dot.noalias() += W_x_ * mu_;
        }
        break;
      }
      case Formulation::kBaumgarte:
        Violations(t, state, P_, V_);
        lambda_ += (2.0 * options_.alpha) * V_;
        lambda_.head(nc_) += (options_.beta * options_.beta) * P_;
        break;
      case Formulation::kClassical:
        break;
    }
    chol_S_y_.SolveInPlace(lambda_);
    lambda_ = -lambda_;
    y_dot.noalias() += W_y_ * lambda_;
  }

  for (int i = 0; i < 2 * nq_; ++i) {
    if (!std::isfinite(state_dot[i])) ThrowNonFinite(t, i, nq_, state_dot[i]);
  }
}

}  // namespace dlm
