#pragma once
/// @file jacobian.hpp
/// Jacobians of vector functions written for any scalar, by forward-mode automatic
/// differentiation with fixed-size derivative vectors: exact to round-off, no heap
/// allocation for fixed-size inputs and outputs.

#include <algorithm>
#include <utility>

#include <Eigen/Core>

#include "cablestiff/scalar.hpp"

namespace cablestiff {

/// The automatic-differentiation scalar of the library's Jacobians: a fixed number of
/// derivative directions, whatever the size of the input, so that a function is compiled
/// for one AD type only (an input of N entries takes ceil(N / jacobianChunk) passes; see
/// docs/performance.md, "Build cost").
inline constexpr int jacobianChunk = 8;
using JacobianScalar = AutoDiff<jacobianChunk>;

/// Jacobian df/dx at x (M entries) from passes of K derivative directions each: the
/// entries first .. first + K - 1 are the variables of a pass, the others constants. M
/// and f's output length R may be Eigen::Dynamic (the sizes then the vectors').
/// @param f  callable `f(const Eigen::Matrix<AutoDiff<K>, M, 1>&) -> Eigen::Matrix<AutoDiff<K>, R,
/// 1>`
template <int K, int M, class F>
auto jacobianInPasses(F&& f, const Eigen::Matrix<double, M, 1>& x) {
  using AD = AutoDiff<K>;
  using Out = decltype(f(std::declval<const Eigen::Matrix<AD, M, 1>&>()));
  constexpr int R = Out::RowsAtCompileTime;
  const Eigen::Index m = x.size();
  Eigen::Matrix<double, R, M> J;
  for (Eigen::Index first = 0; first < m; first += K) {
    Eigen::Matrix<AD, M, 1> xa;
    xa.resize(m);
    for (Eigen::Index i = 0; i < m; ++i)
      xa[i] = i >= first && i < first + K ? AD::variable(x[i], static_cast<int>(i - first)) : AD(x[i]);
    const Out ya = f(xa);
    if (first == 0) J.resize(ya.size(), m);
    for (Eigen::Index j = first; j < std::min<Eigen::Index>(m, first + K); ++j)
      for (Eigen::Index i = 0; i < ya.size(); ++i) J(i, j) = ya[i].derivatives()[j - first];
  }
  return J;
}

/// Jacobian df/dx at x of a vector function written for any scalar, exact to round-off,
/// with JacobianScalar (each derivative is computed alone, so the result does not depend
/// on how the directions are grouped into passes).
/// @param f  callable `f(const Eigen::Matrix<S, N, 1>&) -> Eigen::Matrix<S, M, 1>` for
///           S = JacobianScalar (a generic lambda is the usual form)
template <int N, class F>
auto jacobian(F&& f, const Eigen::Matrix<double, N, 1>& x) {
  return jacobianInPasses<jacobianChunk>(std::forward<F>(f), x);
}

}  // namespace cablestiff
