// SPDX-License-Identifier: BSD-3-Clause
// The sparse ManifoldProjection (manifold_projection.h) for models that declare their Jacobian
// pattern and a block-diagonal mass: J = [C; A] kept as its nonzero values, C W Cᵀ and J W Jᵀ
// formed by ProductPlan (W = M⁻¹ by blocks, or I) and factorised by an SpdSolver back end that
// analyses once, as in SparseMechanicalRhs. With nv = 0 one plan and one back end serve
// positions and velocities. Projections allocate nothing.
#include <cmath>
#include <cstring>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

#include "baselines/manifold_projection.h"
#include "dlm/error.h"
#include "dlm/internal/block_diagonal_mass.h"
#include "dlm/internal/finite_check.h"
#include "dlm/internal/product_plan.h"
#include "dlm/internal/spd_solver.h"

namespace dlm {
namespace {

class SparseProjection final : public ManifoldProjection {
 public:
  SparseProjection(const MechanicalSystem& system, ProjectionMetric metric,
                   const LinearSolverOptions& linear_solver);

  int ProjectPositions(double t, double* x, const double* y, const GaussNewtonStop& stop) override;
  void ProjectVelocities(double t, const double* x, double* y) override;
  const double* position_residual() const override { return P_.data(); }
  const double* velocity_residual() const override { return V_.data(); }
  std::string Description() const override {
    return std::string(solver_j_ ? solver_j_->name() : "none") + " (" + reason_ + ")";
  }

 private:
  // J's values (C rows and A rows), P, d and b at (t, x) as requested.
  void EvaluateModel(double t, ConstVectorRef x, bool with_P, bool with_J);
  void FactorizeMass(double t, ConstVectorRef x);
  // solver ← factor of plan's S (J's current values); throws Error(kSingularMatrix).
  void Factorize(ProductPlan& plan, SpdSolver& solver, const char* name, double t);
  // out (n) = −W Rᵀ z for the rows [0, rows) of J and z (rows values).
  void ApplyCorrection(const double* z, std::int64_t rows, double* out);
  // V_ = J y − [d; b].
  void VelocityResidual(const double* y);

