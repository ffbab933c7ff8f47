// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// Models whose constraint derivatives come from automatic differentiation (forward dual numbers,
/// dual.h): write P(x,t) once, as a member template on the scalar type, and the CRTP bases
/// AutoDiffMechanicalSystem and AutoDiffFirstOrderSystem derive C = P_x, d = −P_t and Ċy − ḋ
/// from it, exact to round-off, allocating nothing after construction. The pendulum:
/// \code
///   struct MyPendulum : dlm::AutoDiffMechanicalSystem<MyPendulum> {
///     MyPendulum() : AutoDiffMechanicalSystem(/*nq=*/2, /*nc=*/1) {}
///     void Mass(double, dlm::ConstVectorRef, dlm::MatrixRef M) const override { M.setIdentity(); }
///     void Forces(double, dlm::ConstVectorRef, dlm::ConstVectorRef, dlm::VectorRef f) const
///         override { f << 0.0, -9.8; }
///     template <typename T>  // P(x,t) = x₁² + x₂² − 1, for T = double and for dual numbers
///     void EvalP(const T* x, const T& t, T* P) const { P[0] = x[0] * x[0] + x[1] * x[1] - 1.0; }
///   };
/// \endcode
// clang-format on
#ifndef DLM_AUTODIFF_SYSTEM_H_
#define DLM_AUTODIFF_SYSTEM_H_

#include <algorithm>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <utility>
#include <vector>

#include "dlm/dual.h"
#include "dlm/error.h"
#include "dlm/first_order_system.h"
#include "dlm/mechanical_system.h"

