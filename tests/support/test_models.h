// Small models used only by the tests: wrappers that change one property of a real model, and
// models with deliberately broken constraint sets.
#ifndef DLM_TESTS_SUPPORT_TEST_MODELS_H_
#define DLM_TESTS_SUPPORT_TEST_MODELS_H_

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

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_TEST_MODELS_H_
