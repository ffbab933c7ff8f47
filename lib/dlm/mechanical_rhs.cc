// SPDX-License-Identifier: BSD-3-Clause
// The discrete, classical and Baumgarte multipliers of docs/method.md §3 and §7.8 for mechanical
// systems, dense linear algebra.
#include "dlm/internal/mechanical_rhs.h"

#include <cmath>
#include <sstream>

#include "dlm/internal/dense_cholesky.h"
#include "dlm/error.h"
#include "dlm/internal/finite_check.h"

namespace dlm {
namespace {

// X = Y can share one factorisation unless a weight is user-supplied (two callbacks cannot be
// told apart).
bool SharesFactorization(const MultiplierOptions& o) {
  return o.x_weight == o.y_weight && o.x_weight != Weighting::kUser;
}

// The model's own output, named before the multiplier solve spreads it over every component:
// the first non-finite entry of f (nq values, AllFinite refused them).
[[noreturn]] DLM_COLD void ThrowNonFiniteForce(double t, const double* f, int nq) {
  int i = 0;
  while (i + 1 < nq && std::isfinite(f[i])) ++i;
  const double value = f[i];
  std::ostringstream os;
  os << "at t = " << t << ": the model's force component " << i << " (Forces f[" << i
     << "], B + F) is " << value << "; the model produced a non-finite value";
  throw Error(ReturnCode::kNonFinite, os.str());
}

}  // namespace

MechanicalRhs::MechanicalRhs(const MechanicalSystem& system, const MultiplierOptions& options)
    : MechanicalWorkspace(system),
      system_(system),
      options_(options),
      x_shares_y_(SharesFactorization(options)) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  // More constraints than positions can only be redundant: allowed with least squares.
  const bool redundant_allowed = options.rank_deficient == RankDeficient::kLeastSquares;
  if (nq_ <= 0 || nc_ < 0 || nv_ < 0 || (nk_ > nq_ && !redundant_allowed)) {
    std::ostringstream os;
    os << "the model has nq = " << nq_ << " positions, nc = " << nc_
       << " holonomic and nv = " << nv_
       << " velocity-level constraints; expected nq > 0 and nc + nv <= nq (more "
       << "constraints than positions are redundant: pass --rank-deficient least-squares)";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  const char* weight = options_.y_weight == Weighting::kInverseMass ? " M⁻¹ "
                       : options_.y_weight == Weighting::kIdentity  ? " "
                                                                    : " Y ";
  s_y_name_ = nv_ == 0   ? std::string("C") + weight + "Cᵀ"
              : nc_ == 0 ? std::string("A") + weight + "Aᵀ"
                         : std::string("[C; A]") + weight + "[C; A]ᵀ";
  InitStepStart(nc_, nk_);
  kernel_ = MakeDenseMultiplierKernel(nq_, nk_, nc_, x_shares_y_, /*allow_fixed_sizes=*/true,
                                      options_.linear_solver.relative_pivot);
  M_ = Matrix::Zero(nq_, nq_);
  J_ = Matrix::Zero(nk_, nq_);
  if (options_.x_weight == Weighting::kUser || options_.y_weight == Weighting::kUser) {
    user_weight_ = Matrix::Zero(nq_, nq_);
  }
  if (options_.rank_deficient == RankDeficient::kLeastSquares) {
    least_squares_y_.Resize(nk_);
    least_squares_x_.Resize(nc_);  // C X Cᵀ, or the leading block of J Y Jᵀ when nv > 0
    chol_S_x_.Resize(nc_);
  }
  if (system_.HasConstantMass()) {
    // Factorised once here; Compute then only solves with it.
    system_.Mass(0.0, Vector::Zero(nq_), M_);
    FactorizeMass(0.0, /*count=*/false);
  }
}

DLM_COLD void MechanicalRhs::ThrowRefused(const Eigen::Ref<const Matrix>& refused, const char* name,
                                          double t, bool hint) const {
  std::ostringstream os;
  os << "at t = " << t << ": "
     << DenseCholesky::Diagnose(refused, name, options_.linear_solver.relative_pivot)
     << ". Check for redundant constraints, a degenerate configuration or a start value far "
        "from the constraint manifold";
  if (hint) os << kRankDeficientHint;
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

// Out of line and cold, as everything below up to FactorizeMass: the full-rank evaluation keeps
// the code size (and the inlining) it has without rank loss (callgrind figures:
// docs/notes/small_systems.md).
DLM_COLD bool MechanicalRhs::FactorizeRefused(LeastSquaresSolver* least_squares,
                                              const Eigen::Ref<const Matrix>& refused,
                                              const char* name, double t, bool count) {
  if (least_squares == nullptr) ThrowRefused(refused, name, t, /*hint=*/true);
  const int rank = least_squares->Factorize(refused, options_.linear_solver.relative_pivot);
  if (count) RecordRankDeficiency(t, rank);
  return true;
}

DLM_COLD void MechanicalRhs::SolveAtRankLoss(double t, ConstVectorRef y, bool with_mu,
                                             bool velocity_deficient, bool position_deficient,
                                             double* x_dot, double* y_dot) {
  Eigen::Map<Vector> xd(x_dot, nq_), yd(y_dot, nq_);
  if (with_mu) {
    if (x_shares_y_) {  // here J Y Jᵀ was refused, and with it the leading block's factor
      SharedMuAtRankLoss(t, y);
      xd.noalias() += kernel_->PositionWeight() * mu_;
    } else if (position_deficient) {
      SolveLeastSquares(least_squares_x_, mu_, MuScale(y), "C X Cᵀ", "the multiplier mu", t);
      mu_ = -mu_;
      xd.noalias() += kernel_->PositionWeight() * mu_;
    } else {
      kernel_->Solve(mu_.data(), nullptr, x_dot, y_dot);
    }
  }
  if (velocity_deficient) {
    SolveLeastSquares(least_squares_y_, lambda_, LambdaScale(), s_y_name_.c_str(),
                      "the multiplier lambda", t);
    lambda_ = -lambda_;
    yd.noalias() += kernel_->VelocityWeight() * lambda_;
  } else {
    kernel_->Solve(nullptr, lambda_.data(), x_dot, y_dot);
  }
}

DLM_COLD void MechanicalRhs::SharedMuAtRankLoss(double t, ConstVectorRef y) {
  if (nv_ == 0) {
    SolveLeastSquares(least_squares_y_, mu_, MuScale(y), s_y_name_.c_str(), "the multiplier mu", t);
  } else {
    // The leading block C Y Cᵀ of a rank-deficient J Y Jᵀ, on its own (counted with it).
    const auto S_x = kernel_->VelocitySystem().topLeftCorner(nc_, nc_);
    if (chol_S_x_.Factorize(S_x, options_.linear_solver.relative_pivot)) {
      chol_S_x_.SolveInPlace(mu_);
    } else {
      FactorizeRefused(&least_squares_x_, S_x, "C X Cᵀ", t, /*count=*/false);
      SolveLeastSquares(least_squares_x_, mu_, MuScale(y), "C X Cᵀ", "the multiplier mu", t);
    }
  }
  mu_ = -mu_;
}

double MechanicalRhs::MuScale(ConstVectorRef y) const {
  return J_.topRows(nc_).norm() * y.norm() + d_.norm() + inverse_step() * compensation_P().norm();
}

double MechanicalRhs::LambdaScale() const {
  const bool discrete = options_.formulation == Formulation::kDiscrete;
  const bool baumgarte = options_.formulation == Formulation::kBaumgarte;
  return J_.norm() * f_.norm() + acc_.norm() +
         (discrete ? inverse_step() * compensation_V().norm() : 0.0) +
         (baumgarte ? 2.0 * options_.alpha * V_.norm() + options_.beta * options_.beta * P_.norm()
                    : 0.0);
}

void MechanicalRhs::FactorizeMass(double t, bool count) {
  if (count) ++mutable_counters().factorizations;
  if (!kernel_->FactorizeMass(M_.data())) ThrowRefused(M_, "the mass matrix M", t, false);
}

const double* MechanicalRhs::UserWeight(const WeightFn& matrix, double t, ConstVectorRef x) {
  matrix(t, x, user_weight_);
  return user_weight_.data();
}

void MechanicalRhs::Violations(double t, const double* state, VectorRef P, VectorRef V) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  if (nk_ == 0) return;
  if (nv_ > 0) {
    if (nc_ > 0) system_.Constraint(t, x, P);
    VelocityResiduals(system_, t, x, y, J_, d_, b_, V);
    return;
  }
  // Holonomic only (every step start): P, C and d from one pass, V = C y − d.
  EvaluationOutputs out;
  out.P = P.data(), out.C = J_.data(), out.ld_C = nk_, out.d = d_.data();
  system_.Evaluate(t, x, y, out);
  V.noalias() = J_ * y;
  V -= d_;
}

void MechanicalRhs::EvaluateForOutput(double t, const double* state) {
  Compute(t, state, scratch_dot_.data(), /*count=*/false);
}

void MechanicalRhs::AccelerationTerms(double t, const double* state, VectorRef acc) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  if (nc_ > 0) system_.AccelerationTerm(t, x, y, acc.head(nc_));
  if (nv_ > 0) system_.VelocityAccelerationTerm(t, x, y, acc.tail(nv_));
}