namespace dlm {

namespace internal {

/// Detects a public `template <typename T> void EvalP(const T* x, const T& t, T* P) const`.
template <class D, class = void>
struct HasEvalP : std::false_type {};
template <class D>
struct HasEvalP<D, std::void_t<decltype(std::declval<const D&>().template EvalP<double>(
                       std::declval<const double*>(), std::declval<const double&>(),
                       std::declval<double*>()))>> : std::true_type {};

/// Detects a public `template <typename T> void EvalVelocityResidual(const T* x, const T* y,
/// const T& t, T* r) const`.
template <class D, class = void>
struct HasEvalVelocityResidual : std::false_type {};
template <class D>
struct HasEvalVelocityResidual<
    D, std::void_t<decltype(std::declval<const D&>().template EvalVelocityResidual<double>(
           std::declval<const double*>(), std::declval<const double*>(),
           std::declval<const double&>(), std::declval<double*>()))>> : std::true_type {};

/// Throws Error(kIllInput) unless the sizes are non-negative.
inline void CheckAutoDiffSizes(int n, int nc, int nv, const char* what) {
  if (n < 1 || nc < 0 || nv < 0) {
    throw Error(ReturnCode::kIllInput,
                std::string(what) + ": expected n >= 1 and non-negative constraint counts; got n = " +
                    std::to_string(n) + ", nc = " + std::to_string(nc) +
                    ", nv = " + std::to_string(nv));
  }
}

/// Columns first_column … n−1 of J = ∂f/∂u at u, by forward passes that each seed K unit
/// directions; `seed` (n entries) is the dual copy of u that `eval` differentiates, `out` (rows
/// entries) its output. eval() evaluates f at `seed` into `out`; other inputs of f are held
/// constant by the caller.
template <int K, class Eval>
void JacobianByPasses(const double* u, int n, int rows, Dual<double, K>* seed,
                      Dual<double, K>* out, Eval&& eval, MatrixRef J, int first_column = 0) {
  for (int i = 0; i < n; ++i) seed[i] = Dual<double, K>(u[i]);
  for (int j0 = first_column; j0 < n; j0 += K) {
    const int width = std::min(K, n - j0);
    for (int k = 0; k < width; ++k) seed[j0 + k].d[k] = 1.0;
    for (int r = 0; r < rows; ++r) out[r] = Dual<double, K>();
    eval();
    for (int r = 0; r < rows; ++r) {
      for (int k = 0; k < width; ++k) J(r, j0 + k) = out[r].d[k];
    }
    for (int k = 0; k < width; ++k) seed[j0 + k].d[k] = 0.0;
  }
}

/// d = −∂P/∂t at (x, t) by one pass along (ẋ, ṫ) = (0, 1); `seed` (n entries) and `out` (rows
/// entries) are the dual scratch; eval(seed, t_dual, out) evaluates P.
template <class Eval>
void NegativeTimeDerivative(const double* x, int n, int rows, double t, Dual<double, 1>* seed,
                            Dual<double, 1>* out, Eval&& eval, VectorRef d) {
  for (int i = 0; i < n; ++i) seed[i] = Dual<double, 1>(x[i]);
  Dual<double, 1> t_dual(t);
  t_dual.d[0] = 1.0;
  for (int r = 0; r < rows; ++r) out[r] = Dual<double, 1>();
  eval(seed, t_dual, out);
  for (int r = 0; r < rows; ++r) d[r] = -out[r].d[0];
}

/// The holonomic terms that AutoDiffMechanicalSystem and AutoDiffFirstOrderSystem share, for a
/// model with EvalP (nothing otherwise): P(x,t) in double (zeroed first); C = ∂P/∂x by
/// JacobianByPasses over the n entries of x; d = −∂P/∂t by NegativeTimeDerivative. `seed` (n
/// entries) and `out` (nc entries) are the caller's dual scratch.
template <class Model>
void HolonomicConstraint(const Model& m, int nc, double t, ConstVectorRef x, VectorRef P) {
  if constexpr (HasEvalP<Model>::value) {
    P.setZero();
    if (nc > 0) m.EvalP(x.data(), t, P.data());
  }
}

template <int K, class Model>
void HolonomicJacobian(const Model& m, int n, int nc, double t, ConstVectorRef x,
                       Dual<double, K>* seed, Dual<double, K>* out, MatrixRef C) {
  if constexpr (HasEvalP<Model>::value) {
    if (nc == 0) return;
    const Dual<double, K> t_dual(t);
    JacobianByPasses(
        x.data(), n, nc, seed, out, [&] { m.EvalP(seed, t_dual, out); }, C);
  }
}

template <class Model>
void HolonomicTimeTerm(const Model& m, int n, int nc, double t, ConstVectorRef x,
                       Dual<double, 1>* seed, Dual<double, 1>* out, VectorRef d) {
  if constexpr (HasEvalP<Model>::value) {
    if (nc == 0) return;
    NegativeTimeDerivative(
        x.data(), n, nc, t, seed, out,
        [&](const Dual<double, 1>* xs, const Dual<double, 1>& ts, Dual<double, 1>* P) {
          m.EvalP(xs, ts, P);
        },
        d);
  }
}

}  // namespace internal

/// A MechanicalSystem whose constraint derivatives are derived by automatic differentiation
/// (CRTP: `class M : public AutoDiffMechanicalSystem<M>`). Derived provides Mass and Forces (and
/// HasConstantMass) as for any MechanicalSystem, and, as public const member templates,
/// \verbatim
///   template <typename T> void EvalP(const T* x, const T& t, T* P) const;
///       P(x,t): x has nq entries, P has nc (zeroed before the call). Required when nc > 0.
///   template <typename T> void EvalVelocityResidual(const T* x, const T* y, const T& t, T* r)
///       const;
///       r(x,y,t) = A(x,t) y − b(x,t), affine in y: nv entries (zeroed before the call).
///       Required when nv > 0.
/// \endverbatim
/// A velocity-level (nonholonomic) constraint is thus written as its residual, from which
/// A = ∂r/∂y, b = −r(x,0,t) and Ȧy − ḃ follow. Inside EvalP (and EvalVelocityResidual) use
/// `using std::sin; … sin(t)` (unqualified calls, so that argument-dependent lookup finds
/// dlm::sin for duals), mix T freely with double and int constants, and compare T values with
/// <, > as with double. Branches on values are allowed; the derivative is that of the branch
/// taken.
///
/// From them this class implements, for T = double and T = dual numbers:
///
///     Constraint              P(x,t)                        one evaluation in double
///     ConstraintJacobian      C = P_x                       ceil(nq/K) passes with Dual<double,K>
///     ConstraintTimeTerm      d = −P_t                      one pass along (ẋ,ṫ) = (0, 1)
///     AccelerationTerm        Ċy − ḋ = φ''(0),  φ(s) = P(x + s y, t + s)
///                                                           one pass with Dual<Dual<double>>
///     VelocityConstraintMatrix   A = ∂r/∂y                  ceil(nq/K) passes
///     VelocityConstraintRhs      b = −r(x, 0, t)            one evaluation in double
///     VelocityAccelerationTerm   Ȧy − ḃ = ∂r/∂x y + ∂r/∂t   one pass along (ẋ,ṫ) = (y, 1), y fixed
///
/// K (kDirections) is the number of directional derivatives one pass carries; choose K = nq when
/// nq is known at compile time to get C in a single pass.
///
/// Scratch: the dual-number buffers for these passes are mutable members, allocated once in the
/// constructor, so that every evaluation (from the first one on) allocates nothing. Consequently
/// one object must not be evaluated from two threads at the same time; give each thread its own
/// model object (models are small). A thread_local buffer was rejected: it would allocate on the
/// first call in every thread, invisibly to the zero-allocation contract, and hold memory sized
/// by the largest model for the thread's lifetime. dlm evaluates a model from one thread per run.
template <class Derived, int kDirections = 4>
class AutoDiffMechanicalSystem : public MechanicalSystem {
  static_assert(kDirections >= 1, "kDirections must be at least 1");

