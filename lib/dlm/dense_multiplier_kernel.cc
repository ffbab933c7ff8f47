// SPDX-License-Identifier: BSD-3-Clause
// The dense multiplier kernel at run-time and at compile-time sizes.
#include "dlm/internal/dense_multiplier_kernel.h"

#include <Eigen/Cholesky>

#include "dlm/internal/compensated_rhs.h"

namespace dlm {
namespace {

// One kernel at sizes (N, K) (Eigen::Dynamic for run-time sizes); m = K when K is fixed.
template <int N, int K>
class Kernel final : public DenseMultiplierKernel {
  using MatN = Eigen::Matrix<double, N, N>;
  using MatK = Eigen::Matrix<double, K, K>;
  using MatNK = Eigen::Matrix<double, N, K>;
  using MatKN = Eigen::Matrix<double, K, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  using VecK = Eigen::Matrix<double, K, 1>;

 public:
  Kernel(int n, int k, int m, bool shared, double relative_pivot)
      : n_(n),
        k_(k),
        m_(m),
        shared_(shared),
        two_columns_(shared && m == k),
        relative_pivot_(relative_pivot) {
    M_ = MatN::Identity(n, n);
    llt_M_.compute(M_);
    W_y_ = MatNK::Zero(n, k);
    S_y_ = MatK::Identity(k, k);
    llt_S_y_.compute(S_y_);
    if (!shared) {
      W_x_ = MatNK::Zero(n, m);
      S_x_ = MatK::Identity(m, m);
      llt_S_x_.compute(S_x_);
    }
    R_ = Eigen::Matrix<double, K, 2>::Zero(k, 2);
  }

  bool fixed_size() const override { return N != Eigen::Dynamic; }

  bool FactorizeMass(const double* M) override {
    M_ = Eigen::Map<const MatN>(M, n_, n_);
    return Factorize(llt_M_, M_);
  }

  void SolveMass(double* v) const override {
    Eigen::Map<VecN> w(v, n_);
    llt_M_.solveInPlace(w);
  }

  bool FactorizeVelocitySystem(const double* J, Weighting y, const double* user) override {
    const Eigen::Map<const MatKN> Jm(J, k_, n_);
    Weight(y, user, Jm, W_y_);
    S_y_.noalias() = Jm * W_y_;
    return Factorize(llt_S_y_, S_y_);
  }

  bool FactorizePositionSystem(const double* J, Weighting x, const double* user) override {
    const Eigen::Map<const MatKN> Jm(J, k_, n_);
    const auto C = Jm.topRows(m_);
    Weight(x, user, C, W_x_);
    S_x_.noalias() = C * W_x_;
    return Factorize(llt_S_x_, S_x_);
  }

  void FreeMotion(const double* y, double* f, double* x_dot, double* y_dot) const override {
    Eigen::Map<VecN> g(f, n_);
    llt_M_.solveInPlace(g);
    Eigen::Map<VecN>(x_dot, n_) = Eigen::Map<const VecN>(y, n_);
    Eigen::Map<VecN>(y_dot, n_) = g;
  }

  void RightHandSides(const double* J, const double* f, const double* y, const double* acc,
                      const double* V_n, const double* d, const double* P_n, double inverse_h,
                      double* rho_lambda, double* rho_mu) const override {
    // Row counts known at compile time for the fixed sizes (m = k there), so that the
    // compensation loops unroll.
    const int k = K == Eigen::Dynamic ? k_ : K;
    const int m = K == Eigen::Dynamic ? m_ : K;
    const Eigen::Map<const MatKN> Jm(J, k_, n_);
    Eigen::Map<VecK>(rho_lambda, k_).noalias() = Jm * Eigen::Map<const VecN>(f, n_);
    AddVelocityCompensation(k, acc, V_n, inverse_h, rho_lambda);
    if (!rho_mu) return;
    if (m_ == k_) {
      Eigen::Map<VecK>(rho_mu, k_).noalias() = Jm * Eigen::Map<const VecN>(y, n_);
    } else {
      Eigen::Map<Vector>(rho_mu, m_).noalias() = Jm.topRows(m_) * Eigen::Map<const VecN>(y, n_);
    }
    AddPositionCompensation(m, d, P_n, inverse_h, rho_mu);
  }

