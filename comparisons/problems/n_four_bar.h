// SPDX-License-Identifier: BSD-3-Clause
// IFToMM benchmark A02, the N four-bar mechanism (docs/problems.md §6), in natural
// coordinates, and its redundant variant with extra cranks. Ground pivots A_i = (i, 0),
// i = 0 … N; cranks A_i B_i and couplers B_i B_{i+1}, each a uniform rod of mass m = 1 kg and
// length 1 m; gravity g in −y.
//
//   x = (B0x, B0y, B1x, B1y, …, BNx, BNy)   (nq = 2N + 2), y likewise
//   P_i       = |B_i − A_i|² − 1,          i = 0 … N        (cranks)
//   P_{N+1+i} = |B_{i+1} − B_i|² − 1,      i = 0 … N − 1    (couplers)
//   M: consistent mass of rigid uniform rods, per axis: a crank adds m/3 at its moving end, a
//      coupler the block (m/6)[2 1; 1 2] at its two ends (banded, exact for rigid rods);
//   f: gravity as generalised forces, −m g/2 at each moving end of every rod (constant).
// With `extra` set, every coupler also carries a MASSLESS extra crank from G_i = (i + ½, 0) to
// its midpoint, P = |½(B_i + B_{i+1}) − G_i|² − ℓ² (N more rows): for ℓ = 1 it is satisfied by
// every parallelogram position, so the set is redundant and consistent (C Z Cᵀ singular
// everywhere, the motion that of A02); for ℓ ≠ 1 it contradicts the others (inconsistent).
// References: the exact parallelogram motion (ParallelogramMotion), the energy (Energy).
#ifndef DLM_COMPARISONS_PROBLEMS_N_FOUR_BAR_H_
#define DLM_COMPARISONS_PROBLEMS_N_FOUR_BAR_H_

#include "dlm/mechanical_system.h"
#include "problems/problem.h"

namespace dlm {

// The parallelogram branch of the N four-bar (one degree of freedom): B_i = A_i + (cos θ, sin θ)
// with I θ̈ = −g K cos θ, I = (N+1)/3 + N (cranks about their pivots, couplers translating),
// K = (N+1)/2 + N; with ψ = θ + π/2 a pendulum ψ̈ = −ω₀² sin ψ, ω₀² = g K / I. θ(t) through
// (θ(0), θ̇(0)), rotating (ψ = 2 am(±Ω t/2 + u₀, k), k = 2ω₀/Ω, Ω the speed at the bottom) or
// librating (sin(ψ/2) = k sn(ω₀ t + u₀, k)), with Boost.Math's Jacobi elliptic functions and
// elliptic integrals.
class ParallelogramMotion {
 public:
  // N ≥ 1 links, gravity g > 0, start angle θ₀ and rate θ̇₀ of the cranks.
  ParallelogramMotion(int links, double g, double theta0, double theta_dot0);
  // θ(t) and θ̇(t).
  void Angle(double t, double* theta, double* theta_dot) const;
  // ω₀² = g K / I.
  double omega0_squared() const { return w2_; }

 private:
  double w_, w2_, k_, K_, u0_, sign_, speed_;
  bool rotating_;
};

class NFourBar : public MechanicalSystem {
 public:
  // links = N ≥ 1, g finite; extra cranks of length `extra_length` > 0 when `extra`.
  NFourBar(int links, double g, bool extra, double extra_length);

  int nq() const override { return 2 * links_ + 2; }
  int nc() const override { return 2 * links_ + 1 + (extra_ ? links_ : 0); }
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override;
  bool HasConstantMass() const override { return true; }
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override;
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override;
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override;
  bool IsRheonomic() const override { return false; }  // d = 0
  void AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y, VectorRef a) const override;

  // The structure: C's pattern from ForEachJacobianEntry (6 nonzeros per row at most).
  bool HasSparseJacobian() const override { return true; }
  void JacobianPattern(std::vector<std::pair<std::int64_t, std::int64_t>>* entries) const override;
  void JacobianValues(double t, ConstVectorRef x, double* values) const override;
  // The banded consistent mass as a sparse pattern (the augmented sparse path).
  bool HasSparseMass() const override { return true; }
  void MassPattern(std::vector<std::pair<std::int64_t, std::int64_t>>* entries) const override;
  void MassValues(double t, ConstVectorRef x, double* values) const override;

  // Calls sink(row, col, value) for each structural nonzero of C at x, row by row.
  template <typename Sink>
  void ForEachJacobianEntry(ConstVectorRef x, Sink&& sink) const;
  // Calls sink(row, col, value) for each nonzero of M (both triangles).
  template <typename Sink>
  void ForEachMassEntry(Sink&& sink) const;

  // E = ½ yᵀ M y − fᵀ x (f constant), conserved by the exact motion.
  double Energy(ConstVectorRef x, ConstVectorRef y) const;
  // The parallelogram state B_i = (i + cos θ, sin θ), Ḃ_i = θ̇ (−sin θ, cos θ).
  void ParallelogramState(double theta, double theta_dot, VectorRef x, VectorRef y) const;

  int links() const { return links_; }
  double g() const { return g_; }

 private:
  int links_;
  double g_;
  bool extra_;
  double extra_length_;
  Vector f_;  // the constant generalised gravity forces
};

// The registry entries "n-four-bar" (A02) and "redundant-four-bar".
ProblemSpec NFourBarProblem();
ProblemSpec RedundantFourBarProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_N_FOUR_BAR_H_