 public:
  /// nq positions, nc holonomic constraints (EvalP), nv velocity-level constraints
  /// (EvalVelocityResidual). Throws Error(kIllInput) for nq < 1, negative counts, or a count > 0
  /// whose member template Derived does not provide (publicly, with the signature above).
  AutoDiffMechanicalSystem(int nq, int nc, int nv = 0)
      : nq_(nq),
        nc_(nc),
        nv_(nv),
        seed_(nq),
        seed_y_(nq),
        out_(std::max(nc, nv)),
        seed1_x_(nq),
        seed1_y_(nq),
        out1_(std::max(nc, nv)),
        seed2_x_(nq),
        out2_(nc),
        seed_pass_(nq),
        out_pass_(nc),
        zero_y_(nq, 0.0) {
    internal::CheckAutoDiffSizes(nq, nc, nv, "AutoDiffMechanicalSystem");
    if (nc > 0 && !internal::HasEvalP<Derived>::value) {
      throw Error(ReturnCode::kIllInput,
                  "AutoDiffMechanicalSystem: nc > 0 but the model has no public member template "
                  "'template <typename T> void EvalP(const T* x, const T& t, T* P) const'");
    }
    if (nv > 0 && !internal::HasEvalVelocityResidual<Derived>::value) {
      throw Error(ReturnCode::kIllInput,
                  "AutoDiffMechanicalSystem: nv > 0 but the model has no public member template "
                  "'template <typename T> void EvalVelocityResidual(const T* x, const T* y, "
                  "const T& t, T* r) const'");
    }
  }

  int nq() const final { return nq_; }
  int nc() const final { return nc_; }
  int nv() const final { return nv_; }

  /// P(x,t), evaluated in double.
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override {
    internal::HolonomicConstraint(derived(), nc_, t, x, P);
  }

  /// C = ∂P/∂x, by ceil(nq/K) passes with K seeded position directions each.
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override {
    internal::HolonomicJacobian(derived(), nq_, nc_, t, x, seed_.data(), out_.data(), C);
  }

  /// d = −∂P/∂t, one pass along (ẋ, ṫ) = (0, 1).
  void ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const override {
    internal::HolonomicTimeTerm(derived(), nq_, nc_, t, x, seed1_x_.data(), out1_.data(), d);
  }

  /// Ċy − ḋ = φ''(0) with φ(s) = P(x + s y, t + s): both dual levels are seeded along (y, 1),
  /// so the mixed second derivative of the nested dual is φ''. One pass for all constraints.
  void AccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                        VectorRef a) const override {
    if constexpr (internal::HasEvalP<Derived>::value) {
      if (nc_ == 0) return;
      for (int i = 0; i < nq_; ++i) seed2_x_[i] = Seeded2(x[i], y[i]);
      const Dual2 t_dual = Seeded2(t, 1.0);
      for (int r = 0; r < nc_; ++r) out2_[r] = Dual2();
      derived().EvalP(seed2_x_.data(), t_dual, out2_.data());
      for (int r = 0; r < nc_; ++r) a[r] = out2_[r].d[0].d[0];
    }
  }

