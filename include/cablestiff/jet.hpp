#pragma once
/// @file jet.hpp
/// Forward-mode automatic differentiation: `Jet<T, N>` carries a value and N partial
/// derivatives in a fixed-size vector (no heap allocation) and evaluates every operation
/// at once. Unlike an expression-template scalar it adds no new types per formula, so a
/// nested jet (a jet of jets, for second derivatives along a flow) stays cheap to compile.
/// Works as an Eigen scalar (see the NumTraits specialisation at the end).

#include <cmath>
#include <type_traits>

#include <Eigen/Core>

namespace cablestiff {

template <class T, int N>
class Jet;

template <class X>
struct IsJet : std::false_type {};
template <class T, int N>
struct IsJet<Jet<T, N>> : std::true_type {};

/// A scalar that converts to a jet's value type T (an arithmetic type or, for nested jets,
/// the inner jet), other than the jet itself.
template <class U, class T, int N>
inline constexpr bool isJetOperand = std::is_convertible_v<const U&, T> && !std::is_same_v<U, Jet<T, N>>;

template <class T, int N>
class Jet {
 public:
  using ValueType = T;
  using Derivatives = Eigen::Matrix<T, N, 1>;

  Jet() : v_(0), d_(Derivatives::Constant(T(0))) {}
  /// A constant: the value with zero derivatives.
  template <class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0>
  Jet(const U& value) : v_(value), d_(Derivatives::Constant(T(0))) {}  // NOLINT: implicit like a number
  Jet(const T& value, const Derivatives& derivatives) : v_(value), d_(derivatives) {}

  /// The independent variable number `index` (0 <= index < N) at `value`.
  static Jet variable(const T& value, int index) {
    Jet j(value);
    j.d_[index] = T(1);
    return j;
  }

  const T& value() const { return v_; }
  T& value() { return v_; }
  const Derivatives& derivatives() const { return d_; }
  Derivatives& derivatives() { return d_; }

  Jet operator-() const {
    Jet r;
    r.v_ = -v_;
    for (int i = 0; i < N; ++i) r.d_[i] = -d_[i];
    return r;
  }
  Jet operator+() const { return *this; }

  Jet& operator+=(const Jet& b) {
    v_ += b.v_;
    for (int i = 0; i < N; ++i) d_[i] += b.d_[i];
    return *this;
  }
  Jet& operator-=(const Jet& b) {
    v_ -= b.v_;
    for (int i = 0; i < N; ++i) d_[i] -= b.d_[i];
    return *this;
  }
  // (a b)' = a' b + a b'
  Jet& operator*=(const Jet& b) {
    for (int i = 0; i < N; ++i) d_[i] = d_[i] * b.v_ + v_ * b.d_[i];
    v_ *= b.v_;
    return *this;
  }
  // (a / b)' = (a' - (a / b) b') / b
  Jet& operator/=(const Jet& b) {
    const T inv = T(1) / b.v_;
    v_ *= inv;
    for (int i = 0; i < N; ++i) d_[i] = (d_[i] - v_ * b.d_[i]) * inv;
    return *this;
  }
  template <class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0>
  Jet& operator+=(const U& b) {
    v_ += T(b);
    return *this;
  }
  template <class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0>
  Jet& operator-=(const U& b) {
    v_ -= T(b);
    return *this;
  }
  template <class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0>
  Jet& operator*=(const U& b) {
    const T s(b);
    v_ *= s;
    for (int i = 0; i < N; ++i) d_[i] *= s;
    return *this;
  }
  template <class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0>
  Jet& operator/=(const U& b) {
    const T inv = T(1) / T(b);
    v_ *= inv;
    for (int i = 0; i < N; ++i) d_[i] *= inv;
    return *this;
  }

