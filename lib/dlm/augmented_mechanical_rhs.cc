// SPDX-License-Identifier: BSD-3-Clause
// The multipliers through the augmented system [M Jᵀ; J 0] (KLU), for sparse non-diagonal masses.
#include "dlm/internal/augmented_mechanical_rhs.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <tuple>
#include <type_traits>

#include "dlm/error.h"
#include "dlm/internal/finite_check.h"

namespace dlm {

static_assert(std::is_same<SuiteSparse_long, std::int64_t>::value,
              "K's indices must be SuiteSparse_long for klu_l_*");

// Longer than ~80 lines: the checks of the model, then the one-time assembly of K = [M Jᵀ; J 0]
// in compressed columns (merging M's and J's patterns, recording where each J entry lands
// twice) and its symbolic analysis; the steps share the sorted entry list, kept in one place.
AugmentedMechanicalRhs::AugmentedMechanicalRhs(const MechanicalSystem& system,
                                               const MultiplierOptions& options)
    : MechanicalWorkspace(system), system_(system), options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  if (!system.HasSparseJacobian() || !system.HasSparseMass() || !system.HasConstantMass()) {
    throw Error(ReturnCode::kIllInput,
                "the augmented sparse path needs a model that declares its Jacobian pattern and "
                "a constant sparse mass (HasSparseJacobian, HasSparseMass, HasConstantMass)");
  }
  if (system.nv() > 0 || options.x_weight != Weighting::kInverseMass ||
      options.y_weight != Weighting::kInverseMass) {
    throw Error(ReturnCode::kIllInput,
                "the augmented system [M Jᵀ; J 0] serves holonomic constraints with X = Y = M⁻¹ "
                "(inverse-mass) only; use --linear-solver dense for velocity-level constraints "
                "or other weights");
  }
  InitStepStart(nc_, nc_);
  const std::int64_t n = nq_, size = nq_ + nc_;
  system.MassPattern(&pattern_M_);
  const auto& pattern_M = pattern_M_;
  M_values_.assign(pattern_M.size(), 0.0);
  system.MassValues(0.0, Vector::Zero(nq_), M_values_.data());
  const auto& M_values = M_values_;
  free_dot_ = Vector::Zero(2 * nq_);
  system.JacobianPattern(&pattern_J_);
  J_.assign(pattern_J_.size(), 0.0);
  // Entries (column, row, source): source ≥ 0 is M's value index, −1 − e is J's entry e.
  std::vector<std::tuple<std::int64_t, std::int64_t, std::int64_t>> entries;
  for (std::size_t e = 0; e < pattern_M.size(); ++e) {
    const auto [r, c] = pattern_M[e];
    if (r < 0 || r >= n || c < 0 || c >= n) {
      throw Error(ReturnCode::kIllInput, "mass pattern entry outside the n×n matrix M");
    }
    entries.emplace_back(c, r, static_cast<std::int64_t>(e));
  }
  for (std::size_t e = 0; e < pattern_J_.size(); ++e) {
    const auto [r, c] = pattern_J_[e];
    if (r < 0 || r >= nc_ || c < 0 || c >= n) {
      throw Error(ReturnCode::kIllInput, "Jacobian pattern entry outside the m×n matrix C");
    }
    const std::int64_t source = -1 - static_cast<std::int64_t>(e);
    entries.emplace_back(c, n + r, source);  // J, lower left
    entries.emplace_back(n + r, c, source);  // Jᵀ, upper right
  }
  std::sort(entries.begin(), entries.end());
  Kp_.assign(size + 1, 0);
  Ki_.resize(entries.size());
  Kx_.assign(entries.size(), 0.0);
  J_in_K_.assign(2 * pattern_J_.size(), -1);
  std::vector<int> seen(pattern_J_.size(), 0);
  for (std::size_t p = 0; p < entries.size(); ++p) {
    const auto [c, r, source] = entries[p];
    if (p > 0 && std::get<0>(entries[p - 1]) == c && std::get<1>(entries[p - 1]) == r) {
      throw Error(ReturnCode::kIllInput, "the mass or Jacobian pattern repeats an entry");
    }
    ++Kp_[c + 1];
    Ki_[p] = r;
    if (source >= 0) {
      Kx_[p] = M_values[source];
    } else {
      const std::int64_t e = -1 - source;
      J_in_K_[2 * e + seen[e]++] = static_cast<std::int64_t>(p);
    }
  }
  std::partial_sum(Kp_.begin(), Kp_.end(), Kp_.begin());
  klu_l_defaults(&common_);
  common_.halt_if_singular = 0;  // a singular K is diagnosed here
  symbolic_ = klu_l_analyze(size, Kp_.data(), Ki_.data(), &common_);
  if (symbolic_ == nullptr) {
    throw Error(ReturnCode::kInternal, "klu_l_analyze failed on [M Jᵀ; J 0] with status " +
                                           std::to_string(common_.status));
  }
  Jy_ = Vector::Zero(nc_);
  rhs_ = Matrix::Zero(size, 2);
}

