// SPDX-License-Identifier: BSD-3-Clause
// Point masses of one mass m joined by massless rods of one length l under gravity g — what the
// planar chain, the 3D chain and the net (problems.md §2) share; each of them only lists its
// rods (ForEachRod) and its start. The constraint derivatives are HAND-WRITTEN:
//
//   x = (p₀, p₁, …) with kDim coordinates per point, y likewise;  M = m I;  B = −m g e_axis
//   per point;  for rod r from point a to point b (a = −1: a fixed point at the origin):
//   P_r = |p_b − p_a|² − l²;  C: row r holds 2(p_b − p_a)ᵀ at the columns of p_b and
//   −2(p_b − p_a)ᵀ at those of p_a;  d = 0;  (Ċ y)_r = 2 |y_b − y_a|²  (y of the fixed point ≡ 0)
//
// The structure is declared (sparse pattern, M = m I as 1×1 blocks), so the sparse back ends
// apply (SparseMechanicalRhs).
#ifndef DLM_COMPARISONS_PROBLEMS_ROD_NETWORK_H_
#define DLM_COMPARISONS_PROBLEMS_ROD_NETWORK_H_

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "dlm/mechanical_system.h"

namespace dlm {

// The shared part (see the top of this file). Derived provides nq(), nc() and
// `template <typename RodFn> void ForEachRod(RodFn&& rod) const`, calling rod(r, a, b) for
// every rod r = 0 … nc−1 in constraint order (a = −1 for the fixed point; b is never fixed).
template <typename Derived, int kDim>
class RodNetwork : public MechanicalSystem {
 public:
  // m > 0, l > 0, g finite (checked by Derived); gravity along −x_{gravity_axis}.
  RodNetwork(double m, double l, double g, int gravity_axis)
      : m_(m), l_(l), g_(g), gravity_axis_(gravity_axis) {}

  // M = m I.
  void Mass(double, ConstVectorRef, MatrixRef M) const override {
    M.setIdentity();
    M *= m_;
  }
  bool HasConstantMass() const override { return true; }
  // B = −m g e_axis for every point.
  void Forces(double, ConstVectorRef, ConstVectorRef, VectorRef f) const override {
    const int points = nq() / kDim;
    for (int s = 0; s < points; ++s) {
      for (int k = 0; k < kDim; ++k) f[kDim * s + k] = k == gravity_axis_ ? -m_ * g_ : 0.0;
    }
  }
  // P_r = |p_b − p_a|² − l².
  void Constraint(double, ConstVectorRef x, VectorRef P) const override {
    derived().ForEachRod([&](int r, int a, int b) { P[r] = SquaredDifference(x, a, b) - l_ * l_; });
  }
  // The dense C (small sizes only); its nonzeros are written by ForEachJacobianEntry.
  void ConstraintJacobian(double, ConstVectorRef x, MatrixRef C) const override {
    C.setZero();
    ForEachJacobianEntry(x, [&C](int row, int col, double value) { C(row, col) = value; });
  }
  bool IsRheonomic() const override { return false; }  // d = 0
  // (Ċ y)_r = 2 |y_b − y_a|² (d = 0).
  void AccelerationTerm(double, ConstVectorRef, ConstVectorRef y, VectorRef a_out) const override {
    derived().ForEachRod([&](int r, int a, int b) { a_out[r] = 2.0 * SquaredDifference(y, a, b); });
  }

  bool HasSparseJacobian() const override { return true; }
  void JacobianPattern(std::vector<std::pair<std::int64_t, std::int64_t>>* entries) const override {
    entries->clear();
    entries->reserve(2 * kDim * static_cast<std::size_t>(nc()));
    ForEachJacobianEntry(Vector::Zero(nq()),
                         [&](int row, int col, double) { entries->emplace_back(row, col); });
  }
  void JacobianValues(double, ConstVectorRef x, double* values) const override {
    ForEachJacobianEntry(x, [&](int, int, double value) { *values++ = value; });
  }
  int MassBlockSize() const override { return 1; }
  void MassBlocks(double, ConstVectorRef, double* blocks) const override {
    std::fill(blocks, blocks + nq(), m_);
  }

  // Calls sink(row, col, value) once for each structural nonzero of C at x, rod by rod in
  // constraint order: C(r, kDim b + k) = 2e_k and, unless a is the fixed point,
  // C(r, kDim a + k) = −2e_k, with e = p_b − p_a. The one place where C's entries are defined,
  // for a dense matrix and for a sparse pattern alike (the pattern is the same for every x).
  template <typename Sink>
  void ForEachJacobianEntry(ConstVectorRef x, Sink&& sink) const {
    derived().ForEachRod([&](int r, int a, int b) {
      double e[kDim];
      for (int k = 0; k < kDim; ++k) e[k] = x[kDim * b + k] - (a >= 0 ? x[kDim * a + k] : 0.0);
      for (int k = 0; k < kDim; ++k) sink(r, kDim * b + k, 2.0 * e[k]);
      if (a >= 0) {
        for (int k = 0; k < kDim; ++k) sink(r, kDim * a + k, -2.0 * e[k]);
      }
    });
  }

  // E = ½ m |y|² + m g Σ p_axis over the points, conserved by the exact motion.
  double Energy(ConstVectorRef x, ConstVectorRef y) const {
    double height = 0.0;
    for (int s = 0; s < nq() / kDim; ++s) height += x[kDim * s + gravity_axis_];
    return 0.5 * m_ * y.squaredNorm() + m_ * g_ * height;
  }

  double m() const { return m_; }
  double l() const { return l_; }
  double g() const { return g_; }

 private:
  const Derived& derived() const { return static_cast<const Derived&>(*this); }
  // |v_b − v_a|² for the kDim coordinates of points a and b of v (v_a ≡ 0 for a = −1).
  static double SquaredDifference(ConstVectorRef v, int a, int b) {
    double sum = 0.0;
    for (int k = 0; k < kDim; ++k) {
      const double e = v[kDim * b + k] - (a >= 0 ? v[kDim * a + k] : 0.0);
      sum += e * e;
    }
    return sum;
  }

  double m_, l_, g_;
  int gravity_axis_;
};

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_ROD_NETWORK_H_
