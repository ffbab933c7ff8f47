// The N-link chain in 3D (docs/problems.md §2, variant "chain3d"): the planar chain of chain.h with
// three coordinates per mass, so that the masses are free to leave the x₁-x₂ plane. N point
// masses m joined by massless rods of length l, the first rod-linked to a fixed pivot at the
// origin, gravity g in −x₂. A benchmark for large sparse constraint sets (up to 10⁶ links):
// construction, pattern and every evaluation are O(N); the constraint derivatives are
// HAND-WRITTEN.
//
//   x = (p₁ₓ, p₁ᵧ, p₁_z, …, p_Nₓ, p_Nᵧ, p_N_z), y likewise;  M = m I_{3N};
//   B = (0, −m g, 0, …, 0, −m g, 0)
//   Pᵢ = |pᵢ − pᵢ₋₁|² − l²,  p₀ ≡ 0            (constraint i is the rod into mass i)
//   C: row i holds 2(pᵢ − pᵢ₋₁)ᵀ at the columns of pᵢ and −2(pᵢ − pᵢ₋₁)ᵀ at those of pᵢ₋₁
//      (block-bidiagonal, so C M⁻¹ Cᵀ is tridiagonal);  d = 0;  (Ċ y)ᵢ = 2 |yᵢ − yᵢ₋₁|²
//
// Defaults N = 10, m = 1, l = 1, g = 9.81; start straight in the x₁-x₂ plane at θ₀ = π/4 from
// the downward vertical, pᵢ(0) = i l (sin θ₀, −cos θ₀, 0), with the out-of-plane velocity of a
// rigid rotation about the pivot, yᵢ(0) = (0, 0, vz0 · i/N) (tip speed vz0; consistent, since
// every rod is perpendicular to x₃). With vz0 = 0 (the default) the motion stays in the plane
// exactly (no force and no rod direction has an x₃ component) and is that of the planar chain;
// with vz0 ≠ 0 it is genuinely 3D. Reference: the energy ½ m |y|² + m g Σ pᵢᵧ is conserved.
#ifndef DLM_COMPARISONS_PROBLEMS_CHAIN3D_H_
#define DLM_COMPARISONS_PROBLEMS_CHAIN3D_H_

#include "dlm/mechanical_system.h"
#include "problems/problem.h"

namespace dlm {

class Chain3d : public MechanicalSystem {
 public:
  // links = N ≥ 1 (3N must fit an int), m > 0, l > 0, g finite. Throws Error(kIllInput)
  // otherwise.
  Chain3d(int links, double m, double l, double g);

  int nq() const override { return 3 * links_; }
  int nc() const override { return links_; }
  // M = m I.
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override;
  bool HasConstantMass() const override { return true; }
  // B = (0, −m g, 0) for every mass.
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override;
  // Pᵢ = |pᵢ − pᵢ₋₁|² − l².
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override;
  // The dense C (small N only); its nonzeros are written by ForEachJacobianEntry.
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override;
  // (Ċ y)ᵢ = 2 |yᵢ − yᵢ₋₁|², y₀ ≡ 0 (d = 0).
  void AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y, VectorRef a) const override;

  // The structure (declared once): C's pattern from ForEachJacobianEntry, M = m I as 1×1
  // blocks, so that the sparse back ends apply (SparseMechanicalRhs).
  bool HasSparseJacobian() const override { return true; }
  void JacobianPattern(
      std::vector<std::pair<std::int64_t, std::int64_t>>* entries) const override;
  void JacobianValues(double t, ConstVectorRef x, double* values) const override;
  int MassBlockSize() const override { return 1; }
  void MassBlocks(double t, ConstVectorRef x, double* blocks) const override;

  // Calls sink(row, col, value) once for each of the (6N − 3) structural nonzeros of C at x, in
  // rows i = 0 … N−1: C(i, 3i + k) = 2e_k (k = 0, 1, 2) and, for i > 0, C(i, 3i − 3 + k) = −2e_k,
  // with e = pᵢ − pᵢ₋₁. The one place where C's entries are defined, for a dense matrix and for
  // a sparse pattern alike (the pattern is the same for every x).
  template <typename Sink>
  void ForEachJacobianEntry(ConstVectorRef x, Sink&& sink) const {
    for (int i = 0; i < links_; ++i) {
      double e[3];
      for (int k = 0; k < 3; ++k) e[k] = x[3 * i + k] - (i > 0 ? x[3 * i - 3 + k] : 0.0);
      for (int k = 0; k < 3; ++k) sink(i, 3 * i + k, 2.0 * e[k]);
      if (i > 0) {
        for (int k = 0; k < 3; ++k) sink(i, 3 * i - 3 + k, -2.0 * e[k]);
      }
    }
  }

  // E = ½ m |y|² + m g Σᵢ pᵢᵧ, conserved by the exact motion.
  double Energy(ConstVectorRef x, ConstVectorRef y) const;
  // The straight start pᵢ = i l (sin θ₀, −cos θ₀, 0), 3N entries.
  Vector StraightStart(double theta0) const;
  // The start velocities yᵢ = (0, 0, vz0 · i/N), 3N entries.
  Vector OutOfPlaneVelocity(double vz0) const;

  int links() const { return links_; }
  double m() const { return m_; }
  double l() const { return l_; }
  double g() const { return g_; }

 private:
  int links_;
  double m_, l_, g_;
};

// The registry entry "chain3d".
ProblemSpec Chain3dProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_CHAIN3D_H_
