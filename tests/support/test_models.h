// SPDX-License-Identifier: BSD-3-Clause
// Small models used only by the tests: wrappers that change one property of a real model, and
// models with deliberately broken constraint sets.
#ifndef DLM_TESTS_SUPPORT_TEST_MODELS_H_
#define DLM_TESTS_SUPPORT_TEST_MODELS_H_

#include <cmath>

#include "dlm/first_order_system.h"
#include "dlm/mechanical_system.h"
#include "problems/pendulum.h"

namespace dlm {
namespace testing {

// The pendulum, but declaring its mass as configuration dependent, so that M is factorised in
// every evaluation (the general path).
class PendulumWithVariableMass : public Pendulum {
 public:
  using Pendulum::Pendulum;
  bool HasConstantMass() const override { return false; }
};

// The pendulum constraint stated twice: C M⁻¹ Cᵀ is 2×2 of rank 1 (redundant constraints).
class RedundantPendulum : public MechanicalSystem {
 public:
  int nq() const override { return 2; }
  int nc() const override { return 2; }
  void Mass(double, ConstVectorRef, MatrixRef M) const override { M.setIdentity(); }
  bool HasConstantMass() const override { return true; }
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override {
    f << 0.0, -9.8;
  }
  void Constraint(double, ConstVectorRef x, VectorRef P) const override {
    P.setConstant(x.squaredNorm() - 1.0);
  }
  void ConstraintJacobian(double, ConstVectorRef x, MatrixRef C) const override {
    C.row(0) = 2.0 * x.transpose();
    C.row(1) = 2.0 * x.transpose();
  }
  void AccelerationTerm(double, ConstVectorRef, ConstVectorRef y, VectorRef a) const override {
    a.setConstant(2.0 * y.squaredNorm());
  }
};

// The unconstrained harmonic oscillator ẍ = −ω² x in one dimension (nc = 0): a plain ODE
// through the stepping layer. Exact solution x = x0 cos ωt for a start at rest.
class HarmonicOscillator : public MechanicalSystem {
 public:
  explicit HarmonicOscillator(double omega) : omega_(omega) {}
  int nq() const override { return 1; }
  int nc() const override { return 0; }
  void Mass(double, ConstVectorRef, MatrixRef M) const override { M.setIdentity(); }
  bool HasConstantMass() const override { return true; }
  void Forces(double, ConstVectorRef x, ConstVectorRef, VectorRef f) const override {
    f = -omega_ * omega_ * x;
  }
  void Constraint(double, ConstVectorRef, VectorRef) const override {}
  void ConstraintJacobian(double, ConstVectorRef, MatrixRef) const override {}
  void AccelerationTerm(double, ConstVectorRef, ConstVectorRef, VectorRef) const override {}
  double omega() const { return omega_; }