  const MechanicalSystem& system_;
  const bool inverse_mass_;
  const int n_, m_, nv_, k_;
  std::vector<std::pair<std::int64_t, std::int64_t>> pattern_;
  std::vector<double> values_;  // J's values in pattern order
  BlockDiagonalMass mass_;
  std::vector<double> mass_blocks_;
  std::optional<ProductPlan> plan_c_, plan_j_;      // plan_j_ only for nv > 0
  std::unique_ptr<SpdSolver> solver_c_, solver_j_;  // solver_j_ is solver_c_'s twin for nv > 0
  SpdSolver* velocity_solver_ = nullptr;            // solver_j_ or solver_c_
  ProductPlan* velocity_plan_ = nullptr;
  std::string reason_;
  Vector P_, d_, b_, V_, correction_, x_J_;
  Matrix z_c_, z_j_;      // m×1 and k×1 right-hand sides
  bool J_valid_ = false;  // values_ and d_ are at (t_J_, x_J_)
  double t_J_ = 0.0;
  bool metric_from_positions_ = false;
  double t_metric_ = 0.0;
};

SparseProjection::SparseProjection(const MechanicalSystem& system, ProjectionMetric metric,
                                   const LinearSolverOptions& linear_solver)
    : system_(system),
      inverse_mass_(metric == ProjectionMetric::kInverseMass),
      n_(system.nq()),
      m_(system.nc()),
      nv_(system.nv()),
      k_(system.nc() + system.nv()),
      mass_(system.nq(), std::max(1, system.MassBlockSize())) {
  if (!system.HasSparseJacobian() || system.MassBlockSize() < 1 ||
      metric == ProjectionMetric::kErrorWeights) {
    throw Error(ReturnCode::kIllInput,
                "the sparse projection needs a model that declares its Jacobian pattern and a "
                "block-diagonal mass, and the metric inverse-mass or identity");
  }
  system.JacobianPattern(&pattern_);
  values_.assign(pattern_.size(), 0.0);
  const int b = system.MassBlockSize();
  mass_blocks_.assign(static_cast<size_t>(n_) * b, 0.0);
  P_ = Vector::Zero(m_);
  d_ = Vector::Zero(m_);
  b_ = Vector::Zero(nv_);
  V_ = Vector::Zero(k_);
  correction_ = Vector::Zero(n_);
  x_J_ = Vector::Zero(n_);
  z_c_ = Matrix::Zero(m_, 1);
  z_j_ = Matrix::Zero(k_, 1);
  LinearSolverOptions options = linear_solver;
  auto make = [&](std::optional<ProductPlan>& plan, std::int64_t rows,
                  std::unique_ptr<SpdSolver>& solver) {
    plan.emplace(k_, n_, pattern_, b, !inverse_mass_, rows);
    if (linear_solver.kind == LinearSolverKind::kAuto) {
      options.kind = SpdSolver::Choose(plan->S(), &reason_);
    } else {
      reason_ = "requested";
    }
    solver = SpdSolver::Create(options);
    solver->Analyze(plan->S());
  };
  if (m_ > 0) make(plan_c_, m_, solver_c_);
  if (nv_ > 0) {
    make(plan_j_, k_, solver_j_);
    velocity_plan_ = &*plan_j_;
    velocity_solver_ = solver_j_.get();
  } else if (m_ > 0) {
    velocity_plan_ = &*plan_c_;
    velocity_solver_ = solver_c_.get();
  }
  if (inverse_mass_ && system.HasConstantMass()) FactorizeMass(0.0, Vector::Zero(n_));
}

void SparseProjection::EvaluateModel(double t, ConstVectorRef x, bool with_P, bool with_J) {
  if (with_P && m_ > 0) system_.Constraint(t, x, P_);
  if (with_J) {
    system_.JacobianValues(t, x, values_.data());
    if (m_ > 0) system_.ConstraintTimeTerm(t, x, d_);
    if (nv_ > 0) system_.VelocityConstraintRhs(t, x, b_);
  }
  ++counters_.evaluations;
}

void SparseProjection::FactorizeMass(double t, ConstVectorRef x) {
  system_.MassBlocks(t, x, mass_blocks_.data());
  ++counters_.factorizations;
  if (mass_.Factorize(mass_blocks_.data())) return;
  std::ostringstream os;
  os << "projection at t = " << t << ": " << mass_.Diagnose();
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

void SparseProjection::Factorize(ProductPlan& plan, SpdSolver& solver, const char* name, double t) {
  plan.Evaluate(values_.data(), inverse_mass_ ? mass_.inverse_blocks() : nullptr);
  ++counters_.factorizations;
  if (solver.Factorize(plan.S())) return;
  std::ostringstream os;
  os << "projection at t = " << t << ": " << name << " refused by " << solver.name() << ": "
     << solver.Diagnose();
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

void SparseProjection::ApplyCorrection(const double* z, std::int64_t rows, double* out) {
  std::fill(out, out + n_, 0.0);
  for (size_t p = 0; p < pattern_.size(); ++p) {
    const auto [r, c] = pattern_[p];
    if (r < rows) out[c] -= values_[p] * z[r];
  }
  if (inverse_mass_) mass_.SolveInPlace(out);
}

void SparseProjection::VelocityResidual(const double* y) {
  V_.head(m_) = -d_;
  V_.tail(nv_) = -b_;
  for (size_t p = 0; p < pattern_.size(); ++p) {
    V_[pattern_[p].first] += values_[p] * y[pattern_[p].second];
  }
}

int SparseProjection::ProjectPositions(double t, double* x, const double* y,
                                       const GaussNewtonStop& stop) {
  (void)y;
  ++counters_.position_projections;
  J_valid_ = false;
  metric_from_positions_ = false;
  if (m_ == 0) return 0;
  const bool by_residual = stop.residual_tolerance > 0.0;
  const bool by_update = stop.update_weights != nullptr;
  Eigen::Map<Vector> xv(x, n_);
  int updates = 0;
  double update_norm = 0.0;
  bool converged = false;
  for (;;) {
    const bool refresh = by_residual || updates == 0 || update_norm > stop.chord_limit;
    EvaluateModel(t, xv, /*with_P=*/true, /*with_J=*/refresh);
    if (inverse_mass_ && !system_.HasConstantMass() && updates == 0) {
      FactorizeMass(t, xv);
      metric_from_positions_ = true;
      t_metric_ = t;
    }
    if (by_residual && P_.cwiseAbs().maxCoeff() <= stop.residual_tolerance) {
      converged = true;
      J_valid_ = true;
      t_J_ = t;
      x_J_ = xv;
      break;
    }
    if (updates == stop.max_iterations || !internal::AllFinite(P_.data(), m_)) break;
    if (refresh) Factorize(*plan_c_, *solver_c_, "C W Cᵀ", t);
    z_c_.col(0) = P_;
    solver_c_->Solve(z_c_);
    ApplyCorrection(z_c_.data(), m_, correction_.data());
    xv += correction_;
    ++updates;
    if (by_update) {
      double sum = 0.0;
      for (int i = 0; i < n_; ++i) {
        const double w = correction_[i] * stop.update_weights[i];
        sum += w * w;
      }
      update_norm = std::sqrt(sum / stop.update_count);
      if (!(update_norm > stop.update_tolerance)) {
        converged = true;
        break;
      }
    }
  }
  counters_.updates += updates;
  counters_.max_updates = std::max(counters_.max_updates, updates);
  if (!converged || !internal::AllFinite(x, n_)) {
    std::ostringstream os;
    os << "projection at t = " << t << ": Gauss–Newton on the position constraints did not "
       << "converge in " << updates << " iterations (|P| = " << P_.cwiseAbs().maxCoeff() << ")";
    J_valid_ = false;
    throw Error(ReturnCode::kRecoverable, os.str());
  }
  return updates;
}

void SparseProjection::ProjectVelocities(double t, const double* x, double* y) {
  ++counters_.velocity_projections;
  const Eigen::Map<const Vector> xv(x, n_);
  const bool reuse_J =
      J_valid_ && t == t_J_ && std::memcmp(x, x_J_.data(), sizeof(double) * n_) == 0;
  if (!reuse_J) EvaluateModel(t, xv, /*with_P=*/true, /*with_J=*/true);
  if (inverse_mass_ && !system_.HasConstantMass() && !(metric_from_positions_ && t == t_metric_)) {
    FactorizeMass(t, xv);
  }
  metric_from_positions_ = false;
  J_valid_ = false;
  if (k_ == 0) return;
  VelocityResidual(y);
  Factorize(*velocity_plan_, *velocity_solver_, nv_ == 0 ? "C W Cᵀ" : "J W Jᵀ", t);
  z_j_.col(0) = V_;
  velocity_solver_->Solve(z_j_);
  ApplyCorrection(z_j_.data(), k_, correction_.data());
  Eigen::Map<Vector>(y, n_) += correction_;
  VelocityResidual(y);
}

}  // namespace

std::unique_ptr<ManifoldProjection> MakeSparseProjection(const MechanicalSystem& system,
                                                         ProjectionMetric metric,
                                                         const LinearSolverOptions& linear_solver) {
  return std::make_unique<SparseProjection>(system, metric, linear_solver);
}

}  // namespace dlm