AugmentedMechanicalRhs::~AugmentedMechanicalRhs() {
  if (numeric_ != nullptr) klu_l_free_numeric(&numeric_, &common_);
  if (symbolic_ != nullptr) klu_l_free_symbolic(&symbolic_, &common_);
}

bool AugmentedMechanicalRhs::FactorizeAugmented(bool count) {
  for (std::size_t e = 0; e < J_.size(); ++e) {
    Kx_[J_in_K_[2 * e]] = J_[e];
    Kx_[J_in_K_[2 * e + 1]] = J_[e];
  }
  if (count) ++mutable_counters().factorizations;
  bool ok = numeric_ != nullptr &&
            klu_l_refactor(Kp_.data(), Ki_.data(), Kx_.data(), symbolic_, numeric_, &common_) &&
            klu_l_rcond(symbolic_, numeric_, &common_) &&
            common_.rcond >= options_.linear_solver.klu_rcond_threshold;
  if (!ok) {  // the first evaluation, or the kept pivot sequence went bad: pivot afresh
    if (numeric_ != nullptr) klu_l_free_numeric(&numeric_, &common_);
    numeric_ = klu_l_factor(Kp_.data(), Ki_.data(), Kx_.data(), symbolic_, &common_);
    ok = numeric_ != nullptr && common_.status == KLU_OK &&
         klu_l_rcond(symbolic_, numeric_, &common_) != 0;
  }
  return ok && common_.rcond > options_.linear_solver.relative_pivot;
}

void AugmentedMechanicalRhs::ConstraintRightHandSides(double t, const double* state, bool with_mu,
                                                      VectorRef h_lambda, VectorRef h_mu) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  const double inv_h = inverse_step();
  h_lambda = acc_;
  if (options_.formulation == Formulation::kDiscrete) h_lambda += inv_h * compensation_V();
  if (options_.formulation == Formulation::kBaumgarte) {
    Violations(t, state, P_, V_);
    h_lambda += (2.0 * options_.alpha) * V_ + (options_.beta * options_.beta) * P_;
  }
  h_lambda = -h_lambda;
  if (!with_mu) return;
  Jy_.setZero();
  for (std::size_t e = 0; e < J_.size(); ++e) {
    Jy_[pattern_J_[e].first] += J_[e] * y[pattern_J_[e].second];
  }
  system_.ConstraintTimeTerm(t, x, d_);
  h_mu = -(Jy_ - d_ + inv_h * compensation_P());
}

void AugmentedMechanicalRhs::Violations(double t, const double* state, VectorRef P, VectorRef V) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  if (nc_ == 0) return;
  system_.Constraint(t, x, P);
  system_.JacobianValues(t, x, J_.data());
  V.setZero();
  for (std::size_t e = 0; e < J_.size(); ++e) {
    V[pattern_J_[e].first] += J_[e] * y[pattern_J_[e].second];
  }
  system_.ConstraintTimeTerm(t, x, d_);
  V -= d_;
}

void AugmentedMechanicalRhs::EvaluateForOutput(double t, const double* state) {
  Compute(t, state, scratch_dot_.data(), /*count=*/false);
}

void AugmentedMechanicalRhs::AccelerationTerms(double t, const double* state, VectorRef acc) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  if (nc_ > 0) system_.AccelerationTerm(t, x, y, acc.head(nc_));
  if (nv_ > 0) system_.VelocityAccelerationTerm(t, x, y, acc.tail(nv_));
}

void AugmentedMechanicalRhs::LoadForces(double t, const double* state) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  if (!has_free_motion()) {
    system_.Forces(t, x, y, f_);
    return;
  }
  // The program's free motion gives (ẋ, M⁻¹ (B + F)); the augmented system wants B + F = M a.
  EvaluateFreeMotion(t, state, free_dot_.data());
  f_.setZero();
  for (std::size_t e = 0; e < pattern_M_.size(); ++e) {
    f_[pattern_M_[e].first] += M_values_[e] * free_dot_[nq_ + pattern_M_[e].second];
  }
}

void AugmentedMechanicalRhs::Compute(double t, const double* state, double* state_dot, bool count) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  Eigen::Map<Vector> x_dot(state_dot, nq_), y_dot(state_dot + nq_, nq_);
  const bool with_mu = options_.formulation == Formulation::kDiscrete && nc_ > 0;
  LoadForces(t, state);
  system_.JacobianValues(t, x, J_.data());
  system_.AccelerationTerm(t, x, y, acc_);
  if (!FactorizeAugmented(count)) {
    ComputeDense(t, state, state_dot, count);
    return;
  }
  rhs_.col(1).head(nq_) = f_;
  rhs_.col(0).head(nq_).setZero();
  ConstraintRightHandSides(t, state, with_mu, rhs_.col(1).tail(nc_), rhs_.col(0).tail(nc_));
  const int columns = with_mu ? 2 : 1;
  double* first = with_mu ? rhs_.col(0).data() : rhs_.col(1).data();
  klu_l_solve(symbolic_, numeric_, rhs_.rows(), columns, first, &common_);
  y_dot = rhs_.col(1).head(nq_);
  lambda_ = -rhs_.col(1).tail(nc_);
  if (has_free_motion()) {
    x_dot = free_dot_.head(nq_);
  } else {
    x_dot = y;
  }
  if (with_mu) {
    x_dot += rhs_.col(0).head(nq_);
    mu_ = -rhs_.col(0).tail(nc_);
  } else {
    mu_.setZero();
  }
  internal::CheckFinite(t, state_dot, 2 * nq_, nq_);
}