 private:
  double omega_;
};

// A knife edge (skate) on a plane that is also tied to the plane by one holonomic constraint:
// x = (X, Y, θ, z), unit masses and inertia, force (F_X, 0, τ, −g) with a time-dependent F_X,
//   holonomic:     P = z − ε sin(ω t)                   (rheonomic: d = ε ω cos(ω t))
//   nonholonomic:  sin θ Ẋ − cos θ Ẏ = 0                (no motion across the blade)
// Hand-written derivatives, for testing the multiplier identities with both kinds of rows.
class TiedKnifeEdge : public MechanicalSystem {
 public:
  int nq() const override { return 4; }
  int nc() const override { return 1; }
  int nv() const override { return 1; }
  void Mass(double, ConstVectorRef x, MatrixRef M) const override {
    M.setIdentity();
    M(0, 0) = 1.0 + 0.1 * x[2] * x[2];  // configuration-dependent, to exercise that path
  }
  void Forces(double t, ConstVectorRef, ConstVectorRef, VectorRef f) const override {
    f << std::cos(t), 0.0, 0.3, -9.8;
  }
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override {
    P[0] = x[3] - kEps * std::sin(kOmega * t);
  }
  void ConstraintJacobian(double, ConstVectorRef, MatrixRef C) const override {
    C << 0.0, 0.0, 0.0, 1.0;
  }
  void ConstraintTimeTerm(double t, ConstVectorRef, VectorRef d) const override {
    d[0] = kEps * kOmega * std::cos(kOmega * t);
  }
  // Ċy − ḋ = −ḋ = ε ω² sin(ω t).
  void AccelerationTerm(double t, ConstVectorRef, ConstVectorRef, VectorRef a) const override {
    a[0] = kEps * kOmega * kOmega * std::sin(kOmega * t);
  }
  void VelocityConstraintMatrix(double, ConstVectorRef x, MatrixRef A) const override {
    A << std::sin(x[2]), -std::cos(x[2]), 0.0, 0.0;
  }
  void VelocityConstraintRhs(double, ConstVectorRef, VectorRef b) const override { b[0] = 0.0; }
  // Ȧ y = θ̇ (cos θ Ẋ + sin θ Ẏ).
  void VelocityAccelerationTerm(double, ConstVectorRef x, ConstVectorRef y,
                                VectorRef a) const override {
    a[0] = y[2] * (std::cos(x[2]) * y[0] + std::sin(x[2]) * y[1]);
  }

  static constexpr double kEps = 0.1;
  static constexpr double kOmega = 3.0;
};

// A first-order system on the unit circle: G(x) ẋ = G(x) (ω J x + a x) with
// G(x) = (1 + |x|²) I + 0.2 [[0, 1], [−1, 0]] (configuration dependent, not symmetric),
// P = |x|² − 1. On the circle the radial part is cancelled and the motion is rotation at rate ω.
class CircleFlow : public FirstOrderSystem {
 public:
  explicit CircleFlow(bool constant_g = false) : constant_g_(constant_g) {}
  int nx() const override { return 2; }
  int nc() const override { return 1; }
  void LeadingMatrix(double, ConstVectorRef x, MatrixRef G) const override {
    const double s = constant_g_ ? 2.0 : 1.0 + x.squaredNorm();
    G << s, 0.2, -0.2, s;
  }
  bool HasConstantLeadingMatrix() const override { return constant_g_; }
  void Forces(double t, ConstVectorRef x, VectorRef f) const override {
    Eigen::Matrix2d G;
    LeadingMatrix(t, x, G);
    const Eigen::Vector2d field(-kOmega * x[1] + kA * x[0], kOmega * x[0] + kA * x[1]);
    f = G * field;
  }
  void Constraint(double, ConstVectorRef x, VectorRef P) const override {
    P[0] = x.squaredNorm() - 1.0;
  }
  void ConstraintJacobian(double, ConstVectorRef x, MatrixRef C) const override {
    C << 2.0 * x[0], 2.0 * x[1];
  }
  static constexpr double kOmega = 2.0;
  static constexpr double kA = 0.7;

 private:
  bool constant_g_;
};

// CircleFlow with its constraint stated twice, P = (|x|² − 1, 3 (|x|² − r²)): C Z Cᵀ is 2×2 of
// rank 1 everywhere. r = 1: redundant and consistent (the motion of CircleFlow); r ≠ 1: the
// second row contradicts the first (inconsistent).
class RedundantCircleFlow : public CircleFlow {
 public:
  explicit RedundantCircleFlow(double r = 1.0) : r_(r) {}
  int nc() const override { return 2; }
  void Constraint(double, ConstVectorRef x, VectorRef P) const override {
    P << x.squaredNorm() - 1.0, 3.0 * (x.squaredNorm() - r_ * r_);
  }
  void ConstraintJacobian(double, ConstVectorRef x, MatrixRef C) const override {
    C << 2.0 * x[0], 2.0 * x[1], 6.0 * x[0], 6.0 * x[1];
  }

