// SPDX-License-Identifier: BSD-3-Clause
// Tests of the automatic-differentiation models (autodiff_system.h) and of the finite-difference
// check of hand-written derivatives (derivative_check.h): the dual numbers against differences of
// the elementary functions; a pendulum written with EvalP only against the hand-written
// dlm::Pendulum; rheonomic constraints (a bead on a rotating wire, a circle of breathing radius)
// and a nonholonomic knife edge (also on a moving belt) against closed-form C, d, Ċy − ḋ, A, b,
// Ȧy − ḃ; a five-dimensional model for every pass width K; a first-order AD system;
// CheckDerivatives naming a deliberately wrong entry; and zero heap allocations in every
// AD-derived evaluation, counted by interposing malloc, calloc and realloc for this program (so
// it is not built with sanitizers, which interpose malloc themselves).
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <iostream>
#include <random>
#include <vector>

#include "dlm/autodiff_system.h"
#include "dlm/derivative_check.h"
#include "dlm/error.h"
#include "problems/pendulum.h"
#include "support/allocation_counter.h"


namespace dlm {
namespace {

using testing::CountAllocations;

// |a − b| ≤ tol · max(1, |b|).
::testing::AssertionResult Close(double a, double b, double tol) {
  if (std::abs(a - b) <= tol * std::max(1.0, std::abs(b))) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << a << " vs " << b << " (difference " << a - b << ", tolerance " << tol << ")";
}

Vector RandomVector(std::mt19937* rng, int n, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  Vector v(n);
  for (int i = 0; i < n; ++i) v[i] = u(*rng);
  return v;
}

// ---------------------------------------------------------------------------------------------
// Models written with EvalP / EvalVelocityResidual only.

// The pendulum of docs/method.md §5: P = x₁² + x₂² − l².
class AdPendulum : public AutoDiffMechanicalSystem<AdPendulum> {
 public:
  AdPendulum(double m, double l, double g) : AutoDiffMechanicalSystem(2, 1), m_(m), l_(l), g_(g) {}
  void Mass(double, ConstVectorRef, MatrixRef M) const override {
    M.setIdentity();
    M *= m_;
  }
  bool HasConstantMass() const override { return true; }
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override {
    f << 0.0, -m_ * g_;
  }
  template <typename T>
  void EvalP(const T* x, const T&, T* P) const {
    P[0] = x[0] * x[0] + x[1] * x[1] - l_ * l_;
  }

 private:
  double m_, l_, g_;
};

// A bead on a straight wire through the origin rotating at Ω: P = −sin(Ωt) x₁ + cos(Ωt) x₂,
// written with Eigen maps of duals (P = n(t) · x, n = (−sin Ωt, cos Ωt)).
class AdRotatingWire : public AutoDiffMechanicalSystem<AdRotatingWire, 2> {
 public:
  explicit AdRotatingWire(double omega) : AutoDiffMechanicalSystem(2, 1), omega_(omega) {}
  void Mass(double, ConstVectorRef, MatrixRef M) const override { M.setIdentity(); }
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override { f.setZero(); }
  template <typename T>
  void EvalP(const T* x, const T& t, T* P) const {
    using std::cos;
    using std::sin;
    const Eigen::Map<const Eigen::Matrix<T, 2, 1>> X(x);
    Eigen::Matrix<T, 2, 1> normal;
    normal << -sin(omega_ * t), cos(omega_ * t);
    P[0] = normal.dot(X);
  }

 private:
  double omega_;
};

// A point on a circle of breathing radius ρ(t) = 1 + ε sin t: P = x₁² + x₂² − ρ(t)².
class AdBreathingCircle : public AutoDiffMechanicalSystem<AdBreathingCircle> {
 public:
  explicit AdBreathingCircle(double epsilon) : AutoDiffMechanicalSystem(2, 1), eps_(epsilon) {}
  void Mass(double, ConstVectorRef, MatrixRef M) const override { M.setIdentity(); }
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override { f.setZero(); }
  template <typename T>
  void EvalP(const T* x, const T& t, T* P) const {
    using std::sin;
    const T rho = 1.0 + eps_ * sin(t);
    P[0] = x[0] * x[0] + x[1] * x[1] - rho * rho;
  }

 private:
  double eps_;
};

// A knife edge (skate) at (X, Y) with heading θ, x = (X, Y, θ), on a belt moving along X with
// speed u(t) = u₀ cos t: no sideways slip relative to the belt,
// r = sin θ (Ẋ − u(t)) − cos θ Ẏ. u₀ = 0 is the classic knife edge. No holonomic constraint.
class AdKnifeEdge : public AutoDiffMechanicalSystem<AdKnifeEdge> {
 public:
  explicit AdKnifeEdge(double u0) : AutoDiffMechanicalSystem(3, 0, 1), u0_(u0) {}
  void Mass(double, ConstVectorRef, MatrixRef M) const override { M.setIdentity(); }
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override { f.setZero(); }
  template <typename T>
  void EvalVelocityResidual(const T* x, const T* y, const T& t, T* r) const {
    using std::cos;
    using std::sin;
    r[0] = sin(x[2]) * (y[0] - u0_ * cos(t)) - cos(x[2]) * y[1];
  }