void AugmentedMechanicalRhs::ComputeDense(double t, const double* state, double* state_dot,
                                          bool count) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  Eigen::Map<Vector> x_dot(state_dot, nq_), y_dot(state_dot + nq_, nq_);
  if (M_dense_.rows() != nq_) {  // the first rank loss: dense M (constant) and its factor
    M_dense_ = Matrix::Zero(nq_, nq_);
    std::vector<std::pair<std::int64_t, std::int64_t>> pattern_M;
    system_.MassPattern(&pattern_M);
    std::vector<double> values(pattern_M.size());
    system_.MassValues(t, x, values.data());
    for (std::size_t e = 0; e < values.size(); ++e) {
      M_dense_(pattern_M[e].first, pattern_M[e].second) = values[e];
    }
    chol_M_.Resize(nq_);
    if (!chol_M_.Factorize(M_dense_)) {
      throw Error(ReturnCode::kSingularMatrix,
                  DenseCholesky::Diagnose(M_dense_, "the mass matrix M"));
    }
    J_dense_ = Matrix::Zero(nc_, nq_);
    W_ = Matrix::Zero(nq_, nc_);
    S_ = Matrix::Zero(nc_, nc_);
  }
  for (std::size_t e = 0; e < J_.size(); ++e) {
    J_dense_(pattern_J_[e].first, pattern_J_[e].second) = J_[e];
  }
  W_ = J_dense_.transpose();
  chol_M_.SolveInPlace(W_);  // M⁻¹ Jᵀ
  S_.noalias() = J_dense_ * W_;
  const double relative_pivot = options_.linear_solver.relative_pivot;
  if (options_.rank_deficient != RankDeficient::kLeastSquares) {
    std::ostringstream os;
    os << "at t = " << t << ": the augmented system [M Jᵀ; J 0] (" << nq_ + nc_ << "×" << nq_ + nc_
       << ", klu) is singular: " << DenseCholesky::Diagnose(S_, "J M⁻¹ Jᵀ", relative_pivot)
       << ". Check for redundant constraints, a degenerate configuration or a start value far "
          "from the constraint manifold"
       << kRankDeficientHint;
    throw Error(ReturnCode::kSingularMatrix, os.str());
  }
  if (least_squares_.size() != nc_) least_squares_.Resize(nc_);
  const int rank = least_squares_.Factorize(S_, relative_pivot);
  if (count) RecordRankDeficiency(t, rank);
  chol_M_.SolveInPlace(f_);  // M⁻¹ (B + F)
  ConstraintRightHandSides(t, state, options_.formulation == Formulation::kDiscrete,
                           rhs_.col(1).head(nc_), rhs_.col(0).head(nc_));
  // b = J M⁻¹ f − h for λ, −h for μ; z = S⁺ b; λ = −z.
  // The sizes of the terms of b (see LeastSquaresSolver): ‖J‖ ‖M⁻¹f‖ + ‖h‖, ‖J‖ ‖y‖ + ‖h‖.
  const double j_norm = J_dense_.norm();
  const double lambda_scale = j_norm * f_.norm() + rhs_.col(1).head(nc_).norm();
  const double mu_scale = j_norm * y.norm() + d_.norm() + inverse_step() * compensation_P().norm();
  lambda_.noalias() = J_dense_ * f_;
  lambda_ -= rhs_.col(1).head(nc_);
  SolveMinimumNorm(least_squares_, lambda_, &lambda_scale, options_.inconsistency_tolerance,
                   "J M⁻¹ Jᵀ", "the multiplier lambda", t);
  lambda_ = -lambda_;
  y_dot = f_;
  y_dot.noalias() += W_ * lambda_;
  if (has_free_motion()) {
    x_dot = free_dot_.head(nq_);
  } else {
    x_dot = y;
  }
  mu_.setZero();
  if (options_.formulation == Formulation::kDiscrete && nc_ > 0) {
    mu_ = -rhs_.col(0).head(nc_);
    SolveMinimumNorm(least_squares_, mu_, &mu_scale, options_.inconsistency_tolerance, "J M⁻¹ Jᵀ",
                     "the multiplier mu", t);
    mu_ = -mu_;
    x_dot.noalias() += W_ * mu_;
  }
}

}  // namespace dlm