void MechanicalRhs::Compute(double t, const double* state, double* state_dot, bool count) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  Eigen::Map<Vector> x_dot(state_dot, nq_), y_dot(state_dot + nq_, nq_);
  const bool discrete = options_.formulation == Formulation::kDiscrete;
  const bool with_mu = discrete && nc_ > 0;

  // One pass over the model for everything this evaluation needs.
  EvaluationOutputs out;
  if (!system_.HasConstantMass()) out.M = M_.data();
  if (!has_free_motion()) out.f = f_.data();
  if (nc_ > 0) {
    out.C = J_.data();
    out.ld_C = nk_;
    out.acc = acc_.data();
    if (with_mu) out.d = d_.data();
  }
  system_.Evaluate(t, x, y, out);
  if (nv_ > 0) {
    system_.VelocityConstraintMatrix(t, x, J_.bottomRows(nv_));
    system_.VelocityAccelerationTerm(t, x, y, acc_.tail(nv_));
  }

  if (out.M) FactorizeMass(t, count);
  if (has_free_motion()) {
    EvaluateFreeMotion(t, state, state_dot);  // (ẋ, M⁻¹ (B + F))
    f_ = y_dot;
  } else {
    if (!internal::AllFinite(f_.data(), nq_)) ThrowNonFiniteForce(t, f_.data(), nq_);
    kernel_->FreeMotion(y.data(), f_.data(), state_dot, state_dot + nq_);  // f_ = M⁻¹ (B + F)
  }
  if (nk_ > 0) {
    const bool least_squares = options_.rank_deficient == RankDeficient::kLeastSquares;
    if (count) ++mutable_counters().factorizations;
    bool velocity_deficient = false, position_deficient = false;
    const double* const y_user =
        options_.y_weight == Weighting::kUser ? UserWeight(options_.y_matrix, t, x) : nullptr;
    if (!kernel_->FactorizeVelocitySystem(J_.data(), options_.y_weight, y_user)) {
      velocity_deficient = FactorizeRefused(least_squares ? &least_squares_y_ : nullptr,
                                            kernel_->VelocitySystem(), s_y_name_.c_str(), t, count);
    }
    // ρ_λ = J M⁻¹ f + acc (+ V_n/h), ρ_μ = C y − d + P_n/h (compensated_rhs.h)
    const double inv_h = discrete ? inverse_step() : 0.0;
    kernel_->RightHandSides(J_.data(), f_.data(), y.data(), acc_.data(), compensation_V().data(),
                            d_.data(), compensation_P().data(), inv_h, lambda_.data(),
                            with_mu ? mu_.data() : nullptr);
    if (with_mu) {
      if (!x_shares_y_) {
        if (count) ++mutable_counters().factorizations;
        const double* const x_user =
            options_.x_weight == Weighting::kUser ? UserWeight(options_.x_matrix, t, x) : nullptr;
        if (!kernel_->FactorizePositionSystem(J_.data(), options_.x_weight, x_user)) {
          position_deficient = FactorizeRefused(least_squares ? &least_squares_x_ : nullptr,
                                                kernel_->PositionSystem(), "C X Cᵀ", t, count);
        }
      }
    } else {
      mu_.setZero();
    }
    if (options_.formulation == Formulation::kBaumgarte) {
      Violations(t, state, P_, V_);
      lambda_ += (2.0 * options_.alpha) * V_;
      lambda_.head(nc_) += (options_.beta * options_.beta) * P_;
    }
    if (velocity_deficient || position_deficient) {
      SolveAtRankLoss(t, y, with_mu, velocity_deficient, position_deficient, state_dot,
                      state_dot + nq_);
    } else {
      kernel_->Solve(with_mu ? mu_.data() : nullptr, lambda_.data(), state_dot, state_dot + nq_);
    }
  }

  internal::CheckFinite(t, state_dot, 2 * nq_, nq_);
}

}  // namespace dlm