 private:
  T v_;
  Derivatives d_;
};

// Binary arithmetic: jet with jet, jet with a scalar of its value type, scalar with jet.
#define CABLESTIFF_JET_BINARY(op)                                                    \
  template <class T, int N>                                                          \
  Jet<T, N> operator op(Jet<T, N> a, const Jet<T, N>& b) {                           \
    return a op## = b;                                                               \
  }                                                                                  \
  template <class T, int N, class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0> \
  Jet<T, N> operator op(Jet<T, N> a, const U& b) {                                   \
    return a op## = b;                                                               \
  }
CABLESTIFF_JET_BINARY(+)
CABLESTIFF_JET_BINARY(-)
CABLESTIFF_JET_BINARY(*)
CABLESTIFF_JET_BINARY(/)
#undef CABLESTIFF_JET_BINARY

template <class T, int N, class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0>
Jet<T, N> operator+(const U& a, Jet<T, N> b) {
  return b += a;
}
template <class T, int N, class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0>
Jet<T, N> operator-(const U& a, const Jet<T, N>& b) {
  return -b + a;
}
template <class T, int N, class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0>
Jet<T, N> operator*(const U& a, Jet<T, N> b) {
  return b *= a;
}
template <class T, int N, class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0>
Jet<T, N> operator/(const U& a, const Jet<T, N>& b) {
  return Jet<T, N>(a) /= b;
}

// Comparisons act on the values.
#define CABLESTIFF_JET_COMPARE(op)                                                        \
  template <class T, int N>                                                               \
  bool operator op(const Jet<T, N>& a, const Jet<T, N>& b) {                              \
    return a.value() op b.value();                                                        \
  }                                                                                       \
  template <class T, int N, class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0>    \
  bool operator op(const Jet<T, N>& a, const U& b) {                                      \
    return a.value() op T(b);                                                             \
  }                                                                                       \
  template <class T, int N, class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0>    \
  bool operator op(const U& a, const Jet<T, N>& b) {                                      \
    return T(a) op b.value();                                                             \
  }
CABLESTIFF_JET_COMPARE(<)
CABLESTIFF_JET_COMPARE(<=)
CABLESTIFF_JET_COMPARE(>)
CABLESTIFF_JET_COMPARE(>=)
CABLESTIFF_JET_COMPARE(==)
CABLESTIFF_JET_COMPARE(!=)
#undef CABLESTIFF_JET_COMPARE

namespace detail {
/// f(a) with f(a.value()) = fa and f'(a.value()) = dfa: the chain rule.
template <class T, int N>
Jet<T, N> chain(const Jet<T, N>& a, const T& fa, const T& dfa) {
  typename Jet<T, N>::Derivatives d;
  for (int i = 0; i < N; ++i) d[i] = dfa * a.derivatives()[i];
  return Jet<T, N>(fa, d);
}
}  // namespace detail

// Elementary functions, found by argument-dependent lookup (`using std::sin; sin(x)`).
template <class T, int N>
Jet<T, N> sqrt(const Jet<T, N>& a) {
  using std::sqrt;
  const T s = sqrt(a.value());
  return detail::chain(a, s, T(0.5) / s);
}
template <class T, int N>
Jet<T, N> sin(const Jet<T, N>& a) {
  using std::cos;
  using std::sin;
  return detail::chain(a, sin(a.value()), cos(a.value()));
}
template <class T, int N>
Jet<T, N> cos(const Jet<T, N>& a) {
  using std::cos;
  using std::sin;
  return detail::chain(a, cos(a.value()), -sin(a.value()));
}
template <class T, int N>
Jet<T, N> exp(const Jet<T, N>& a) {
  using std::exp;
  const T e = exp(a.value());
  return detail::chain(a, e, e);
}
template <class T, int N>
Jet<T, N> log(const Jet<T, N>& a) {
  using std::log;
  return detail::chain(a, log(a.value()), T(1) / a.value());
}
template <class T, int N>
Jet<T, N> atan(const Jet<T, N>& a) {
  using std::atan;
  return detail::chain(a, atan(a.value()), T(1) / (T(1) + a.value() * a.value()));
}
/// d tanh(a) = 1 - tanh(a)^2.
template <class T, int N>
Jet<T, N> tanh(const Jet<T, N>& a) {
  using std::tanh;
  const T t = tanh(a.value());
  return detail::chain(a, t, T(1) - t * t);
}
template <class T, int N>
Jet<T, N> abs(const Jet<T, N>& a) {
  return a.value() < T(0) ? -a : a;
}
/// d atan2(y, x) = (x dy - y dx) / (x^2 + y^2).
template <class T, int N>
Jet<T, N> atan2(const Jet<T, N>& y, const Jet<T, N>& x) {
  using std::atan2;
  const T r2 = x.value() * x.value() + y.value() * y.value();
  typename Jet<T, N>::Derivatives d;
  for (int i = 0; i < N; ++i) d[i] = (x.value() * y.derivatives()[i] - y.value() * x.derivatives()[i]) / r2;
  return Jet<T, N>(atan2(y.value(), x.value()), d);
}
template <class T, int N, class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0>
Jet<T, N> atan2(const U& y, const Jet<T, N>& x) {
  return atan2(Jet<T, N>(y), x);
}
template <class T, int N, class U, std::enable_if_t<isJetOperand<U, T, N>, int> = 0>
Jet<T, N> atan2(const Jet<T, N>& y, const U& x) {
  return atan2(y, Jet<T, N>(x));
}

}  // namespace cablestiff

namespace Eigen {
/// Lets Eigen matrices hold jets.
template <class T, int N>
struct NumTraits<cablestiff::Jet<T, N>> : NumTraits<T> {
  using Real = cablestiff::Jet<T, N>;
  using NonInteger = Real;
  using Nested = Real;
  using Literal = Real;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = (N + 1) * NumTraits<T>::ReadCost,
    AddCost = (N + 1) * NumTraits<T>::AddCost,
    MulCost = (2 * N + 1) * NumTraits<T>::MulCost + N * NumTraits<T>::AddCost,
  };
  static Real epsilon() { return Real(NumTraits<T>::epsilon()); }
  static Real dummy_precision() { return Real(NumTraits<T>::dummy_precision()); }
  static Real highest() { return Real(NumTraits<T>::highest()); }
  static Real lowest() { return Real(NumTraits<T>::lowest()); }
  static int digits10() { return NumTraits<T>::digits10(); }
};
}  // namespace Eigen