  void Solve(double* rho_mu, double* rho_lambda, double* x_dot, double* y_dot) override {
    Eigen::Map<VecN> xd(x_dot, n_), yd(y_dot, n_);
    if (rho_mu && rho_lambda && two_columns_) {  // S_x = S_y: one two-column solve
      Eigen::Map<VecK> lambda(rho_lambda, k_);
      R_.col(0) = Eigen::Map<const VecK>(rho_mu, k_);
      R_.col(1) = lambda;
      SolveColumnsInPlace(llt_S_y_, R_);
      R_ = -R_;
      Eigen::Map<VecK>(rho_mu, k_) = R_.col(0);
      lambda = R_.col(1);
      xd.noalias() += W_y_ * R_.col(0);
      yd.noalias() += W_y_ * R_.col(1);
      return;
    }
    if (rho_lambda) {
      Eigen::Map<VecK> lambda(rho_lambda, k_);
      llt_S_y_.solveInPlace(lambda);
      lambda = -lambda;
      yd.noalias() += W_y_ * lambda;
    }
    if (!rho_mu) return;
    if (shared_ && m_ == k_) {  // S_x = S_y: its own solve, unrolled at compile-time sizes
      Eigen::Map<VecK> mu(rho_mu, k_);
      llt_S_y_.solveInPlace(mu);
      mu = -mu;
      xd.noalias() += W_y_ * mu;
      return;
    }
    Eigen::Map<Vector> mu(rho_mu, m_);
    if (shared_) {  // the leading block of L_y factorises S_x
      const auto L = llt_S_y_.matrixLLT().topLeftCorner(m_, m_);
      L.template triangularView<Eigen::Lower>().solveInPlace(mu);
      L.transpose().template triangularView<Eigen::Upper>().solveInPlace(mu);
      mu = -mu;
      xd.noalias() += W_y_.leftCols(m_) * mu;
    } else {
      llt_S_x_.solveInPlace(mu);
      mu = -mu;
      xd.noalias() += W_x_ * mu;
    }
  }

  Eigen::Map<const Matrix> VelocitySystem() const override {
    return Eigen::Map<const Matrix>(S_y_.data(), k_, k_);
  }
  Eigen::Map<const Matrix> PositionSystem() const override {
    return Eigen::Map<const Matrix>(S_x_.data(), m_, m_);
  }
  Eigen::Map<const Matrix> VelocityWeight() const override {
    return Eigen::Map<const Matrix>(W_y_.data(), n_, k_);
  }
  // Column-major: the first m columns of W_y are its first n·m values.
  Eigen::Map<const Matrix> PositionWeight() const override {
    return Eigen::Map<const Matrix>(shared_ ? W_y_.data() : W_x_.data(), n_, m_);
  }

 private:
  // W = Z Bᵀ for the weighting Z of `weighting` (B: rows × n).
  template <class B, class W>
  void Weight(Weighting weighting, const double* user, const B& b, W& w) const {
    switch (weighting) {
      case Weighting::kIdentity:
        w = b.transpose();
        break;
      case Weighting::kInverseMass:
        w = b.transpose();
        SolveColumnsInPlace(llt_M_, w);
        break;
      case Weighting::kUser:
        w.noalias() = Eigen::Map<const MatN>(user, n_, n_) * b.transpose();
        break;
    }
  }

  // Eigen's LLT and DenseCholesky's relative-pivot rule.
  template <class Llt, class A>
  bool Factorize(Llt& llt, const A& a) const {
    llt.compute(a);
    if (llt.info() != Eigen::Success) return false;
    const double floor = relative_pivot_ * a.diagonal().cwiseAbs().maxCoeff();
    // Refused only by a pivot at or below the floor, as DenseCholesky: a NaN passes here and
    // is reported as a non-finite right-hand side (recoverable), not as a singular matrix.
    return !(llt.matrixLLT().diagonal().array().square() <= floor).any();
  }

  const int n_, k_, m_;
  const bool shared_, two_columns_;
  const double relative_pivot_;  ///< τ of the refusal rule
  MatN M_;
  Eigen::LLT<MatN> llt_M_;
  MatNK W_y_, W_x_;
  MatK S_y_, S_x_;
  Eigen::LLT<MatK> llt_S_y_, llt_S_x_;
  Eigen::Matrix<double, K, 2> R_;
};

// The compile-time sizes (n, k) that are instantiated: see docs/notes/small_systems.md.
#define DLM_SMALL_KERNEL_SIZES(X) X(2, 1) X(4, 2) X(7, 6)

}  // namespace

std::unique_ptr<DenseMultiplierKernel> MakeDenseMultiplierKernel(int n, int k, int m, bool shared,
                                                                 bool allow_fixed_sizes,
                                                                 double relative_pivot) {
  if (m == k && allow_fixed_sizes) {
#define DLM_SMALL_KERNEL_CASE(N, K) \
  if (n == N && k == K) return std::make_unique<Kernel<N, K>>(n, k, m, shared, relative_pivot);
    DLM_SMALL_KERNEL_SIZES(DLM_SMALL_KERNEL_CASE)
#undef DLM_SMALL_KERNEL_CASE
  }
  return std::make_unique<Kernel<Eigen::Dynamic, Eigen::Dynamic>>(n, k, m, shared, relative_pivot);
}

}  // namespace dlm