 private:
  double u0_;
};

// Five positions, two rheonomic holonomic constraints and two nonholonomic ones, nonlinear in
// everything; K directional derivatives per pass (5 is not a multiple of 2 or 4).
template <int K>
class AdFiveDimensional : public AutoDiffMechanicalSystem<AdFiveDimensional<K>, K> {
 public:
  AdFiveDimensional() : AutoDiffMechanicalSystem<AdFiveDimensional<K>, K>(5, 2, 2) {}
  void Mass(double, ConstVectorRef, MatrixRef M) const override { M.setIdentity(); }
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override { f.setZero(); }
  template <typename T>
  void EvalP(const T* x, const T& t, T* P) const {
    using std::atan2;
    using std::cos;
    using std::exp;
    using std::sin;
    using std::sqrt;
    P[0] = x[0] * x[1] * sin(x[2] + 0.3 * t) + t * t * x[3] * x[3] - exp(0.2 * x[4]);
    P[1] = sqrt(1.0 + x[0] * x[0] + x[4] * x[4]) * cos(x[1] * t) + atan2(x[3], 2.0 + x[2]) / x[2];
  }
  // r = A(x,t) y − b(x,t) with A row 0 = (0, x₀, 0, sin(x₂ t), 0), b₀ = exp(0.1 x₄) and
  // A row 1 = (1, 0, 0, 0, x₁ x₃ cos t), b₁ = t x₂².
  template <typename T>
  void EvalVelocityResidual(const T* x, const T* y, const T& t, T* r) const {
    using std::cos;
    using std::exp;
    using std::sin;
    r[0] = x[0] * y[1] + sin(x[2] * t) * y[3] - exp(0.1 * x[4]);
    r[1] = y[0] + x[1] * x[3] * cos(t) * y[4] - t * x[2] * x[2];
  }
};

// A first-order system, x ∈ R³: P₀ = x₀² + x₁² + x₂² − (1 + 0.2 t)², P₁ = x₀ − sin(t) x₂.
class AdFirstOrder : public AutoDiffFirstOrderSystem<AdFirstOrder, 3> {
 public:
  AdFirstOrder() : AutoDiffFirstOrderSystem(3, 2) {}
  void LeadingMatrix(double, ConstVectorRef, MatrixRef G) const override { G.setIdentity(); }
  void Forces(double, ConstVectorRef x, VectorRef f) const override { f = -x; }
  template <typename T>
  void EvalP(const T* x, const T& t, T* P) const {
    using std::sin;
    const T radius = 1.0 + 0.2 * t;
    P[0] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] - radius * radius;
    P[1] = x[0] - sin(t) * x[2];
  }
};

// Declares nc = 1 but has no EvalP.
class AdWithoutEvalP : public AutoDiffMechanicalSystem<AdWithoutEvalP> {
 public:
  AdWithoutEvalP() : AutoDiffMechanicalSystem(2, 1) {}
  void Mass(double, ConstVectorRef, MatrixRef M) const override { M.setIdentity(); }
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override { f.setZero(); }
};

// ---------------------------------------------------------------------------------------------
// Hand-written models, optionally with one deliberately wrong entry.

enum class Mistake { kNone, kC01, kD0, kAcceleration0, kVelocityAcceleration0 };

// The rotating wire by hand: C = (−sin Ωt, cos Ωt), d = Ω (cos Ωt x₁ + sin Ωt x₂),
// Ċy − ḋ = Ω² (sin Ωt x₁ − cos Ωt x₂) − 2Ω (cos Ωt y₁ + sin Ωt y₂).
class HandRotatingWire : public MechanicalSystem {
 public:
  HandRotatingWire(double omega, Mistake mistake) : omega_(omega), mistake_(mistake) {}
  int nq() const override { return 2; }
  int nc() const override { return 1; }
  void Mass(double, ConstVectorRef, MatrixRef M) const override { M.setIdentity(); }
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override { f.setZero(); }
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override {
    P[0] = -std::sin(omega_ * t) * x[0] + std::cos(omega_ * t) * x[1];
  }
  void ConstraintJacobian(double t, ConstVectorRef, MatrixRef C) const override {
    C(0, 0) = -std::sin(omega_ * t);
    C(0, 1) = std::cos(omega_ * t) * (mistake_ == Mistake::kC01 ? 1.01 : 1.0);
  }
  void ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const override {
    const double s = std::sin(omega_ * t), c = std::cos(omega_ * t);
    d[0] = omega_ * (c * x[0] + s * x[1]) * (mistake_ == Mistake::kD0 ? -1.0 : 1.0);
  }
  void AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                        VectorRef a) const override {
    const double s = std::sin(omega_ * t), c = std::cos(omega_ * t);
    // The classic slip: forgetting the factor 2 of the Coriolis-like cross term.
    const double cross = mistake_ == Mistake::kAcceleration0 ? 1.0 : 2.0;
    a[0] = omega_ * omega_ * (s * x[0] - c * x[1]) - cross * omega_ * (c * y[0] + s * y[1]);
  }

