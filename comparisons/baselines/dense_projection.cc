// SPDX-License-Identifier: BSD-3-Clause
// The dense ManifoldProjection (manifold_projection.h): one Evaluate pass per iterate, the
// factorisations and solves of the multipliers' DenseMultiplierKernel (compile-time sizes for the
// small models it instantiates), with μ's solve as the Gauss–Newton update and λ's as the
// velocity correction:
//
//   kernel.Solve(ρ_μ = P, x_dot = Δx = 0)  →  Δx = −W Cᵀ (C W Cᵀ)⁻¹ P
//   kernel.Solve(ρ_λ = V, y_dot = y)       →  y ← y − W Jᵀ (J W Jᵀ)⁻¹ V
//
// With nv = 0 and one W for positions and velocities, C W Cᵀ = J W Jᵀ: one factorisation per
// iterate serves both (the kernel's shared mode).
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "baselines/manifold_projection.h"
#include "dlm/error.h"
#include "dlm/formulation.h"
#include "dlm/internal/dense_cholesky.h"
#include "dlm/internal/dense_multiplier_kernel.h"
#include "dlm/internal/finite_check.h"

namespace dlm {
namespace {

Weighting WeightingOf(ProjectionMetric metric) {
  switch (metric) {
    case ProjectionMetric::kIdentity:
      return Weighting::kIdentity;
    case ProjectionMetric::kErrorWeights:
      return Weighting::kUser;
    case ProjectionMetric::kInverseMass:
      break;
  }
  return Weighting::kInverseMass;
}

// At sizes (N, K) known at compile time (then m = K: no velocity-level rows) or Eigen::Dynamic,
// the sizes of the kernel's instantiations, so that the products and norms of the small models
// unroll as the kernel's do.
template <int N, int K>
class DenseProjection final : public ManifoldProjection {
  using MatKN = Eigen::Matrix<double, K, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  using VecK = Eigen::Matrix<double, K, 1>;

 public:
  DenseProjection(const MechanicalSystem& system, ProjectionMetric metric)
      : system_(system),
        metric_(metric),
        weighting_(WeightingOf(metric)),
        n_(system.nq()),
        m_(system.nc()),
        nv_(system.nv()),
        k_(system.nc() + system.nv()),
        shared_(system.nv() == 0 && metric != ProjectionMetric::kErrorWeights),
        mass_varies_(metric == ProjectionMetric::kInverseMass && !system.HasConstantMass()),
        kernel_(MakeDenseMultiplierKernel(n_, k_, m_, shared_)) {
    M_ = Matrix::Zero(n_, n_);
    J_ = MatKN::Zero(k_, n_);
    J_pert_ = MatKN::Zero(k_, n_);
    P_ = VecK::Zero(m_);
    d_ = VecK::Zero(m_);
    d_pert_ = VecK::Zero(m_);
    b_ = Vector::Zero(nv_);
    b_pert_ = Vector::Zero(nv_);
    V_ = VecK::Zero(k_);
    V_pert_ = VecK::Zero(k_);
    rho_ = VecK::Zero(k_);
    dx_ = VecN::Zero(n_);
    x_J_ = VecN::Zero(n_);
    x_pert_ = VecN::Zero(n_);
    if (metric == ProjectionMetric::kErrorWeights) {
      W_x_ = Matrix::Identity(n_, n_);
      W_y_ = Matrix::Identity(n_, n_);
    }
    if (metric == ProjectionMetric::kInverseMass && system.HasConstantMass()) {
      system_.Mass(0.0, Vector::Zero(n_), M_);
      FactorizeMass(0.0);
    }
  }

  int ProjectPositions(double t, double* x, const double* y, const GaussNewtonStop& stop) override;
  void ProjectVelocities(double t, const double* x, double* y) override;
  void ProjectError(double t, const double* x, const double* y, double* e_x, double* e_y) override;
  void SetErrorWeights(const double* ewt) override;
  const double* position_residual() const override { return P_.data(); }
  const double* velocity_residual() const override { return V_.data(); }
  std::string Description() const override {
    return kernel_->fixed_size() ? "dense (compile-time sizes)" : "dense";
  }

