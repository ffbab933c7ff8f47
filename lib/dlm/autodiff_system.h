/// \file
/// Models whose constraint derivatives are computed by automatic differentiation: the user writes
/// the holonomic constraint P(x,t) once, as a member template on the scalar type, and dlm derives
/// C = P_x, d = −P_t and Ċy − ḋ from it (docs/method.md §1, §3) by forward dual numbers, exactly
/// to round-off and without finite differences. A velocity-level (nonholonomic) constraint is
/// written as its residual r(x,y,t) = A(x,t) y − b(x,t), from which A = ∂r/∂y, b = −r(x,0,t) and
/// Ȧy − ḃ follow. The file defines the dual number type Dual<T, N> (value and N directional
/// derivatives, nestable for second derivatives), the CRTP bases AutoDiffMechanicalSystem and
/// AutoDiffFirstOrderSystem, and Eigen::NumTraits for Dual so that fixed-size Eigen matrices of
/// duals can be used inside a user's constraint. Every derivative evaluation works in scratch
/// storage that is allocated once, in the constructor: the RHS hot path allocates nothing.
/// (Eigen's unsupported AutoDiffScalar was the alternative; a plain fixed-size aggregate nests
/// for the second derivative without Eigen expression types inside the derivative vector, and
/// keeps user constraints free of Eigen-specific casts.)
///
/// A user model (the pendulum of docs/method.md §5):
/// \code
///   class MyPendulum : public dlm::AutoDiffMechanicalSystem<MyPendulum> {
///    public:
///     MyPendulum() : AutoDiffMechanicalSystem(/*nq=*/2, /*nc=*/1) {}
///     void Mass(double, dlm::ConstVectorRef, dlm::MatrixRef M) const override { M.setIdentity(); }
///     void Forces(double, dlm::ConstVectorRef, dlm::ConstVectorRef, dlm::VectorRef f) const
///         override { f << 0.0, -9.8; }
///     // P(x,t) = x₁² + x₂² − 1, for T = double and for dual numbers.
///     template <typename T>
///     void EvalP(const T* x, const T& t, T* P) const { P[0] = x[0] * x[0] + x[1] * x[1] - 1.0; }
///   };
/// \endcode
///
/// Inside EvalP use `using std::sin; … sin(t)` (unqualified calls, so that argument-dependent
/// lookup finds dlm::sin for duals), mix T freely with double and int constants, and compare T
/// values with <, > as with double. Branches on values are allowed; the derivative is that of the
/// branch taken.
#ifndef DLM_AUTODIFF_SYSTEM_H_
#define DLM_AUTODIFF_SYSTEM_H_

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "dlm/error.h"
#include "dlm/first_order_system.h"
#include "dlm/mechanical_system.h"

namespace dlm {

/// A forward-mode dual number: the value v of a function and its N directional derivatives
/// d[0..N−1], u = v + Σₖ d[k] εₖ with εₖ εₗ = 0. Arithmetic and the elementary functions below
/// propagate the derivatives by the chain rule. T is double, or itself a Dual: Dual<Dual<double>>
/// carries a second derivative (forward over forward). A Dual is a trivially copyable aggregate of
/// 1 + N values of T; it never allocates.
template <typename T, int N = 1>
struct Dual {
  static_assert(N >= 1, "a Dual carries at least one derivative");

  /// The constant 0.
  Dual() : v(), d() {}
  /// Uninitialised derivatives (value and derivatives to be written by the caller); for the
  /// arithmetic below, which overwrites every member.
  struct Uninitialized {};
  /// A dual left uninitialised, for the caller to write every member (see Uninitialized).
  explicit Dual(Uninitialized) {}
  /// The constant `value` (all derivatives zero); implicit, so that T x = 1.5 and x * 2 work.
  template <typename S, typename = std::enable_if_t<std::is_arithmetic<S>::value>>
  Dual(S value) : v(static_cast<double>(value)), d() {}  // NOLINT(runtime/explicit)
  /// The constant `value` of the inner type (for nested duals).
  template <typename U = T, typename = std::enable_if_t<!std::is_arithmetic<U>::value>>
  explicit Dual(const T& value) : v(value), d() {}