 private:
  double omega_;
  Mistake mistake_;
};

// The knife edge on a belt by hand: A = (sin θ, −cos θ, 0), b = u(t) sin θ,
// Ȧy − ḃ = θ̇ (cos θ (Ẋ − u) + sin θ Ẏ) − sin θ u̇, u = u₀ cos t.
class HandKnifeEdge : public MechanicalSystem {
 public:
  HandKnifeEdge(double u0, Mistake mistake) : u0_(u0), mistake_(mistake) {}
  int nq() const override { return 3; }
  int nc() const override { return 0; }
  int nv() const override { return 1; }
  void Mass(double, ConstVectorRef, MatrixRef M) const override { M.setIdentity(); }
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override { f.setZero(); }
  void Constraint(double, ConstVectorRef, VectorRef) const override {}
  void ConstraintJacobian(double, ConstVectorRef, MatrixRef) const override {}
  void AccelerationTerm(double, ConstVectorRef, ConstVectorRef, VectorRef) const override {}
  void VelocityConstraintMatrix(double, ConstVectorRef x, MatrixRef A) const override {
    A << std::sin(x[2]), -std::cos(x[2]), 0.0;
  }
  void VelocityConstraintRhs(double t, ConstVectorRef x, VectorRef b) const override {
    b[0] = u0_ * std::cos(t) * std::sin(x[2]);
  }
  void VelocityAccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                                VectorRef a) const override {
    const double u = u0_ * std::cos(t), u_dot = -u0_ * std::sin(t);
    const double sign = mistake_ == Mistake::kVelocityAcceleration0 ? -1.0 : 1.0;
    a[0] = y[2] * (std::cos(x[2]) * (y[0] - u) + std::sin(x[2]) * y[1]) - sign * std::sin(x[2]) * u_dot;
  }

 private:
  double u0_;
  Mistake mistake_;
};

// A first-order system by hand (the AdFirstOrder constraints), optionally with C(1,2) wrong.
class HandFirstOrder : public FirstOrderSystem {
 public:
  explicit HandFirstOrder(bool wrong) : wrong_(wrong) {}
  int nx() const override { return 3; }
  int nc() const override { return 2; }
  void LeadingMatrix(double, ConstVectorRef, MatrixRef G) const override { G.setIdentity(); }
  void Forces(double, ConstVectorRef x, VectorRef f) const override { f = -x; }
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override {
    P[0] = x.squaredNorm() - (1.0 + 0.2 * t) * (1.0 + 0.2 * t);
    P[1] = x[0] - std::sin(t) * x[2];
  }
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override {
    C << 2.0 * x[0], 2.0 * x[1], 2.0 * x[2], 1.0, 0.0, (wrong_ ? std::cos(t) : -std::sin(t));
  }
  void ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const override {
    d << 0.4 * (1.0 + 0.2 * t), std::cos(t) * x[2];
  }

 private:
  bool wrong_;
};

// ---------------------------------------------------------------------------------------------
// Dual numbers.

// f'(x) and f''(x) of a double function by Richardson-improved central differences.
template <typename F>
void Differences(const F& f, double x, double* first, double* second) {
  const double h = 1e-3, k = 5e-3;
  auto d1 = [&](double s) { return (f(x + s) - f(x - s)) / (2.0 * s); };
  auto d2 = [&](double s) { return (f(x + s) - 2.0 * f(x) + f(x - s)) / (s * s); };
  *first = (4.0 * d1(0.5 * h) - d1(h)) / 3.0;
  *second = (4.0 * d2(0.5 * k) - d2(k)) / 3.0;
}

