#pragma once
/// @file scalar.hpp
/// Scalar helpers shared by every templated equation: value extraction and finiteness
/// for plain floating-point types and automatic-differentiation jets, the dynamic-size
/// Eigen aliases, and the fixed-size automatic-differentiation type the library uses (no
/// heap allocation).

#include <cmath>
#include <type_traits>

#include <Eigen/Core>

#include "cablestiff/jet.hpp"

namespace cablestiff {

template <class Scalar>
using DynamicMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <class Scalar>
using DynamicVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

/// Forward-mode automatic-differentiation scalar with `N` derivative directions held in
/// a fixed-size vector, so that arithmetic on it never allocates.
template <int N>
using AutoDiff = Jet<double, N>;

/// The floating-point value of a scalar (identity for arithmetic types).
template <class Scalar, std::enable_if_t<std::is_arithmetic_v<Scalar>, int> = 0>
constexpr double value(const Scalar& s) {
  return static_cast<double>(s);
}

/// The value part of an automatic-differentiation scalar (recursively for nested ones).
template <class T, int N>
double value(const Jet<T, N>& s) {
  return value(s.value());
}

/// True when the value of `s` is neither NaN nor infinite.
template <class Scalar>
bool isFinite(const Scalar& s) {
  return std::isfinite(value(s));
}

/// True when every entry of an Eigen vector or matrix has a finite value.
template <class Derived>
bool allFinite(const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!isFinite(m(i, j))) return false;
  return true;
}

/// dst = src entry by entry, a dynamic-size vector dst resized only where its size
/// differs; any other dst (a block) must have src's size. At the few entries of a
/// mechanism's vectors GCC does not inline Eigen's general assignment, which then costs
/// several times the copy (the controller's step: 10 % of the observer).
template <class Dst, class Src>
EIGEN_ALWAYS_INLINE void copyEntries(Dst&& dst, const Src& src) {
  using D = std::decay_t<Dst>;
  if constexpr (std::is_same_v<D, Eigen::Matrix<typename D::Scalar, Eigen::Dynamic, 1>>) {
    if (dst.size() != src.size()) dst.resize(src.size());
  }
  eigen_assert(dst.size() == src.size());
  for (Eigen::Index i = 0; i < dst.size(); ++i) dst[i] = src[i];
}

}  // namespace cablestiff
