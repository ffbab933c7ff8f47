// SPDX-License-Identifier: BSD-3-Clause
// clang-format off
/// \file
/// Forward-mode dual numbers for the automatic differentiation of dlm's models
/// (autodiff_system.h): the type Dual<T, N> (value and N directional derivatives, nestable for
/// second derivatives), its arithmetic and elementary functions by the chain rule, and
/// Eigen::NumTraits for Dual so that fixed-size Eigen matrices of duals can be used inside a
/// user's constraint:
/// \code
///   dlm::Dual<double> x(2.0);
///   x.d[0] = 1.0;                     // seed: dx/dx = 1
///   dlm::Dual<double> y = x * sin(x);  // y.v = 2 sin 2, y.d[0] = sin 2 + 2 cos 2
/// \endcode
// clang-format on
#ifndef DLM_DUAL_H_
#define DLM_DUAL_H_

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <type_traits>

namespace dlm {

/// A forward-mode dual number: the value v of a function and its N directional derivatives
/// d[0..N−1], u = v + Σₖ d[k] εₖ with εₖ εₗ = 0. Arithmetic and the elementary functions below
/// propagate the derivatives by the chain rule. T is double, or itself a Dual: Dual<Dual<double>>
/// carries a second derivative (forward over forward). A Dual is a trivially copyable aggregate of
/// 1 + N values of T; it never allocates. (Eigen's unsupported AutoDiffScalar was the
/// alternative; a plain fixed-size aggregate nests for the second derivative without Eigen
/// expression types inside the derivative vector, and keeps user constraints free of
/// Eigen-specific casts.)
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
#define DLM_DUAL_COMPARISON(op)                                                 \
  template <typename T, int N>                                                  \
  inline bool operator op(const Dual<T, N>& a, const Dual<T, N>& b) {           \
    return a.v op b.v;                                                          \
  }                                                                             \
  template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0> \
  inline bool operator op(const Dual<T, N>& a, S b) {                           \
    return a.v op b;                                                            \
  }                                                                             \
  template <typename T, int N, typename S, internal::EnableIfArithmetic<S> = 0> \
  inline bool operator op(S a, const Dual<T, N>& b) {                           \
    return a op b.v;                                                            \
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

#endif  // DLM_DUAL_H_