 private:
  // One Evaluate pass at (t, x, y) writing P (with_P), C and d (with_C), M (with_M) into J_, d_
  // (into_pert: J_pert_, d_pert_); with with_C and nv > 0 also A and b (b_ or b_pert_).
  void EvaluateModel(double t, const double* x, const double* y, bool with_P, bool with_C,
                     bool with_M, bool into_pert = false);
  // A (the last nv rows of J) and b at (t, x); nothing for holonomic models (the compile-time
  // sizes have none).
  void EvaluateVelocityRows(double t, const double* x, MatKN& J, Vector& b) const {
    if constexpr (K == Eigen::Dynamic) {
      if (nv_ == 0) return;
      const Eigen::Map<const Vector> xv(x, n_);
      system_.VelocityConstraintMatrix(t, xv, J.bottomRows(nv_));
      system_.VelocityConstraintRhs(t, xv, b);
    }
  }
  void FactorizeMass(double t);
  // The factor of C W Cᵀ from the C rows of J_ (in shared mode the kernel's J W Jᵀ).
  void FactorizePositions(double t);
  // The factor of J W Jᵀ from J_.
  void FactorizeVelocities(double t);
  // V = J y − [d; b] for J_ (or the perturbed J_pert_).
  void VelocityResidual(const MatKN& J, const VecK& d, const Vector& b, const double* y,
                        VecK& V) const {
    V.noalias() = J * Eigen::Map<const VecN>(y, n_);
    if constexpr (K != Eigen::Dynamic) {
      V -= d;
    } else {
      V.head(m_) -= d;
      V.tail(nv_) -= b;
    }
  }
  [[noreturn]] DLM_COLD void Refused(const Eigen::Ref<const Matrix>& S, const char* name,
                                     double t) const;
  // Throws Error(kRecoverable): Gauss–Newton did not meet `stop` in `updates` updates.
  [[noreturn]] DLM_COLD void NotConverged(double t, const GaussNewtonStop& stop, int updates,
                                          double update_norm);

  const MechanicalSystem& system_;
  const ProjectionMetric metric_;
  const Weighting weighting_;
  const int n_, m_, nv_, k_;
  const bool shared_;       // one factor serves C W Cᵀ and J W Jᵀ (nv = 0, one W)
  const bool mass_varies_;  // W = M⁻¹(x, t) is factorised per projection
  std::unique_ptr<DenseMultiplierKernel> kernel_;