// Compares the first derivative from Dual<double, 3> (in its middle slot) and the second from
// Dual<Dual<double>> with differences of the double instantiation of f, at x.
template <typename F>
void ExpectDerivatives(const char* name, const F& f, double x) {
  double first, second;
  Differences([&](double u) { return f(u); }, x, &first, &second);
  Dual<double, 3> a(x);
  a.d[1] = 1.0;
  const Dual<double, 3> fa = f(a);
  using D1 = Dual<double, 1>;
  D1 inner(x);
  inner.d[0] = 1.0;
  Dual<D1, 1> b(inner);
  b.d[0] = D1(1.0);
  const Dual<D1, 1> fb = f(b);
  EXPECT_EQ(fa.v, f(x)) << name;
  EXPECT_EQ(fa.d[0], 0.0) << name;
  EXPECT_EQ(fa.d[2], 0.0) << name;
  EXPECT_TRUE(Close(fa.d[1], first, 1e-9)) << name << " first derivative";
  EXPECT_EQ(fb.v.v, f(x)) << name;
  EXPECT_EQ(fb.v.d[0], fa.d[1]) << name;
  EXPECT_EQ(fb.d[0].v, fa.d[1]) << name;
  EXPECT_TRUE(Close(fb.d[0].d[0], second, 1e-7)) << name << " second derivative";
}

TEST(Dual, ElementaryFunctionsHaveTheirDerivatives) {
  using std::abs;
  using std::acos;
  using std::asin;
  using std::atan;
  using std::atan2;
  using std::cos;
  using std::cosh;
  using std::exp;
  using std::hypot;
  using std::log;
  using std::pow;
  using std::sin;
  using std::sinh;
  using std::sqrt;
  using std::tan;
  using std::tanh;
  const double x = 0.4;
  ExpectDerivatives("sin", [](auto u) { return sin(u); }, x);
  ExpectDerivatives("cos", [](auto u) { return cos(u); }, x);
  ExpectDerivatives("tan", [](auto u) { return tan(u); }, x);
  ExpectDerivatives("asin", [](auto u) { return asin(u); }, x);
  ExpectDerivatives("acos", [](auto u) { return acos(u); }, x);
  ExpectDerivatives("atan", [](auto u) { return atan(u); }, x);
  ExpectDerivatives("exp", [](auto u) { return exp(u); }, x);
  ExpectDerivatives("log", [](auto u) { return log(u); }, x);
  ExpectDerivatives("sqrt", [](auto u) { return sqrt(u); }, x);
  ExpectDerivatives("sinh", [](auto u) { return sinh(u); }, x);
  ExpectDerivatives("cosh", [](auto u) { return cosh(u); }, x);
  ExpectDerivatives("tanh", [](auto u) { return tanh(u); }, x);
  ExpectDerivatives("abs", [](auto u) { return abs(u - 1.0); }, x);
  ExpectDerivatives("pow(u, 2.5)", [](auto u) { return pow(u, 2.5); }, x);
  ExpectDerivatives("pow(2, u)", [](auto u) { return pow(2.0, u); }, x);
  ExpectDerivatives("pow(u, u)", [](auto u) { return pow(u, u); }, x);
  ExpectDerivatives("atan2(u, 0.7)", [](auto u) { return atan2(u, 0.7); }, x);
  ExpectDerivatives("atan2(0.3, u)", [](auto u) { return atan2(0.3, u); }, x);
  ExpectDerivatives("hypot", [](auto u) { return hypot(u, u * u + 0.4); }, x);
  ExpectDerivatives("quotients", [](auto u) { return (3 - u) / (1.0 + u) + 2.0 / u - u / 4; }, x);
  ExpectDerivatives("compound", [](auto u) {
    auto w = u;
    w *= u;
    w += 1;
    w /= (u + 2.0);
    w -= 0.5 * u;
    return -w;
  }, x);
}

TEST(Dual, WorksInsideFixedSizeEigenMatrices) {
  using D = Dual<double, 2>;
  Eigen::Matrix<D, 2, 1> v;
  v << D(3.0), D(4.0);
  v[0].d[0] = 1.0;
  v[1].d[1] = 1.0;
  const D norm = v.norm();
  EXPECT_DOUBLE_EQ(norm.v, 5.0);
  EXPECT_DOUBLE_EQ(norm.d[0], 0.6);
  EXPECT_DOUBLE_EQ(norm.d[1], 0.8);
  const Eigen::Matrix<D, 2, 1> w = 2.0 * v - v * 0.5;
  EXPECT_DOUBLE_EQ(w[1].v, 6.0);
  EXPECT_DOUBLE_EQ(w[1].d[1], 1.5);
  Eigen::Matrix<D, 2, 2> R;
  R << D(0.0), D(-1.0), D(1.0), D(0.0);
  const D q = v.dot(R * v);  // vᵀ R v = 0 for a rotation by 90°.
  EXPECT_EQ(q.v, 0.0);
  EXPECT_EQ(q.d[0], 0.0);
}

// ---------------------------------------------------------------------------------------------
// (a) The pendulum by EvalP equals the hand-written one.

