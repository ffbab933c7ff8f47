// The N-link planar chain (docs/problems.md §2): N point masses m joined by massless rods of length
// l, the first rod-linked to a fixed pivot at the origin, gravity g in −x₂. A benchmark for
// many constraints with sparse structure; its constraint derivatives are HAND-WRITTEN.
//
//   x = (p₁ₓ, p₁ᵧ, …, p_Nₓ, p_Nᵧ), y likewise;  M = m I_{2N};  B = (0, −m g, …, 0, −m g)
//   Pᵢ = |pᵢ − pᵢ₋₁|² − l²,  p₀ ≡ 0            (constraint i is the rod into mass i)
//   C: row i holds 2(pᵢ − pᵢ₋₁)ᵀ at the columns of pᵢ and −2(pᵢ − pᵢ₋₁)ᵀ at those of pᵢ₋₁
//      (block-bidiagonal, so C M⁻¹ Cᵀ is tridiagonal);  d = 0;  (Ċ y)ᵢ = 2 |yᵢ − yᵢ₋₁|²
//
// Defaults N = 10, m = 1, l = 1, g = 9.81; start straight at θ₀ = π/4 from the downward
// vertical, at rest: pᵢ(0) = i l (sin θ₀, −cos θ₀). References: the energy ½ m |y|² + m g Σ pᵢᵧ
// is conserved, and for small N the same chain in absolute link angles (minimal coordinates).
#ifndef DLM_COMPARISONS_PROBLEMS_CHAIN_H_
#define DLM_COMPARISONS_PROBLEMS_CHAIN_H_

#include "dlm/mechanical_system.h"
#include "problems/problem.h"

namespace dlm {

class Chain : public MechanicalSystem {
 public:
  // links = N ≥ 1, m > 0, l > 0, g finite. Throws Error(kIllInput) otherwise.
  Chain(int links, double m, double l, double g);

  int nq() const override { return 2 * links_; }
  int nc() const override { return links_; }
  // M = m I.
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override;
  bool HasConstantMass() const override { return true; }
  // B = (0, −m g) for every mass.
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override;
  // Pᵢ = |pᵢ − pᵢ₋₁|² − l².
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override;
  // The dense C; its nonzeros are written by ForEachJacobianEntry.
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

  // Calls sink(row, col, value) once for each of the (4N − 2) structural nonzeros of C at x, in
  // rows i = 0 … N−1: C(i, 2i) = 2eₓ, C(i, 2i+1) = 2eᵧ and, for i > 0, C(i, 2i−2) = −2eₓ,
  // C(i, 2i−1) = −2eᵧ with e = pᵢ − pᵢ₋₁. The one place where C's entries are defined, for a dense
  // matrix and for a sparse pattern alike (the pattern is the same for every x).
  template <typename Sink>
  void ForEachJacobianEntry(ConstVectorRef x, Sink&& sink) const {
    for (int i = 0; i < links_; ++i) {
      const double ex = x[2 * i] - (i > 0 ? x[2 * i - 2] : 0.0);
      const double ey = x[2 * i + 1] - (i > 0 ? x[2 * i - 1] : 0.0);
      sink(i, 2 * i, 2.0 * ex);
      sink(i, 2 * i + 1, 2.0 * ey);
      if (i > 0) {
        sink(i, 2 * i - 2, -2.0 * ex);
        sink(i, 2 * i - 1, -2.0 * ey);
      }
    }
  }

  // E = ½ m |y|² + m g Σᵢ pᵢᵧ, conserved by the exact motion.
  double Energy(ConstVectorRef x, ConstVectorRef y) const;
  // The straight start pᵢ = i l (sin θ₀, −cos θ₀), 2N entries.
  Vector StraightStart(double theta0) const;

  int links() const { return links_; }
  double m() const { return m_; }
  double l() const { return l_; }
  double g() const { return g_; }

 private:
  int links_;
  double m_, l_, g_;
};

// The registry entry "chain".
ProblemSpec ChainProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_CHAIN_H_