  /// One pass for MechanicalRhs: M and B + F from Mass and Forces, and P, C, d = −P_t and
  /// Ċy − ḋ from ONE sweep over EvalP with Dual<Dual<double>, K + 2>: the inner level and
  /// outer direction K are seeded along (ẋ, ṫ) = (y, 1) (their mixed derivative is
  /// φ''(0) = Ċy − ḋ, as in AccelerationTerm), outer direction K + 1 along (0, 1) (−d), and
  /// outer directions 0 … K−1 along the first K coordinates (columns of C). Columns K … nq−1
  /// take further Dual<double, K> passes as in ConstraintJacobian; nq ≤ K needs no other pass.
  /// The sweep serves Derived itself: a class derived from Derived may override any member, and
  /// gets MechanicalSystem's per-quantity default, which calls them.
  void Evaluate(double t, ConstVectorRef x, ConstVectorRef y,
                const EvaluationOutputs& out) const override {
    if (typeid(*this) != typeid(Derived)) {
      MechanicalSystem::Evaluate(t, x, y, out);
      return;
    }
    const int n = nq_;
    if (out.M) this->Mass(t, x, Eigen::Map<Matrix>(out.M, n, n));
    if (out.f) this->Forces(t, x, y, Eigen::Map<Vector>(out.f, n));
    if constexpr (internal::HasEvalP<Derived>::value) {
      if (nc_ == 0) return;
      if (!out.C) {  // nothing to share: the per-quantity passes
        if (out.P) Constraint(t, x, Eigen::Map<Vector>(out.P, nc_));
        if (out.d) ConstraintTimeTerm(t, x, Eigen::Map<Vector>(out.d, nc_));
        if (out.acc) AccelerationTerm(t, x, y, Eigen::Map<Vector>(out.acc, nc_));
        return;
      }
      const int width = std::min(kDirections, n);
      for (int i = 0; i < n; ++i) {
        DualPass& s = seed_pass_[i];
        s = DualPass();
        s.v = Dual1(x[i]);
        s.v.d[0] = y[i];
        if (i < width) s.d[i] = Dual1(1.0);
        s.d[kDirections] = Dual1(y[i]);
      }
      DualPass t_dual;
      t_dual.v = Dual1(t);
      t_dual.v.d[0] = 1.0;
      t_dual.d[kDirections] = Dual1(1.0);
      t_dual.d[kDirections + 1] = Dual1(1.0);
      for (int r = 0; r < nc_; ++r) out_pass_[r] = DualPass();
      derived().EvalP(seed_pass_.data(), t_dual, out_pass_.data());
      Eigen::Map<Matrix, 0, Eigen::OuterStride<>> C(
          out.C, nc_, n, Eigen::OuterStride<>(out.ld_C > 0 ? out.ld_C : nc_));
      for (int r = 0; r < nc_; ++r) {
        const DualPass& o = out_pass_[r];
        for (int k = 0; k < width; ++k) C(r, k) = o.d[k].v;
        if (out.P) out.P[r] = o.v.v;
        if (out.acc) out.acc[r] = o.d[kDirections].d[0];
        if (out.d) out.d[r] = -o.d[kDirections + 1].v;
      }
      if (width < n) {
        const DualK t_k(t);
        internal::JacobianByPasses(
            x.data(), n, nc_, seed_.data(), out_.data(),
            [&] { derived().EvalP(seed_.data(), t_k, out_.data()); }, C, width);
      }
    }
  }

  /// A = ∂r/∂y, by ceil(nq/K) passes with K seeded velocity directions each.
  void VelocityConstraintMatrix(double t, ConstVectorRef x, MatrixRef A) const override {
    if constexpr (internal::HasEvalVelocityResidual<Derived>::value) {
      if (nv_ == 0) return;
      for (int i = 0; i < nq_; ++i) seed_[i] = DualK(x[i]);
      const DualK t_dual(t);
      internal::JacobianByPasses(
          zero_y_.data(), nq_, nv_, seed_y_.data(), out_.data(),
          [&] { derived().EvalVelocityResidual(seed_.data(), seed_y_.data(), t_dual, out_.data()); },
          A);
    }
  }

  /// b = −r(x, 0, t), evaluated in double (r is affine in y; A does not depend on y).
  void VelocityConstraintRhs(double t, ConstVectorRef x, VectorRef b) const override {
    if constexpr (internal::HasEvalVelocityResidual<Derived>::value) {
      if (nv_ == 0) return;
      b.setZero();
      derived().EvalVelocityResidual(x.data(), zero_y_.data(), t, b.data());
      b = -b;
    }
  }

  /// Ȧy − ḃ = d/ds r(x + s y, y, t + s) at s = 0: one pass along (ẋ, ṫ) = (y, 1), y held fixed.
  void VelocityAccelerationTerm(double t, ConstVectorRef x, ConstVectorRef y,
                                VectorRef a) const override {
    if constexpr (internal::HasEvalVelocityResidual<Derived>::value) {
      if (nv_ == 0) return;
      for (int i = 0; i < nq_; ++i) {
        seed1_x_[i] = Dual1(x[i]);
        seed1_x_[i].d[0] = y[i];
        seed1_y_[i] = Dual1(y[i]);
      }
      Dual1 t_dual(t);
      t_dual.d[0] = 1.0;
      for (int r = 0; r < nv_; ++r) out1_[r] = Dual1();
      derived().EvalVelocityResidual(seed1_x_.data(), seed1_y_.data(), t_dual, out1_.data());
      for (int r = 0; r < nv_; ++r) a[r] = out1_[r].d[0];
    }
  }