TEST(AutoDiffMechanicalSystem, PendulumMatchesClosedForm) {
  // P = |x|² − l², C = 2xᵀ, d = 0, Ċy − ḋ = 2|y|², written out here.
  const AdPendulum ad(1.3, 0.9, 9.8);
  ASSERT_EQ(ad.nq(), 2);
  ASSERT_EQ(ad.nc(), 1);
  ASSERT_EQ(ad.nv(), 0);
  std::mt19937 rng(1991);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector x = RandomVector(&rng, 2, -2.0, 2.0);
    const Vector y = RandomVector(&rng, 2, -3.0, 3.0);
    const double t = RandomVector(&rng, 1, -5.0, 5.0)[0];
    Vector P_ad(1), d_ad(1), a_ad(1);
    Matrix C_ad(1, 2);
    ad.Constraint(t, x, P_ad);
    ad.ConstraintJacobian(t, x, C_ad);
    ad.ConstraintTimeTerm(t, x, d_ad);
    ad.AccelerationTerm(t, x, y, a_ad);
    EXPECT_TRUE(Close(P_ad[0], x.squaredNorm() - 0.81, 1e-14));
    EXPECT_TRUE(Close(C_ad(0, 0), 2.0 * x[0], 1e-14));
    EXPECT_TRUE(Close(C_ad(0, 1), 2.0 * x[1], 1e-14));
    EXPECT_EQ(d_ad[0], 0.0);
    EXPECT_TRUE(Close(a_ad[0], 2.0 * y.squaredNorm(), 1e-14)) << "x = " << x.transpose()
                                                            << ", y = " << y.transpose();
  }
}

// ---------------------------------------------------------------------------------------------
// (b) Rheonomic constraints against closed form.

TEST(AutoDiffMechanicalSystem, RotatingWireMatchesClosedForm) {
  const double omega = 2.7;
  const AdRotatingWire ad(omega);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 100; ++trial) {
    const Vector x = RandomVector(&rng, 2, -2.0, 2.0);
    const Vector y = RandomVector(&rng, 2, -3.0, 3.0);
    const double t = RandomVector(&rng, 1, 0.0, 10.0)[0];
    const double s = std::sin(omega * t), c = std::cos(omega * t);
    Vector P(1), d(1), a(1);
    Matrix C(1, 2);
    ad.Constraint(t, x, P);
    ad.ConstraintJacobian(t, x, C);
    ad.ConstraintTimeTerm(t, x, d);
    ad.AccelerationTerm(t, x, y, a);
    EXPECT_TRUE(Close(P[0], -s * x[0] + c * x[1], 1e-14));
    EXPECT_TRUE(Close(C(0, 0), -s, 1e-14));
    EXPECT_TRUE(Close(C(0, 1), c, 1e-14));
    EXPECT_TRUE(Close(d[0], omega * (c * x[0] + s * x[1]), 1e-14));
    EXPECT_TRUE(Close(a[0],
                      omega * omega * (s * x[0] - c * x[1]) - 2.0 * omega * (c * y[0] + s * y[1]),
                      1e-14));
  }
}

TEST(AutoDiffMechanicalSystem, BreathingCircleMatchesClosedForm) {
  const double eps = 0.1;
  const AdBreathingCircle ad(eps);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    const Vector x = RandomVector(&rng, 2, -2.0, 2.0);
    const Vector y = RandomVector(&rng, 2, -3.0, 3.0);
    const double t = RandomVector(&rng, 1, 0.0, 10.0)[0];
    // ρ = 1 + ε sin t; d = −P_t = 2ρρ'; Ċy − ḋ = 2|y|² − 2(ρ'² + ρρ'').
    const double rho = 1.0 + eps * std::sin(t), rho_dot = eps * std::cos(t),
                 rho_ddot = -eps * std::sin(t);
    Vector d(1), a(1);
    Matrix C(1, 2);
    ad.ConstraintJacobian(t, x, C);
    ad.ConstraintTimeTerm(t, x, d);
    ad.AccelerationTerm(t, x, y, a);
    EXPECT_TRUE(Close(C(0, 0), 2.0 * x[0], 1e-14));
    EXPECT_TRUE(Close(C(0, 1), 2.0 * x[1], 1e-14));
    EXPECT_TRUE(Close(d[0], 2.0 * rho * rho_dot, 1e-14));
    EXPECT_TRUE(
        Close(a[0], 2.0 * y.squaredNorm() - 2.0 * (rho_dot * rho_dot + rho * rho_ddot), 1e-14));
  }
}

// ---------------------------------------------------------------------------------------------
// (c) The nonholonomic knife edge against closed form.