 private:
  double r_;
};

// A model that passes every equation on to `inner` unchanged: the base of the wrappers below,
// each of which overrides only the property it changes. Evaluate is not forwarded: it keeps
// MechanicalSystem's default (one call per quantity), so the model is seen through its
// per-quantity members only (one_pass_evaluation_test compares that with the model's own pass).
class ForwardingSystem : public MechanicalSystem {
 public:
  explicit ForwardingSystem(const MechanicalSystem& inner) : inner_(inner) {}
  int nq() const override { return inner_.nq(); }
  int nc() const override { return inner_.nc(); }
  int nv() const override { return inner_.nv(); }
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override { inner_.Mass(t, x, M); }
  bool HasConstantMass() const override { return inner_.HasConstantMass(); }
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override {
    inner_.Forces(t, x, y, f);
  }
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override {
    inner_.Constraint(t, x, P);
  }
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override {
    inner_.ConstraintJacobian(t, x, C);
  }
  void ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const override {
    inner_.ConstraintTimeTerm(t, x, d);
  }
  void AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y, VectorRef a) const override {
    inner_.AccelerationTerm(t, x, y, a);
  }
  void VelocityConstraintMatrix(double t, ConstVectorRef x, MatrixRef A) const override {
    inner_.VelocityConstraintMatrix(t, x, A);
  }
  void VelocityConstraintRhs(double t, ConstVectorRef x, VectorRef b) const override {
    inner_.VelocityConstraintRhs(t, x, b);
  }
  void VelocityAccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                                VectorRef a) const override {
    inner_.VelocityAccelerationTerm(t, x, y, a);
  }

 protected:
  const MechanicalSystem& inner_;
};

// Any model with a diagonal mass seen through the structure API: a full (dense) Jacobian
// pattern, row by row (or, with kColumns, column by column, so that the sparse row pass gathers
// J's values), and diagonal mass blocks read off Mass(). For testing the sparse path against the
// dense one on the same equations.
class DenseAsSparse : public ForwardingSystem {
 public:
  enum class Order { kRows, kColumns };
  explicit DenseAsSparse(const MechanicalSystem& inner, Order order = Order::kRows)
      : ForwardingSystem(inner),
        M_(inner.nq(), inner.nq()),
        order_(order),
        C_(inner.nc(), inner.nq()),
        A_(inner.nv(), inner.nq()) {}
  bool HasSparseJacobian() const override { return true; }
  void JacobianPattern(
      std::vector<std::pair<std::int64_t, std::int64_t>>* entries) const override {
    entries->clear();
    ForEachEntry([&](int r, int c) { entries->emplace_back(r, c); });
  }
  void JacobianValues(double t, ConstVectorRef x, double* values) const override {
    if (nc() > 0) inner_.ConstraintJacobian(t, x, C_);
    if (nv() > 0) inner_.VelocityConstraintMatrix(t, x, A_);
    ForEachEntry([&](int r, int c) { *values++ = r < nc() ? C_(r, c) : A_(r - nc(), c); });
  }
  int MassBlockSize() const override { return 1; }
  void MassBlocks(double t, ConstVectorRef x, double* blocks) const override {
    inner_.Mass(t, x, M_);
    for (int i = 0; i < nq(); ++i) blocks[i] = M_(i, i);
  }

 protected:
  mutable Matrix M_;  // scratch for Mass(), sized once

 private:
  // Calls visit(r, c) for every entry of the (nc + nv) × nq Jacobian in the declared order.
  template <typename Visit>
  void ForEachEntry(Visit visit) const {
    const int rows = nc() + nv();
    if (order_ == Order::kRows) {
      for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < nq(); ++c) visit(r, c);
      }
    } else {
      for (int c = 0; c < nq(); ++c) {
        for (int r = 0; r < rows; ++r) visit(r, c);
      }
    }
  }
  const Order order_;
  mutable Matrix C_, A_;  // scratch, sized once
};

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_TEST_MODELS_H_
