// Sparse multipliers for structured mechanical systems.
#include "dlm/sparse_mechanical_rhs.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {
namespace {

bool IsMass(Weighting w) { return w == Weighting::kInverseMass; }

}  // namespace

SparseMechanicalRhs::SparseMechanicalRhs(const MechanicalSystem& system,
                                         const MultiplierOptions& options)
    : system_(system),
      options_(options),
      nq_(system.nq()),
      nc_(system.nc()),
      nv_(system.nv()),
      nk_(system.nc() + system.nv()),
      shared_(options.x_weight == options.y_weight && system.nv() == 0),
      mass_(system.nq(), std::max(1, system.MassBlockSize())) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(ReturnCode::kIllInput, why);
  if (!system.HasSparseJacobian() || system.MassBlockSize() < 1) {
    throw Error(ReturnCode::kIllInput,
                "the sparse back ends need a model that declares its Jacobian pattern and a "
                "block-diagonal mass (HasSparseJacobian, MassBlockSize); this one does not: "
                "use --linear-solver dense");
  }
  if (options.x_weight == Weighting::kUser || options.y_weight == Weighting::kUser) {
    throw Error(ReturnCode::kIllInput,
                "user-supplied weighting matrices are dense n×n; the sparse back ends take X, "
                "Y in {identity, inverse-mass}");
  }
  InitStepStart(nc_, nk_);
  system.JacobianPattern(&pattern_);
  J_.assign(pattern_.size(), 0.0);
  const int b = system.MassBlockSize();
  mass_blocks_.assign(static_cast<size_t>(nq_) * b, 0.0);
  if (nk_ > 0) {
    plan_y_.emplace(nk_, nq_, pattern_, b, !IsMass(options.y_weight), nk_);
    const LinearSolverKind kind = options.linear_solver.kind == LinearSolverKind::kAuto
                                      ? SpdSolver::Choose(plan_y_->S(), &solver_reason_)
                                      : options.linear_solver.kind;
    if (options.linear_solver.kind != LinearSolverKind::kAuto) solver_reason_ = "requested";
    SpdSolverOptions solver_options = options.linear_solver;
    solver_options.kind = kind;
    solver_y_ = SpdSolver::Create(solver_options);
    solver_y_->Analyze(plan_y_->S());
    if (!shared_ && nc_ > 0 && options.formulation == Formulation::kDiscrete) {
      plan_x_.emplace(nk_, nq_, pattern_, b, !IsMass(options.x_weight), nc_);
      solver_x_ = SpdSolver::Create(solver_options);
      solver_x_->Analyze(plan_x_->S());
    }
  }
  f_ = Vector::Zero(nq_);
  acc_ = Vector::Zero(nk_);
  d_ = Vector::Zero(nc_);
  b_ = Vector::Zero(nv_);
  P_ = Vector::Zero(nc_);
  V_ = Vector::Zero(nk_);
  rhs_ = Matrix::Zero(nk_, 2);
  work_n_ = Vector::Zero(nq_);
  lambda_ = Vector::Zero(nk_);
  mu_ = Vector::Zero(nc_);
  scratch_dot_ = Vector::Zero(2 * nq_);
  if (system_.HasConstantMass()) FactorizeMass(0.0, Vector::Zero(nq_), /*count=*/false);
}

const char* SparseMechanicalRhs::solver_name() const {
  return solver_y_ ? solver_y_->name() : "none";
}

const SpdSolverStats& SparseMechanicalRhs::solver_stats() const {
  static const SpdSolverStats kNone;
  return solver_y_ ? solver_y_->stats() : kNone;
}

