// SPDX-License-Identifier: BSD-3-Clause
// Andrews' squeezing mechanism (docs/problems.md §3; the IVP Test Set problem "andrews", after
// Schiehlen 1990 and Hairer–Wanner 1996 §VII.7): seven rigid bodies in the plane, seven angles,
// six holonomic constraints (two closed loops), no gravity, driven by a constant torque mom on
// β and loaded by a spring c0 on body 3. Index 3 in the DAE sense; scleronomic.
//
//   x = q = (β, Θ, γ, Φ, δ, Ω, ε), y = q̇ likewise;  M(q) q̈ = f(q, q̇) + Cᵀλ,  0 = g(q)
//
// M, f and g at Mass, Forces and EvalP (C = ∂g/∂q and Ċy by automatic differentiation).
// Parameters: the collection's (AndrewsParameters below, SI units). The collection writes
// M q̈ = f − Gᵀλ with G = ∂g/∂q: its λ is MINUS dlm's (docs/method.md §3). Start: the
// collection's consistent q0 at rest (kAndrewsQ0), interval [0, 0.03]. References (the printed
// solution holds only 9–10 digits): the collection's q̈(0) and λ(0), the energy identity
// (Energy), self-convergence. Recommended steps: docs/problems.md §3.
#ifndef DLM_COMPARISONS_PROBLEMS_ANDREWS_H_
#define DLM_COMPARISONS_PROBLEMS_ANDREWS_H_

#include <array>

#include "dlm/autodiff_system.h"
#include "problems/problem.h"

namespace dlm {

// The collection's parameters of Andrews' mechanism, named as there: masses mᵢ [kg], moments of
// inertia Iᵢ [kg m²], lengths [m], the spring stiffness c0 [N/m] and rest length l0 [m], the
// driving torque mom [N m]; (xa, ya), (xb, yb), (xc, yc) are the fixed points A, B, C [m].
struct AndrewsParameters {
  double m1 = 0.04325, m2 = 0.00365, m3 = 0.02373, m4 = 0.00706, m5 = 0.07050, m6 = 0.00706,
         m7 = 0.05498;
  double xa = -0.06934, ya = -0.00227, xb = -0.03635, yb = 0.03273, xc = 0.014, yc = 0.072;
  double c0 = 4530.0;
  double I1 = 2.194e-6, I2 = 4.410e-7, I3 = 5.255e-6, I4 = 5.667e-7, I5 = 1.169e-5, I6 = 5.667e-7,
         I7 = 1.912e-5;
  double d = 28e-3, da = 115e-4, e = 2e-2, ea = 1421e-5, rr = 7e-3, ra = 92e-5, l0 = 7785e-5;
  double ss = 35e-3, sa = 1874e-5, sb = 1043e-5, sc = 18e-3, sd = 2e-2, ta = 2308e-5, tb = 916e-5;
  double u = 4e-2, ua = 1228e-5, ub = 449e-5, zf = 2e-2, zt = 4e-2, fa = 1421e-5, mom = 33e-3;
};

// The collection's consistent start q0 = (β, Θ, γ, Φ, δ, Ω, ε) at t = 0 (with q̇0 = 0), its
// accelerations q̈0 there and its multipliers λ0 in the COLLECTION's sign (λ0 = −λ of dlm), to
// the 30 digits given (double keeps 17).
extern const std::array<double, 7> kAndrewsQ0;
extern const std::array<double, 7> kAndrewsQddot0;
extern const std::array<double, 6> kAndrewsLambda0Collection;

// final: Evaluate computes M and B + F itself (sharing the trigonometry), so a derived class
// that overrode Mass or Forces would not be seen by the one-pass RHS (MechanicalSystem::Evaluate).
class Andrews final : public AutoDiffMechanicalSystem<Andrews> {
 public:
  // Throws Error(kIllInput) for a non-positive mass, inertia or stiffness, or non-finite mom.
  explicit Andrews(const AndrewsParameters& p = AndrewsParameters());