 private:
  using DualK = Dual<double, kDirections>;
  using Dual1 = Dual<double, 1>;
  using Dual2 = Dual<Dual1, 1>;
  using DualPass = Dual<Dual1, kDirections + 2>;  ///< Evaluate's one sweep

  /// The nested dual u + w ε₁ + w ε₂ (+ 0 ε₁ε₂): value u, both first derivatives w.
  static Dual2 Seeded2(double u, double w) {
    Dual1 inner(u);
    inner.d[0] = w;
    Dual2 r(inner);
    r.d[0] = Dual1(w);
    return r;
  }

  const Derived& derived() const { return static_cast<const Derived&>(*this); }

  int nq_, nc_, nv_;
  /// Scratch, sized in the constructor (see the class comment on threads).
  mutable std::vector<DualK> seed_;    ///< x (or, for A, x held constant), nq
  mutable std::vector<DualK> seed_y_;  ///< y seeded for A, nq
  mutable std::vector<DualK> out_;     ///< P or r, max(nc, nv)
  mutable std::vector<Dual1> seed1_x_, seed1_y_, out1_;
  mutable std::vector<Dual2> seed2_x_, out2_;
  mutable std::vector<DualPass> seed_pass_, out_pass_;  ///< Evaluate: nq, nc
  std::vector<double> zero_y_;  ///< y = 0 for b = −r(x, 0, t)
};

/// A FirstOrderSystem whose C = P_x and d = −P_t are derived by automatic differentiation (CRTP).
/// Derived provides LeadingMatrix and Forces (and HasConstantLeadingMatrix), and the public const
/// member template
/// \verbatim
///   template <typename T> void EvalP(const T* x, const T& t, T* P) const;   // P(x,t), nc entries
/// \endverbatim
/// C takes ceil(nx/K) passes with Dual<double,K>, d one pass along (ẋ,ṫ) = (0, 1). Scratch as in
/// AutoDiffMechanicalSystem: allocated once in the constructor; one object must not be evaluated
/// from two threads at once.
template <class Derived, int kDirections = 4>
class AutoDiffFirstOrderSystem : public FirstOrderSystem {
  static_assert(kDirections >= 1, "kDirections must be at least 1");

 public:
  /// nx states, nc constraints. Throws Error(kIllInput) for nx < 1, nc < 0, or nc > 0 without a
  /// public EvalP member template.
  AutoDiffFirstOrderSystem(int nx, int nc)
      : nx_(nx), nc_(nc), seed_(nx), out_(nc), seed1_(nx), out1_(nc) {
    internal::CheckAutoDiffSizes(nx, nc, 0, "AutoDiffFirstOrderSystem");
    if (nc > 0 && !internal::HasEvalP<Derived>::value) {
      throw Error(ReturnCode::kIllInput,
                  "AutoDiffFirstOrderSystem: nc > 0 but the model has no public member template "
                  "'template <typename T> void EvalP(const T* x, const T& t, T* P) const'");
    }
  }

  int nx() const final { return nx_; }
  int nc() const final { return nc_; }

  /// P(x,t), evaluated in double.
  void Constraint(double t, ConstVectorRef x, VectorRef P) const override {
    internal::HolonomicConstraint(derived(), nc_, t, x, P);
  }

  /// C = ∂P/∂x, by ceil(nx/K) passes.
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override {
    internal::HolonomicJacobian(derived(), nx_, nc_, t, x, seed_.data(), out_.data(), C);
  }

  /// d = −∂P/∂t, one pass along (ẋ, ṫ) = (0, 1).
  void ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const override {
    internal::HolonomicTimeTerm(derived(), nx_, nc_, t, x, seed1_.data(), out1_.data(), d);
  }

 private:
  using DualK = Dual<double, kDirections>;
  using Dual1 = Dual<double, 1>;

  const Derived& derived() const { return static_cast<const Derived&>(*this); }

  int nx_, nc_;
  mutable std::vector<DualK> seed_, out_;
  mutable std::vector<Dual1> seed1_, out1_;
};

}  // namespace dlm

#endif  // DLM_AUTODIFF_SYSTEM_H_