void SparseMechanicalRhs::FactorizeMass(double t, ConstVectorRef x, bool count) {
  system_.MassBlocks(t, x, mass_blocks_.data());
  if (count) ++mutable_counters().factorizations;
  if (mass_.Factorize(mass_blocks_.data())) return;
  std::ostringstream os;
  os << "at t = " << t << ": " << mass_.Diagnose();
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

void SparseMechanicalRhs::Factorize(SpdSolver& solver, const SparseMatrix& S, const char* name,
                                    double t, bool count) {
  if (count) ++mutable_counters().factorizations;
  if (solver.Factorize(S)) return;
  std::ostringstream os;
  os << "at t = " << t << ": " << name << " (" << S.rows() << "×" << S.rows() << ", "
     << solver.name() << "): " << solver.Diagnose()
     << ". Check for redundant constraints, a degenerate configuration or a start value far "
        "from the constraint manifold";
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

void SparseMechanicalRhs::MultiplyJ(const double* v, double* out, std::int64_t rows) const {
  std::fill(out, out + rows, 0.0);
  for (size_t e = 0; e < pattern_.size(); ++e) {
    const auto [r, c] = pattern_[e];
    if (r < rows) out[r] += J_[e] * v[c];
  }
}

void SparseMechanicalRhs::MultiplyJt(const double* u, double* out, std::int64_t rows) const {
  std::fill(out, out + nq_, 0.0);
  for (size_t e = 0; e < pattern_.size(); ++e) {
    const auto [r, c] = pattern_[e];
    if (r < rows) out[c] += J_[e] * u[r];
  }
}

void SparseMechanicalRhs::Violations(double t, const double* state, VectorRef P, VectorRef V) {
  Eigen::Map<const Vector> x(state, nq_);
  if (nk_ == 0) return;
  if (nc_ > 0) system_.Constraint(t, x, P);
  system_.JacobianValues(t, x, J_.data());
  MultiplyJ(state + nq_, V.data(), nk_);
  if (nc_ > 0) {
    system_.ConstraintTimeTerm(t, x, d_);
    V.head(nc_) -= d_;
  }
  if (nv_ > 0) {
    system_.VelocityConstraintRhs(t, x, b_);
    V.tail(nv_) -= b_;
  }
}

void SparseMechanicalRhs::EvaluateForOutput(double t, const double* state) {
  Compute(t, state, scratch_dot_.data(), /*count=*/false);
}

void SparseMechanicalRhs::Compute(double t, const double* state, double* state_dot, bool count) {
  Eigen::Map<const Vector> x(state, nq_), y(state + nq_, nq_);
  Eigen::Map<Vector> x_dot(state_dot, nq_), y_dot(state_dot + nq_, nq_);
  if (!system_.HasConstantMass()) FactorizeMass(t, x, count);
  system_.Forces(t, x, y, f_);
  mass_.SolveInPlace(f_.data());  // f_ = M⁻¹ (B + F)
  x_dot = y;
  y_dot = f_;
  if (nk_ > 0) {
    system_.JacobianValues(t, x, J_.data());
    if (nc_ > 0) system_.AccelerationTerm(t, x, y, acc_.head(nc_));
    if (nv_ > 0) system_.VelocityAccelerationTerm(t, x, y, acc_.tail(nv_));
    plan_y_->Evaluate(J_.data(), mass_.inverse_blocks());
    Factorize(*solver_y_, plan_y_->S(), "J Y Jᵀ", t, count);

    auto rhs_mu = rhs_.col(0);
    auto rhs_lambda = rhs_.col(1);
    MultiplyJ(f_.data(), rhs_lambda.data(), nk_);
    rhs_lambda += acc_;
    rhs_mu.setZero();
    const bool discrete = options_.formulation == Formulation::kDiscrete;
    if (discrete) {
      rhs_lambda += inverse_step() * step_start().V;
      if (nc_ > 0) {
        system_.ConstraintTimeTerm(t, x, d_);
        MultiplyJ(state + nq_, rhs_mu.data(), nc_);
        rhs_mu.head(nc_) += inverse_step() * step_start().P - d_;
      }
    } else if (options_.formulation == Formulation::kBaumgarte) {
      Violations(t, state, P_, V_);
      rhs_lambda += (2.0 * options_.alpha) * V_;
      rhs_lambda.head(nc_) += (options_.beta * options_.beta) * P_;
    }
    if (discrete && nc_ > 0 && shared_) {
      solver_y_->Solve(rhs_);  // one factorisation, one two-column solve
    } else {
      solver_y_->Solve(rhs_.rightCols(1));
      if (discrete && nc_ > 0) {
        plan_x_->Evaluate(J_.data(), mass_.inverse_blocks());
        Factorize(*solver_x_, plan_x_->S(), "C X Cᵀ", t, count);
        solver_x_->Solve(rhs_.topLeftCorner(nc_, 1));
      }
    }
    lambda_ = -rhs_lambda;
    mu_ = -rhs_mu.head(nc_);
    // ẏ += Y Jᵀ λ
    MultiplyJt(lambda_.data(), work_n_.data(), nk_);
    if (IsMass(options_.y_weight)) mass_.SolveInPlace(work_n_.data());
    y_dot += work_n_;
    if (discrete && nc_ > 0) {  // ẋ += X Cᵀ μ
      MultiplyJt(mu_.data(), work_n_.data(), nc_);
      if (IsMass(options_.x_weight)) mass_.SolveInPlace(work_n_.data());
      x_dot += work_n_;
    }
  }
  for (int i = 0; i < 2 * nq_; ++i) {
    if (!std::isfinite(state_dot[i])) {
      std::ostringstream os;
      os << "at t = " << t << ": the right-hand side component " << i << " is " << state_dot[i]
         << "; the model produced a non-finite value";
      throw Error(ReturnCode::kNonFinite, os.str());
    }
  }
}

}  // namespace dlm
