// SPDX-License-Identifier: BSD-3-Clause
// The planar pendulum of the downstream programs (unit mass on a rod of length 1, gravity
// 9.81): M = I, B + F = (0, −g), P = |x|² − 1, C = 2 xᵀ, Ċy = 2 |y|² (docs/method.md §1).
#ifndef DLM_DOWNSTREAM_PENDULUM_H_
#define DLM_DOWNSTREAM_PENDULUM_H_

#include "dlm/mechanical_system.h"

// The pendulum as a dlm model.
class Pendulum : public dlm::MechanicalSystem {
 public:
  int nq() const override { return 2; }
  int nc() const override { return 1; }
  void Mass(double, dlm::ConstVectorRef, dlm::MatrixRef M) const override { M.setIdentity(); }
  bool HasConstantMass() const override { return true; }
  void Forces(double, dlm::ConstVectorRef, dlm::ConstVectorRef, dlm::VectorRef f) const override {
    f[0] = 0.0;
    f[1] = -9.81;
  }
  void Constraint(double, dlm::ConstVectorRef x, dlm::VectorRef P) const override {
    P[0] = x.squaredNorm() - 1.0;
  }
  void ConstraintJacobian(double, dlm::ConstVectorRef x, dlm::MatrixRef C) const override {
    C = 2.0 * x.transpose();
  }
  void AccelerationTerm(double, dlm::ConstVectorRef, dlm::ConstVectorRef y,
                        dlm::VectorRef a) const override {
    a[0] = 2.0 * y.squaredNorm();
  }
};

#endif  // DLM_DOWNSTREAM_PENDULUM_H_