  Matrix M_;             // n×n
  MatKN J_;              // k×n, [C; A] at x_J_ (C rows, with d_) or at the last iterate
  MatKN J_pert_;         // k×n, at the perturbed positions of the error projection
  Matrix W_x_, W_y_;     // n×n diag(1/ewt²) of the positions and velocities (kErrorWeights)
  VecK P_, d_, d_pert_;  // m
  Vector b_, b_pert_;    // nv
  VecK V_, V_pert_, rho_;
  VecN dx_, x_J_, x_pert_;
  bool J_valid_ = false;  // J_'s C rows and d_ are at (t_J_, x_J_)
  double t_J_ = 0.0;
  bool metric_from_positions_ = false;  // M was factorised by ProjectPositions at t_metric_
  double t_metric_ = 0.0;
};

template <int N, int K>
void DenseProjection<N, K>::EvaluateModel(double t, const double* x, const double* y, bool with_P,
                                          bool with_C, bool with_M, bool into_pert) {
  const Eigen::Map<const Vector> xv(x, n_), yv(y, n_);
  MatKN& J = into_pert ? J_pert_ : J_;
  EvaluationOutputs out;
  if (with_P && m_ > 0) out.P = P_.data();
  if (with_C && m_ > 0) {
    out.C = J.data();
    out.ld_C = k_;
    out.d = into_pert ? d_pert_.data() : d_.data();
  }
  if (with_M) out.M = M_.data();
  system_.Evaluate(t, xv, yv, out);
  if (with_C) EvaluateVelocityRows(t, x, J, into_pert ? b_pert_ : b_);
  ++counters_.evaluations;
}

template <int N, int K>
void DenseProjection<N, K>::Refused(const Eigen::Ref<const Matrix>& S, const char* name,
                                    double t) const {
  std::ostringstream os;
  os << "projection at t = " << t << ": " << DenseCholesky::Diagnose(S, name);
  throw Error(ReturnCode::kSingularMatrix, os.str());
}

template <int N, int K>
void DenseProjection<N, K>::NotConverged(double t, const GaussNewtonStop& stop, int updates,
                                         double update_norm) {
  J_valid_ = false;
  std::ostringstream os;
  os << "projection at t = " << t << ": Gauss–Newton on the position constraints did not "
     << "converge in " << updates << " iterations (";
  if (stop.update_weights != nullptr) {
    os << "last update " << update_norm << " in the WRMS norm, tolerance " << stop.update_tolerance;
  } else {
    os << "|P| = " << P_.cwiseAbs().maxCoeff() << ", tolerance " << stop.residual_tolerance;
  }
  os << ")";
  throw Error(ReturnCode::kRecoverable, os.str());
}

template <int N, int K>
void DenseProjection<N, K>::FactorizeMass(double t) {
  ++counters_.factorizations;
  if (!kernel_->FactorizeMass(M_.data())) Refused(M_, "the mass matrix M", t);
}

template <int N, int K>
void DenseProjection<N, K>::FactorizePositions(double t) {
  ++counters_.factorizations;
  if (shared_) {
    if (!kernel_->FactorizeVelocitySystem(J_.data(), weighting_, nullptr)) {
      Refused(kernel_->VelocitySystem(), "C W Cᵀ", t);
    }
  } else if (!kernel_->FactorizePositionSystem(J_.data(), weighting_, W_x_.data())) {
    Refused(kernel_->PositionSystem(), "C W Cᵀ", t);
  }
}

template <int N, int K>
void DenseProjection<N, K>::FactorizeVelocities(double t) {
  ++counters_.factorizations;
  if (!kernel_->FactorizeVelocitySystem(J_.data(), weighting_, W_y_.data())) {
    Refused(kernel_->VelocitySystem(), nv_ == 0 ? "C W Cᵀ" : "[C; A] W [C; A]ᵀ", t);
  }
}

template <int N, int K>
void DenseProjection<N, K>::SetErrorWeights(const double* ewt) {
  if (metric_ != ProjectionMetric::kErrorWeights) return;
  for (int i = 0; i < n_; ++i) {
    W_x_(i, i) = 1.0 / (ewt[i] * ewt[i]);
    W_y_(i, i) = 1.0 / (ewt[n_ + i] * ewt[n_ + i]);
  }
}

template <int N, int K>
int DenseProjection<N, K>::ProjectPositions(double t, double* x, const double* y,
                                            const GaussNewtonStop& stop) {
  ++counters_.position_projections;
  J_valid_ = false;
  metric_from_positions_ = false;
  if (m_ == 0) return 0;
  const bool by_residual = stop.residual_tolerance > 0.0;
  const bool by_update = stop.update_weights != nullptr;
  Eigen::Map<VecN> xv(x, n_);
  int updates = 0;
  double update_norm = 0.0;
  bool converged = false;
  for (;;) {
    // C (and the factor) afresh for the residual test, else as a chord while updates are small.
    const bool refresh = by_residual || updates == 0 || update_norm > stop.chord_limit;
    const bool with_M = mass_varies_ && updates == 0;
    EvaluateModel(t, x, y, /*with_P=*/true, /*with_C=*/refresh, with_M);
    if (with_M) {
      FactorizeMass(t);
      metric_from_positions_ = true;
      t_metric_ = t;
    }
    if (by_residual && P_.cwiseAbs().maxCoeff() <= stop.residual_tolerance) {
      converged = true;  // J_ and d_ are at x: ProjectVelocities reuses them
      J_valid_ = true;
      t_J_ = t;
      x_J_ = xv;
      break;
    }
    if (updates == stop.max_iterations || !P_.allFinite()) break;
    if (refresh) FactorizePositions(t);
    if constexpr (K != Eigen::Dynamic) {
      rho_ = P_;  // m = k
    } else {
      rho_.head(m_) = P_;
    }
    dx_.setZero();
    kernel_->Solve(rho_.data(), nullptr, dx_.data(), nullptr);
    xv += dx_;
    ++updates;
    if (by_update) {
      const Eigen::Map<const VecN> w(stop.update_weights, n_);
      update_norm = std::sqrt(dx_.cwiseProduct(w).squaredNorm() / stop.update_count);
      if (!(update_norm > stop.update_tolerance)) {  // also stops on NaN (caught below)
        converged = true;
        break;
      }
    }
  }
  counters_.updates += updates;
  counters_.max_updates = std::max(counters_.max_updates, updates);
  if (!converged || !xv.allFinite()) NotConverged(t, stop, updates, update_norm);
  return updates;
}

template <int N, int K>
void DenseProjection<N, K>::ProjectVelocities(double t, const double* x, double* y) {
  ++counters_.velocity_projections;
  const bool reuse_J =
      J_valid_ && t == t_J_ && std::memcmp(x, x_J_.data(), sizeof(double) * n_) == 0;
  const bool with_M = mass_varies_ && !(metric_from_positions_ && t == t_metric_);
  // P at x in the same pass (the residual test left it there when J is reused).
  if (!reuse_J || with_M) EvaluateModel(t, x, y, /*with_P=*/!reuse_J, /*with_C=*/!reuse_J, with_M);
  if (reuse_J) EvaluateVelocityRows(t, x, J_, b_);
  if (with_M) FactorizeMass(t);
  metric_from_positions_ = false;
  J_valid_ = false;
  if (k_ == 0) return;
  VelocityResidual(J_, d_, b_, y, V_);
  FactorizeVelocities(t);
  rho_ = V_;
  kernel_->Solve(nullptr, rho_.data(), nullptr, y);
  VelocityResidual(J_, d_, b_, y, V_);  // V at (x, y⁺), round-off
}

template <int N, int K>
void DenseProjection<N, K>::ProjectError(double t, const double* x, const double* y,
                                         double* e_x_data, double* e_y_data) {
  if (k_ == 0) return;
  Eigen::Map<VecN> e_x(e_x_data, n_), e_y(e_y_data, n_);
  if (m_ > 0) {
    // e_x ← e_x − W Cᵀ (C W Cᵀ)⁻¹ C e_x with C at x (J_ holds it after ProjectVelocities); in
    // shared mode the factor of J W Jᵀ there is that of C W Cᵀ.
    if (!shared_) FactorizePositions(t);
    if constexpr (K != Eigen::Dynamic) {
      rho_.noalias() = J_ * e_x;
    } else {
      rho_.head(m_).noalias() = J_.topRows(m_) * e_x;
    }
    kernel_->Solve(rho_.data(), nullptr, e_x_data, nullptr);
  }
  // e_y ← e_y − W Jᵀ (J W Jᵀ)⁻¹ (J e_y + V_x e_x), V_x e_x by a forward difference with a
  // relative perturbation of √u in x (one more evaluation of C, d, A, b).
  rho_.noalias() = J_ * e_y;
  const double ex_norm = m_ > 0 ? e_x.cwiseAbs().maxCoeff() : 0.0;
  if (ex_norm > 0.0) {
    const Eigen::Map<const VecN> xv(x, n_);
    const double sigma = std::sqrt(std::numeric_limits<double>::epsilon()) *
                         std::max(1.0, xv.cwiseAbs().maxCoeff()) / ex_norm;
    x_pert_ = xv + sigma * e_x;
    EvaluateModel(t, x_pert_.data(), y, /*with_P=*/false, /*with_C=*/true, /*with_M=*/false,
                  /*into_pert=*/true);
    VelocityResidual(J_pert_, d_pert_, b_pert_, y, V_pert_);
    rho_ += (V_pert_ - V_) / sigma;
  }
  kernel_->Solve(nullptr, rho_.data(), nullptr, e_y_data);
}

}  // namespace

std::unique_ptr<ManifoldProjection> MakeDenseProjection(const MechanicalSystem& system,
                                                        ProjectionMetric metric) {
  const int n = system.nq(), k = system.nc() + system.nv();
  // The kernel's compile-time sizes (dense_multiplier_kernel.cc), holonomic rows only.
  if (system.nv() == 0) {
    if (n == 2 && k == 1) return std::make_unique<DenseProjection<2, 1>>(system, metric);
    if (n == 4 && k == 2) return std::make_unique<DenseProjection<4, 2>>(system, metric);
    if (n == 7 && k == 6) return std::make_unique<DenseProjection<7, 6>>(system, metric);
  }
  return std::make_unique<DenseProjection<Eigen::Dynamic, Eigen::Dynamic>>(system, metric);
}

}  // namespace dlm