TEST(AutoDiffMechanicalSystem, KnifeEdgeMatchesClosedForm) {
  for (double u0 : {0.0, 0.8}) {
    const AdKnifeEdge ad(u0);
    ASSERT_EQ(ad.nc(), 0);
    ASSERT_EQ(ad.nv(), 1);
    std::mt19937 rng(13);
    for (int trial = 0; trial < 100; ++trial) {
      const Vector x = RandomVector(&rng, 3, -4.0, 4.0);
      const Vector y = RandomVector(&rng, 3, -3.0, 3.0);
      const double t = RandomVector(&rng, 1, 0.0, 10.0)[0];
      const double s = std::sin(x[2]), c = std::cos(x[2]);
      const double u = u0 * std::cos(t), u_dot = -u0 * std::sin(t);
      Matrix A(1, 3);
      Vector b(1), a(1);
      ad.VelocityConstraintMatrix(t, x, A);
      ad.VelocityConstraintRhs(t, x, b);
      ad.VelocityAccelerationTerm(t, x, y, a);
      EXPECT_TRUE(Close(A(0, 0), s, 1e-14));
      EXPECT_TRUE(Close(A(0, 1), -c, 1e-14));
      EXPECT_EQ(A(0, 2), 0.0);
      EXPECT_TRUE(Close(b[0], u * s, 1e-14));
      EXPECT_TRUE(Close(a[0], y[2] * (c * (y[0] - u) + s * y[1]) - s * u_dot, 1e-14));
      // No holonomic constraint: these leave zero-sized outputs alone.
      Vector P(0), d(0), acc(0);
      Matrix C(0, 3);
      ad.Constraint(t, x, P);
      ad.ConstraintJacobian(t, x, C);
      ad.ConstraintTimeTerm(t, x, d);
      ad.AccelerationTerm(t, x, y, acc);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Pass widths: every K gives the same derivatives, which finite differences confirm.

void EvaluateAll(const MechanicalSystem& s, double t, const Vector& x, const Vector& y,
                 Matrix* C, Vector* d, Vector* a, Matrix* A, Vector* b, Vector* va) {
  s.ConstraintJacobian(t, x, *C);
  s.ConstraintTimeTerm(t, x, *d);
  s.AccelerationTerm(t, x, y, *a);
  s.VelocityConstraintMatrix(t, x, *A);
  s.VelocityConstraintRhs(t, x, *b);
  s.VelocityAccelerationTerm(t, x, y, *va);
}

TEST(AutoDiffMechanicalSystem, EveryPassWidthGivesTheSameDerivatives) {
  const AdFiveDimensional<1> k1;
  const AdFiveDimensional<2> k2;
  const AdFiveDimensional<4> k4;
  const AdFiveDimensional<5> k5;
  const AdFiveDimensional<8> k8;
  std::mt19937 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    Vector x = RandomVector(&rng, 5, -1.0, 1.0);
    x[2] = 0.5 + std::abs(x[2]);  // away from the pole of atan2(…)/x₂
    const Vector y = RandomVector(&rng, 5, -2.0, 2.0);
    const double t = RandomVector(&rng, 1, 0.0, 3.0)[0];
    Matrix C1(2, 5), A1(2, 5);
    Vector d1(2), a1(2), b1(2), va1(2);
    EvaluateAll(k1, t, x, y, &C1, &d1, &a1, &A1, &b1, &va1);
    // Closed-form A and b.
    Matrix A_exact = Matrix::Zero(2, 5);
    A_exact(0, 1) = x[0];
    A_exact(0, 3) = std::sin(x[2] * t);
    A_exact(1, 0) = 1.0;
    A_exact(1, 4) = x[1] * x[3] * std::cos(t);
    EXPECT_LE((A1 - A_exact).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_TRUE(Close(b1[0], std::exp(0.1 * x[4]), 1e-14));
    EXPECT_TRUE(Close(b1[1], t * x[2] * x[2], 1e-14));
    for (const MechanicalSystem* s : {static_cast<const MechanicalSystem*>(&k2),
                                      static_cast<const MechanicalSystem*>(&k4),
                                      static_cast<const MechanicalSystem*>(&k5),
                                      static_cast<const MechanicalSystem*>(&k8)}) {
      Matrix C(2, 5), A(2, 5);
      Vector d(2), a(2), b(2), va(2);
      EvaluateAll(*s, t, x, y, &C, &d, &a, &A, &b, &va);
      EXPECT_EQ(C, C1);
      EXPECT_EQ(d, d1);
      EXPECT_EQ(a, a1);
      EXPECT_EQ(A, A1);
      EXPECT_EQ(b, b1);
      EXPECT_EQ(va, va1);
    }
    const DerivativeReport report = CheckDerivatives(k4, t, x, y);
    EXPECT_TRUE(report.ok(1e-8)) << report.ToString();
    if (trial == 0) std::cout << "AD five-dimensional model against differences:\n"
                              << report.ToString();
  }
}

TEST(AutoDiffMechanicalSystem, MissingEvalPIsReported) {
  EXPECT_THROW(AdWithoutEvalP(), Error);
}

// ---------------------------------------------------------------------------------------------
// (f) A first-order AD system.

TEST(AutoDiffFirstOrderSystem, MatchesClosedFormAndDifferences) {
  const AdFirstOrder ad;
  ASSERT_EQ(ad.nx(), 3);
  ASSERT_EQ(ad.nc(), 2);
  std::mt19937 rng(19);
  for (int trial = 0; trial < 100; ++trial) {
    const Vector x = RandomVector(&rng, 3, -2.0, 2.0);
    const double t = RandomVector(&rng, 1, 0.0, 10.0)[0];
    Vector P(2), d(2);
    Matrix C(2, 3);
    ad.Constraint(t, x, P);
    ad.ConstraintJacobian(t, x, C);
    ad.ConstraintTimeTerm(t, x, d);
    const double r = 1.0 + 0.2 * t;
    EXPECT_TRUE(Close(P[0], x.squaredNorm() - r * r, 1e-14));
    EXPECT_TRUE(Close(P[1], x[0] - std::sin(t) * x[2], 1e-14));
    Matrix C_exact(2, 3);
    C_exact << 2.0 * x[0], 2.0 * x[1], 2.0 * x[2], 1.0, 0.0, -std::sin(t);
    EXPECT_LE((C - C_exact).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_TRUE(Close(d[0], 0.4 * r, 1e-14));
    EXPECT_TRUE(Close(d[1], std::cos(t) * x[2], 1e-14));
    EXPECT_TRUE(CheckDerivatives(ad, t, x).ok(1e-8));
  }
}

// ---------------------------------------------------------------------------------------------
// (d) CheckDerivatives on hand-written models.

TEST(CheckDerivatives, DefaultOptionsAreValid) {
  std::string why;
  EXPECT_TRUE(DerivativeCheckOptions().IsValid(&why)) << why;
  DerivativeCheckOptions bad;
  bad.time_scale = 0.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("time_scale"), std::string::npos);
}

TEST(CheckDerivatives, PassesCorrectModels) {
  Vector x(2), y(2);
  x << 0.6, -0.8;
  y << 0.8, 0.6;
  const Pendulum pendulum(1.0, 1.0, 9.8);
  const DerivativeReport p = CheckDerivatives(pendulum, 0.3, x, y);
  std::cout << "pendulum:\n" << p.ToString();
  EXPECT_TRUE(p.ok(1e-9)) << p.ToString();
  ASSERT_EQ(p.checks.size(), 3u);
  EXPECT_EQ(p.checks[0].quantity, "C");
  EXPECT_EQ(p.checks[1].quantity, "d");
  EXPECT_EQ(p.checks[2].quantity, "Cdot*y-ddot");

  const HandRotatingWire wire(2.7, Mistake::kNone);
  const DerivativeReport w = CheckDerivatives(wire, 1.1, x, y);
  std::cout << "rotating wire:\n" << w.ToString();
  EXPECT_TRUE(w.ok(1e-8)) << w.ToString();

  Vector q(3), v(3);
  q << 0.3, -1.2, 0.7;
  v << 1.1, -0.4, 2.0;
  const HandKnifeEdge knife(0.8, Mistake::kNone);
  const DerivativeReport k = CheckDerivatives(knife, 0.9, q, v);
  std::cout << "knife edge on a belt:\n" << k.ToString();
  EXPECT_TRUE(k.ok(1e-8)) << k.ToString();
  ASSERT_EQ(k.checks.size(), 4u);
  EXPECT_EQ(k.checks[3].quantity, "Adot*y-bdot");

  EXPECT_TRUE(CheckDerivatives(HandFirstOrder(false), 0.5, q).ok(1e-8));
}

TEST(CheckDerivatives, NamesTheWrongEntry) {
  Vector x(2), y(2);
  x << 0.6, -0.8;
  y << 0.8, 0.6;
  struct Case {
    Mistake mistake;
    const char* quantity;
    const char* entry;
  };
  for (const Case& c : {Case{Mistake::kC01, "C", "C(0,1): model "},
                        Case{Mistake::kD0, "d", "d(0): model "},
                        Case{Mistake::kAcceleration0, "Cdot*y-ddot", "Cdot*y-ddot(0): model "}}) {
    const HandRotatingWire wire(2.7, c.mistake);
    const DerivativeReport report = CheckDerivatives(wire, 1.1, x, y);
    EXPECT_FALSE(report.ok(1e-6)) << report.ToString();
    const DerivativeCheck* worst = report.Worst();
    ASSERT_NE(worst, nullptr);
    EXPECT_EQ(worst->quantity, c.quantity);
    EXPECT_EQ(worst->worst.rfind(c.entry, 0), 0u) << worst->worst;
    EXPECT_NE(worst->worst.find("finite difference"), std::string::npos);
    EXPECT_NE(worst->worst.find("relative error"), std::string::npos);
    std::cout << worst->worst << "\n";
    // The other quantities stay correct.
    for (const DerivativeCheck& check : report.checks) {
      if (check.quantity != c.quantity) {
        EXPECT_LE(check.max_rel_error, 1e-8) << check.worst;
      }
    }
  }
  // C(0,1) by itself: model cos(Ωt)·1.01 against cos(Ωt).
  const DerivativeReport report =
      CheckDerivatives(HandRotatingWire(2.7, Mistake::kC01), 1.1, x, y);
  EXPECT_EQ(report.checks[0].worst_row, 0);
  EXPECT_EQ(report.checks[0].worst_col, 1);
  EXPECT_NEAR(report.checks[0].worst_finite_difference, std::cos(2.7 * 1.1), 1e-10);
  EXPECT_NEAR(report.checks[0].max_rel_error, 0.01 / 1.01, 1e-8);

  Vector q(3), v(3);
  q << 0.3, -1.2, 0.7;
  v << 1.1, -0.4, 2.0;
  const DerivativeReport k =
      CheckDerivatives(HandKnifeEdge(0.8, Mistake::kVelocityAcceleration0), 0.9, q, v);
  EXPECT_FALSE(k.ok(1e-6));
  EXPECT_EQ(k.Worst()->worst.rfind("Adot*y-bdot(0): model ", 0), 0u) << k.ToString();
  std::cout << k.Worst()->worst << "\n";

  const DerivativeReport f = CheckDerivatives(HandFirstOrder(true), 0.5, q);
  EXPECT_FALSE(f.ok(1e-6));
  EXPECT_EQ(f.Worst()->worst.rfind("C(1,2): model ", 0), 0u) << f.ToString();
  std::cout << f.Worst()->worst << "\n";
}

TEST(CheckDerivatives, RejectsWrongSizes) {
  const Pendulum pendulum(1.0, 1.0, 9.8);
  EXPECT_THROW(CheckDerivatives(pendulum, 0.0, Vector::Zero(3), Vector::Zero(2)), Error);
  EXPECT_THROW(CheckDerivatives(HandFirstOrder(false), 0.0, Vector::Zero(2)), Error);
}

// ---------------------------------------------------------------------------------------------
// (e) No allocation in any AD-derived evaluation.

TEST(AutoDiffNoAllocation, CounterSeesAllocations) {
  const long n = CountAllocations([] {
    std::vector<double> v(100);
    volatile double sink = v[7];
    (void)sink;
  });
  EXPECT_GT(n, 0);
}

TEST(AutoDiffNoAllocation, DerivedEvaluationsAllocateNothing) {
  const AdPendulum pendulum(1.0, 1.0, 9.8);
  const AdRotatingWire wire(2.7);
  const AdBreathingCircle circle(0.1);
  const AdKnifeEdge knife(0.8);
  const AdFiveDimensional<2> five;  // three passes for C and for A
  for (const MechanicalSystem* s : {static_cast<const MechanicalSystem*>(&pendulum),
                                    static_cast<const MechanicalSystem*>(&wire),
                                    static_cast<const MechanicalSystem*>(&circle),
                                    static_cast<const MechanicalSystem*>(&knife),
                                    static_cast<const MechanicalSystem*>(&five)}) {
    const int n = s->nq(), m = s->nc(), nv = s->nv();
    Vector x = Vector::Constant(n, 0.7), y = Vector::Constant(n, -0.3);
    Vector P(m), d(m), a(m), b(nv), va(nv);
    Matrix C(m, n), A(nv, n);
    const long count = CountAllocations([&] {
      for (int i = 0; i < 1000; ++i) {
        const double t = 0.01 * i;
        s->Constraint(t, x, P);
        s->ConstraintJacobian(t, x, C);
        s->ConstraintTimeTerm(t, x, d);
        s->AccelerationTerm(t, x, y, a);
        s->VelocityConstraintMatrix(t, x, A);
        s->VelocityConstraintRhs(t, x, b);
        s->VelocityAccelerationTerm(t, x, y, va);
      }
    });
    std::cout << "nq = " << n << ", nc = " << m << ", nv = " << nv << ": " << count
              << " allocations in 1000 evaluations of all derived terms\n";
    EXPECT_EQ(count, 0);
  }
  const AdFirstOrder first_order;
  Vector x = Vector::Constant(3, 0.4), P(2), d(2);
  Matrix C(2, 3);
  const long count = CountAllocations([&] {
    for (int i = 0; i < 1000; ++i) {
      first_order.Constraint(0.01 * i, x, P);
      first_order.ConstraintJacobian(0.01 * i, x, C);
      first_order.ConstraintTimeTerm(0.01 * i, x, d);
    }
  });
  std::cout << "first order: " << count << " allocations in 1000 evaluations\n";
  EXPECT_EQ(count, 0);
}

}  // namespace
}  // namespace dlm