  // M(q), symmetric (sβ = sin β, cβΘ = cos(β + Θ), …); depends on Θ, Φ, Ω:
  //   M11 = m1 ra² + m2 (rr² − 2 da rr cosΘ + da²) + I1 + I2
  //   M12 = m2 (da² − da rr cosΘ) + I2            M22 = m2 da² + I2
  //   M33 = m3 (sa² + sb²) + I3
  //   M44 = m4 (e−ea)² + I4                       M45 = m4 ((e−ea)² + zt (e−ea) sinΦ) + I4
  //   M55 = m4 (zt² + 2 zt (e−ea) sinΦ + (e−ea)²) + m5 (ta² + tb²) + I4 + I5
  //   M66 = m6 (zf−fa)² + I6                      M67 = m6 ((zf−fa)² − u (zf−fa) sinΩ) + I6
  //   M77 = m6 ((zf−fa)² − 2 u (zf−fa) sinΩ + u²) + m7 (ua² + ub²) + I6 + I7
  void Mass(double t, ConstVectorRef x, MatrixRef M) const override;
  bool HasConstantMass() const override { return false; }
  // f(q, q̇): the torque, the spring on body 3 and the velocity-quadratic inertia terms, with
  //   xd = sd cosγ + sc sinγ + xb,  yd = sd sinγ − sc cosγ + yb,  Lsp = √((xd−xc)² + (yd−yc)²)
  //   F = −c0 (Lsp − l0)/Lsp,  Fx = F (xd−xc),  Fy = F (yd−yc):
  //   f1 = mom − m2 da rr Θ̇ (Θ̇ + 2β̇) sinΘ      f2 = m2 da rr β̇² sinΘ
  //   f3 = Fx (sc cosγ − sd sinγ) + Fy (sd cosγ + sc sinγ)
  //   f4 = m4 zt (e−ea) δ̇² cosΦ                 f5 = −m4 zt (e−ea) Φ̇ (Φ̇ + 2δ̇) cosΦ
  //   f6 = −m6 u (zf−fa) ε̇² cosΩ                f7 = m6 u (zf−fa) Ω̇ (Ω̇ + 2ε̇) cosΩ
  void Forces(double t, ConstVectorRef x, ConstVectorRef y, VectorRef f) const override;
  // M, f, P = g, C = ∂g/∂q, d = 0 and Ċq̇ in one pass over the angles: ten sines and cosines
  // (β+Θ, Φ+δ, Ω+ε by the addition formulas), shared by all of them. C and Ċq̇ are the
  // derivatives of EvalP written out (cx = rr cβ − d cβΘ, cy = rr sβ − d sβΘ):
  //   C rows 1, 2: (∂cx, −ss cγ at γ), (∂cy, −ss sγ at γ)
  //   C rows 3–6: (∂cx, −e cΦδ at Φ, −e cΦδ + zt sδ at δ), (∂cy, −e sΦδ, −e sΦδ − zt cδ),
  //               (∂cx, zf sΩε at Ω, zf sΩε − u cε at ε), (∂cy, −zf cΩε, −zf cΩε − u sε)
  //   Ċq̇: cx'' = −rr cβ β̇² + d cβΘ (β̇+Θ̇)², cy'' = −rr sβ β̇² + d sβΘ (β̇+Θ̇)², plus per row
  //        ss sγ γ̇², −ss cγ γ̇², e sΦδ (Φ̇+δ̇)² + zt cδ δ̇², −e cΦδ (Φ̇+δ̇)² + zt sδ δ̇²,
  //        zf cΩε (Ω̇+ε̇)² + u sε ε̇², zf sΩε (Ω̇+ε̇)² − u cε ε̇².
  void Evaluate(double t, ConstVectorRef x, ConstVectorRef y,
                const EvaluationOutputs& out) const override;
  // Scleronomic: d = 0.
  bool IsRheonomic() const override { return false; }
  // K = ∂(M a − f)/∂q, ∂f/∂q̇, H = Σ w_r ∂²g_r/∂q² and ∂(C q̇)/∂q from one set of sines and
  // cosines: the derivatives of the formulas of Mass, Forces and Evaluate's C, written out
  // (∂M/∂q has entries in the columns Θ, Φ, Ω only; the spring f3 = F S, S = (xd−xc) xd' +
  // (yd−yc) yd', has ∂f3/∂γ = F' S + F S' with F' = −c0 l0 S / Lsp³).
  bool HasTangents() const override { return true; }
  void EvaluateTangents(double t, ConstVectorRef x, ConstVectorRef y,
                        const TangentOutputs& out) const override;
  // P = g:
  //   g1 = rr cosβ − d cβΘ − ss sinγ − xb         g2 = rr sinβ − d sβΘ + ss cosγ − yb
  //   g3 = rr cosβ − d cβΘ − e sΦδ − zt cosδ − xa  g4 = rr sinβ − d sβΘ + e cΦδ − zt sinδ − ya
  //   g5 = rr cosβ − d cβΘ − zf cΩε − u sinε − xa  g6 = rr sinβ − d sβΘ − zf sΩε + u cosε − ya
  template <typename T>
  void EvalP(const T* q, const T&, T* P) const {
    using std::cos;
    using std::sin;
    const T& beta = q[0];
    const T& Theta = q[1];
    const T& gamma = q[2];
    const T& Phi = q[3];
    const T& delta = q[4];
    const T& Omega = q[5];
    const T& epsilon = q[6];
    const T cx = p_.rr * cos(beta) - p_.d * cos(beta + Theta);  // the joint of bodies 1 and 2
    const T cy = p_.rr * sin(beta) - p_.d * sin(beta + Theta);
    P[0] = cx - p_.ss * sin(gamma) - p_.xb;
    P[1] = cy + p_.ss * cos(gamma) - p_.yb;
    P[2] = cx - p_.e * sin(Phi + delta) - p_.zt * cos(delta) - p_.xa;
    P[3] = cy + p_.e * cos(Phi + delta) - p_.zt * sin(delta) - p_.ya;
    P[4] = cx - p_.zf * cos(Omega + epsilon) - p_.u * sin(epsilon) - p_.xa;
    P[5] = cy - p_.zf * sin(Omega + epsilon) + p_.u * cos(epsilon) - p_.ya;
  }

  // The spring length Lsp(γ) = √((xd−xc)² + (yd−yc)²).
  double SpringLength(double gamma) const;
  // E = ½ q̇ᵀM(q) q̇ + ½ c0 (Lsp − l0)²: kinetic plus spring energy. Along the exact motion
  // E(t) = E(0) + mom (β(t) − β(0)) (the torque's work; the constraint forces do none).
  double Energy(ConstVectorRef x, ConstVectorRef y) const;

  const AndrewsParameters& parameters() const { return p_; }

 private:
  AndrewsParameters p_;
};

// The registry entry "andrews".
ProblemSpec AndrewsProblem();

}  // namespace dlm

#endif  // DLM_COMPARISONS_PROBLEMS_ANDREWS_H_