  T v;     ///< Value.
  T d[N];  ///< Directional derivatives.
};

/// True for Dual<T, N>.
template <typename T>
struct IsDual : std::false_type {};
template <typename T, int N>
struct IsDual<Dual<T, N>> : std::true_type {};

namespace internal {

/// True for the plain numbers (int, double, ...) that mix with a Dual as constants.
template <typename S>
using EnableIfArithmetic = std::enable_if_t<std::is_arithmetic<S>::value, int>;

/// The dual f(a) with f(a.v) = value and f'(a.v) = slope: d[k] = slope · a.d[k].
template <typename T, int N>
inline Dual<T, N> Chain(const Dual<T, N>& a, const T& value, const T& slope) {
  Dual<T, N> r{typename Dual<T, N>::Uninitialized()};
  r.v = value;
  for (int k = 0; k < N; ++k) r.d[k] = slope * a.d[k];
  return r;
}

}  // namespace internal

/// Unary signs.
///@{
template <typename T, int N>
inline Dual<T, N> operator+(const Dual<T, N>& a) {
  return a;
}
template <typename T, int N>
inline Dual<T, N> operator-(const Dual<T, N>& a) {
  Dual<T, N> r{typename Dual<T, N>::Uninitialized()};
  r.v = -a.v;
  for (int k = 0; k < N; ++k) r.d[k] = -a.d[k];
  return r;
}
///@}

/// Compound assignment; (a b)' = a' b + a b', (a / b)' = (a' − (a/b) b') / b.
///@{
template <typename T, int N>
inline Dual<T, N>& operator+=(Dual<T, N>& a, const Dual<T, N>& b) {
  a.v += b.v;
  for (int k = 0; k < N; ++k) a.d[k] += b.d[k];
  return a;
}
template <typename T, int N>
inline Dual<T, N>& operator-=(Dual<T, N>& a, const Dual<T, N>& b) {
  a.v -= b.v;
  for (int k = 0; k < N; ++k) a.d[k] -= b.d[k];
  return a;
}
template <typename T, int N>
inline Dual<T, N>& operator*=(Dual<T, N>& a, const Dual<T, N>& b) {
  for (int k = 0; k < N; ++k) a.d[k] = a.d[k] * b.v + a.v * b.d[k];
  a.v *= b.v;
  return a;
}
template <typename T, int N>
inline Dual<T, N>& operator/=(Dual<T, N>& a, const Dual<T, N>& b) {
  a.v /= b.v;
  for (int k = 0; k < N; ++k) a.d[k] = (a.d[k] - a.v * b.d[k]) / b.v;
  return a;
}
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N>& operator+=(Dual<T, N>& a, S b) {
  a.v += b;
  return a;
}
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N>& operator-=(Dual<T, N>& a, S b) {
  a.v -= b;
  return a;
}
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N>& operator*=(Dual<T, N>& a, S b) {
  a.v *= b;
  for (int k = 0; k < N; ++k) a.d[k] *= b;
  return a;
}
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N>& operator/=(Dual<T, N>& a, S b) {
  a.v /= b;
  for (int k = 0; k < N; ++k) a.d[k] /= b;
  return a;
}
///@}

/// Binary arithmetic between duals and between a dual and a plain number. Each builds its result
/// member by member (no zero-initialisation, no copies of the operands).
///@{
template <typename T, int N>
inline Dual<T, N> operator+(const Dual<T, N>& a, const Dual<T, N>& b) {
  Dual<T, N> r{typename Dual<T, N>::Uninitialized()};
  r.v = a.v + b.v;
  for (int k = 0; k < N; ++k) r.d[k] = a.d[k] + b.d[k];
  return r;
}
template <typename T, int N>
inline Dual<T, N> operator-(const Dual<T, N>& a, const Dual<T, N>& b) {
  Dual<T, N> r{typename Dual<T, N>::Uninitialized()};
  r.v = a.v - b.v;
  for (int k = 0; k < N; ++k) r.d[k] = a.d[k] - b.d[k];
  return r;
}
/// (a b)' = a' b + a b'.
template <typename T, int N>
inline Dual<T, N> operator*(const Dual<T, N>& a, const Dual<T, N>& b) {
  Dual<T, N> r{typename Dual<T, N>::Uninitialized()};
  r.v = a.v * b.v;
  for (int k = 0; k < N; ++k) r.d[k] = a.d[k] * b.v + a.v * b.d[k];
  return r;
}
/// (a / b)' = (a' − (a/b) b') / b.
template <typename T, int N>
inline Dual<T, N> operator/(const Dual<T, N>& a, const Dual<T, N>& b) {
  Dual<T, N> r{typename Dual<T, N>::Uninitialized()};
  r.v = a.v / b.v;
  const T inverse = 1.0 / b.v;
  for (int k = 0; k < N; ++k) r.d[k] = (a.d[k] - r.v * b.d[k]) * inverse;
  return r;
}
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N> operator+(const Dual<T, N>& a, S b) {
  Dual<T, N> r = a;
  r.v += b;
  return r;
}
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N> operator+(S a, const Dual<T, N>& b) {
  return b + a;
}
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N> operator-(const Dual<T, N>& a, S b) {
  Dual<T, N> r = a;
  r.v -= b;
  return r;
}
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N> operator-(S a, const Dual<T, N>& b) {
  Dual<T, N> r{typename Dual<T, N>::Uninitialized()};
  r.v = a - b.v;
  for (int k = 0; k < N; ++k) r.d[k] = -b.d[k];
  return r;
}
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N> operator*(const Dual<T, N>& a, S b) {
  Dual<T, N> r{typename Dual<T, N>::Uninitialized()};
  r.v = a.v * b;
  for (int k = 0; k < N; ++k) r.d[k] = a.d[k] * b;
  return r;
}
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N> operator*(S a, const Dual<T, N>& b) {
  return b * a;
}
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N> operator/(const Dual<T, N>& a, S b) {
  Dual<T, N> r{typename Dual<T, N>::Uninitialized()};
  r.v = a.v / b;
  for (int k = 0; k < N; ++k) r.d[k] = a.d[k] / b;
  return r;
}
/// a / b for a plain a: (a / b)' = −(a / b) b' / b.
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N> operator/(S a, const Dual<T, N>& b) {
  Dual<T, N> r{typename Dual<T, N>::Uninitialized()};
  r.v = a / b.v;
  const T slope = -r.v / b.v;
  for (int k = 0; k < N; ++k) r.d[k] = slope * b.d[k];
  return r;
}
///@}

/// Comparisons look at the values only (so that branches in a user's P work as for double).
#define DLM_DUAL_COMPARISON(op)                                                   \
  template <typename T, int N>                                                    \
  inline bool operator op(const Dual<T, N>& a, const Dual<T, N>& b) {             \
    return a.v op b.v;                                                            \
  }                                                                               \
  template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>   \
  inline bool operator op(const Dual<T, N>& a, S b) {                             \
    return a.v op b;                                                              \
  }                                                                               \
  template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>   \
  inline bool operator op(S a, const Dual<T, N>& b) {                             \
    return a op b.v;                                                              \
  }
DLM_DUAL_COMPARISON(==)
DLM_DUAL_COMPARISON(!=)
DLM_DUAL_COMPARISON(<)
DLM_DUAL_COMPARISON(<=)
DLM_DUAL_COMPARISON(>)
DLM_DUAL_COMPARISON(>=)
#undef DLM_DUAL_COMPARISON

/// Elementary functions, each f(a) = f(a.v) + f'(a.v) a.d ε. Found by argument-dependent lookup,
/// so user code calls them unqualified after `using std::sin;` etc.
///@{
template <typename T, int N>
inline Dual<T, N> sin(const Dual<T, N>& a) {
  using std::cos;
  using std::sin;
  return internal::Chain(a, T(sin(a.v)), T(cos(a.v)));
}
template <typename T, int N>
inline Dual<T, N> cos(const Dual<T, N>& a) {
  using std::cos;
  using std::sin;
  return internal::Chain(a, T(cos(a.v)), T(-sin(a.v)));
}
/// tan' = 1 + tan².
template <typename T, int N>
inline Dual<T, N> tan(const Dual<T, N>& a) {
  using std::tan;
  const T value = tan(a.v);
  return internal::Chain(a, value, T(1.0 + value * value));
}
/// asin' = 1/√(1 − a²).
template <typename T, int N>
inline Dual<T, N> asin(const Dual<T, N>& a) {
  using std::asin;
  using std::sqrt;
  return internal::Chain(a, T(asin(a.v)), T(1.0 / sqrt(1.0 - a.v * a.v)));
}
/// acos' = −1/√(1 − a²).
template <typename T, int N>
inline Dual<T, N> acos(const Dual<T, N>& a) {
  using std::acos;
  using std::sqrt;
  return internal::Chain(a, T(acos(a.v)), T(-1.0 / sqrt(1.0 - a.v * a.v)));
}
/// atan' = 1/(1 + a²).
template <typename T, int N>
inline Dual<T, N> atan(const Dual<T, N>& a) {
  using std::atan;
  return internal::Chain(a, T(atan(a.v)), T(1.0 / (1.0 + a.v * a.v)));
}
template <typename T, int N>
inline Dual<T, N> exp(const Dual<T, N>& a) {
  using std::exp;
  const T value = exp(a.v);
  return internal::Chain(a, value, value);
}
template <typename T, int N>
inline Dual<T, N> log(const Dual<T, N>& a) {
  using std::log;
  return internal::Chain(a, T(log(a.v)), T(1.0 / a.v));
}
/// √a, with (√a)' = 1/(2√a) (infinite at a = 0).
template <typename T, int N>
inline Dual<T, N> sqrt(const Dual<T, N>& a) {
  using std::sqrt;
  const T value = sqrt(a.v);
  return internal::Chain(a, value, T(0.5 / value));
}
template <typename T, int N>
inline Dual<T, N> sinh(const Dual<T, N>& a) {
  using std::cosh;
  using std::sinh;
  return internal::Chain(a, T(sinh(a.v)), T(cosh(a.v)));
}
template <typename T, int N>
inline Dual<T, N> cosh(const Dual<T, N>& a) {
  using std::cosh;
  using std::sinh;
  return internal::Chain(a, T(cosh(a.v)), T(sinh(a.v)));
}
/// tanh' = 1 − tanh².
template <typename T, int N>
inline Dual<T, N> tanh(const Dual<T, N>& a) {
  using std::tanh;
  const T value = tanh(a.v);
  return internal::Chain(a, value, T(1.0 - value * value));
}
/// |a|, with derivative sign(a) a' (taken as +a' at a = 0).
template <typename T, int N>
inline Dual<T, N> abs(const Dual<T, N>& a) {
  return a < 0.0 ? -a : a;
}
template <typename T, int N>
inline Dual<T, N> fabs(const Dual<T, N>& a) {
  return abs(a);
}
/// a^p for a constant exponent: (a^p)' = p a^(p−1) a'.
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N> pow(const Dual<T, N>& a, S p) {
  using std::pow;
  const double q = static_cast<double>(p);
  return internal::Chain(a, T(pow(a.v, q)), T(q * pow(a.v, q - 1.0)));
}
/// c^b for a constant base c > 0: (c^b)' = log(c) c^b b'.
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N> pow(S c, const Dual<T, N>& b) {
  using std::log;
  using std::pow;
  const T value = pow(static_cast<double>(c), b.v);
  return internal::Chain(b, value, T(std::log(static_cast<double>(c)) * value));
}
/// a^b = exp(b log a), for a > 0.
template <typename T, int N>
inline Dual<T, N> pow(const Dual<T, N>& a, const Dual<T, N>& b) {
  return exp(b * log(a));
}
/// atan2(a, b), the angle of the point (b, a): derivative (b a' − a b') / (a² + b²).
template <typename T, int N>
inline Dual<T, N> atan2(const Dual<T, N>& a, const Dual<T, N>& b) {
  using std::atan2;
  Dual<T, N> r;
  r.v = atan2(a.v, b.v);
  const T denominator = a.v * a.v + b.v * b.v;
  for (int k = 0; k < N; ++k) r.d[k] = (b.v * a.d[k] - a.v * b.d[k]) / denominator;
  return r;
}
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N> atan2(const Dual<T, N>& a, S b) {
  return atan2(a, Dual<T, N>(b));
}
template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0>
inline Dual<T, N> atan2(S a, const Dual<T, N>& b) {
  return atan2(Dual<T, N>(a), b);
}
/// √(a² + b²), derivative (a a' + b b') / √(a² + b²).
template <typename T, int N>
inline Dual<T, N> hypot(const Dual<T, N>& a, const Dual<T, N>& b) {
  return sqrt(a * a + b * b);
}
///@}

/// Finiteness of the value and of every derivative.
template <typename T, int N>
inline bool isfinite(const Dual<T, N>& a) {
  using std::isfinite;
  if (!isfinite(a.v)) return false;
  for (int k = 0; k < N; ++k) {
    if (!isfinite(a.d[k])) return false;
  }
  return true;
}

/// The innermost double value of a (possibly nested) dual, or the double itself.
///@{
inline double ValueOf(double a) { return a; }
template <typename T, int N>
inline double ValueOf(const Dual<T, N>& a) {
  return ValueOf(a.v);
}
///@}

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

/// J = ∂f/∂u at u, by ceil(n/K) forward passes that each seed K unit directions; `seed` (n
/// entries) is the dual copy of u that `eval` differentiates, `out` (rows entries) its output.
/// eval() evaluates f at `seed` into `out`; other inputs of f are held constant by the caller.
template <int K, class Eval>
void JacobianByPasses(const double* u, int n, int rows, Dual<double, K>* seed,
                      Dual<double, K>* out, Eval&& eval, MatrixRef J) {
  for (int i = 0; i < n; ++i) seed[i] = Dual<double, K>(u[i]);
  for (int j0 = 0; j0 < n; j0 += K) {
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
    if constexpr (internal::HasEvalP<Derived>::value) {
      P.setZero();
      if (nc_ > 0) derived().EvalP(x.data(), t, P.data());
    }
  }

  /// C = ∂P/∂x, by ceil(nq/K) passes with K seeded position directions each.
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override {
    if constexpr (internal::HasEvalP<Derived>::value) {
      if (nc_ == 0) return;
      const DualK t_dual(t);
      internal::JacobianByPasses(
          x.data(), nq_, nc_, seed_.data(), out_.data(),
          [&] { derived().EvalP(seed_.data(), t_dual, out_.data()); }, C);
    }
  }

  /// d = −∂P/∂t, one pass along (ẋ, ṫ) = (0, 1).
  void ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const override {
    if constexpr (internal::HasEvalP<Derived>::value) {
      if (nc_ == 0) return;
      internal::NegativeTimeDerivative(
          x.data(), nq_, nc_, t, seed1_x_.data(), out1_.data(),
          [&](const Dual1* xs, const Dual1& ts, Dual1* P) { derived().EvalP(xs, ts, P); }, d);
    }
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
    if constexpr (internal::HasEvalP<Derived>::value) {
      P.setZero();
      if (nc_ > 0) derived().EvalP(x.data(), t, P.data());
    }
  }

  /// C = ∂P/∂x, by ceil(nx/K) passes.
  void ConstraintJacobian(double t, ConstVectorRef x, MatrixRef C) const override {
    if constexpr (internal::HasEvalP<Derived>::value) {
      if (nc_ == 0) return;
      const DualK t_dual(t);
      internal::JacobianByPasses(
          x.data(), nx_, nc_, seed_.data(), out_.data(),
          [&] { derived().EvalP(seed_.data(), t_dual, out_.data()); }, C);
    }
  }

  /// d = −∂P/∂t, one pass along (ẋ, ṫ) = (0, 1).
  void ConstraintTimeTerm(double t, ConstVectorRef x, VectorRef d) const override {
    if constexpr (internal::HasEvalP<Derived>::value) {
      if (nc_ == 0) return;
      internal::NegativeTimeDerivative(
          x.data(), nx_, nc_, t, seed1_.data(), out1_.data(),
          [&](const Dual1* xs, const Dual1& ts, Dual1* P) { derived().EvalP(xs, ts, P); }, d);
    }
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

namespace Eigen {

/// Lets fixed-size Eigen matrices and maps of duals be used inside a user's EvalP
/// (Eigen::Matrix<T, 3, 1>, Eigen::Map<const Eigen::Matrix<T, 3, 1>>(x), products, dot, norm).
template <typename T, int N>
struct NumTraits<dlm::Dual<T, N>> : GenericNumTraits<dlm::Dual<T, N>> {
  using Real = dlm::Dual<T, N>;
  using NonInteger = dlm::Dual<T, N>;
  using Nested = dlm::Dual<T, N>;
  using Literal = dlm::Dual<T, N>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = (N + 1) * NumTraits<T>::ReadCost,
    AddCost = (N + 1) * NumTraits<T>::AddCost,
    MulCost = (2 * N + 1) * NumTraits<T>::MulCost,
  };
  static inline Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(1e-12); }
  static inline Real highest() { return Real(std::numeric_limits<double>::max()); }
  static inline Real lowest() { return Real(std::numeric_limits<double>::lowest()); }
  static inline int digits10() { return std::numeric_limits<double>::digits10; }
};

}  // namespace Eigen

#endif  // DLM_AUTODIFF_SYSTEM_H_
