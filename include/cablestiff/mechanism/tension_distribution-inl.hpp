#pragma once
/// @file mechanism/tension_distribution-inl.hpp
/// The definitions of mechanism/tension_distribution.hpp's class template, included by
/// that header; in the compiled mode the library holds BasicTensionDistributor<double>'s
/// and those on Jet<double, 16> (compiled.hpp).

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include <Eigen/Core>

#include "cablestiff/mechanism/tension_distribution.hpp"
#include "cablestiff/parameters.hpp"

namespace cablestiff {

template <class Scalar>
BasicTensionDistributor<Scalar>::BasicTensionDistributor(int cables, int directions, TensionMethod method,
                                                         TensionBounds bounds)
    : N_(cables), d_(directions), method_(method), bounds_(bounds) {
  if (directions < 1 || cables < directions + 1) {
    std::ostringstream os;
    os << "cablestiff: a tension distribution needs N >= d + 1 cables for d >= 1 directions, got N = " << cables
       << ", d = " << directions;
    throw std::invalid_argument(os.str());
  }
  if (method == TensionMethod::preload && cables != directions + 1) {
    std::ostringstream os;
    os << "cablestiff: the preload distribution needs N = d + 1 cables, got N = " << cables << ", d = " << directions;
    throw std::invalid_argument(os.str());
  }
  detail::requireNonNegative("min", "tension bound F_min [N]", bounds.min);
  detail::requireFinite("max", "tension bound F_max [N]", bounds.max);
  if (!(bounds.max > bounds.min)) detail::throwInvalid("max", "tension bound F_max [N]", "> F_min", bounds.max);
  detail::requireFinite("mean", "mean tension [N]", bounds.mean);
  if (!(bounds.mean >= bounds.min && bounds.mean <= bounds.max))
    detail::throwInvalid("mean", "mean tension [N]", "within [F_min, F_max]", bounds.mean);
  if (bounds_.regulated < 0) bounds_.regulated = cables - 1;
  if (bounds_.regulated >= cables) detail::throwInvalid("regulated", "regulated cable (0-based)", "< N", bounds.regulated);
  free_.resize(N_);
  AF_.resize(d_, N_);
  fF_.resize(N_);
  r_.resize(d_);
  y_.resize(d_);
  best_.resize(N_);
  trial_.resize(N_);
  state_.resize(N_);
  best_state_.resize(N_);
  active_ = Eigen::VectorXi::Zero(N_);
  held_ = Scalar(bounds_.mean);
  gram_ = GramFactor<Scalar>(d_);
  G_.resize(d_, d_);
  gram_A_ = Matrix::Zero(d_, N_);
  gram_free_ = Eigen::VectorXi::Zero(N_);
}

template <class Scalar>
bool BasicTensionDistributor<Scalar>::factorise(const Eigen::Ref<const Matrix>& A, int k) {
  // The factor is kept for double alone: a jet's derivatives may differ where its value
  // does not.
  bool same = std::is_same_v<Scalar, double> && k == gram_k_;
  for (int c = 0; same && c < k; ++c) same = free_[c] == gram_free_[c];
  for (Eigen::Index i = 0; same && i < A.cols(); ++i)
    for (Eigen::Index j = 0; same && j < A.rows(); ++j) same = A(j, i) == gram_A_(j, i);
  if (same) return gram_ok_;
  detail::gramProduct(AF_, AF_, k, G_);
  gram_ok_ = gram_.compute(G_);
  gram_A_ = A;
  gram_free_.head(k) = free_.head(k);
  gram_k_ = k;
  return gram_ok_;
}

template <class Scalar>
const GramFactor<Scalar>& BasicTensionDistributor<Scalar>::activeGram(
    const Eigen::Ref<const Matrix>& A) {
  int k = 0;
  for (int i = 0; i < N_; ++i)
    if (active_[i] == 0) free_[k] = i, AF_.col(k++) = A.col(i);
  factorise(A, k);
  return gram_;
}

template <class Scalar>
bool BasicTensionDistributor<Scalar>::distribute(const Eigen::Ref<const Matrix>& A,
                                                 const Eigen::Ref<const Vector>& w,
                                                 Eigen::Ref<Vector> f) {
  switch (method_) {
    case TensionMethod::preload:
      for (int i = 0; i < N_; ++i) state_[i] = i == bounds_.regulated;  // held at held_
      return finish(solveWith(A, w, trial_, /*held=*/true) && inside(trial_), f);
    case TensionMethod::closedForm:
      for (int i = 0; i < N_; ++i) state_[i] = 0;
      return finish(solveWith(A, w, trial_, false) && inside(trial_), f);
    case TensionMethod::improved:
      return finish(improved(A, w) || exact(A, w), f);
  }
  return false;
}

template <class Scalar>
typename BasicTensionDistributor<Scalar>::Vector BasicTensionDistributor<Scalar>::tensionsFor(
    const Eigen::Ref<const Matrix>& A, const Eigen::Ref<const Vector>& w) {
  Vector f(N_);
  if (distribute(A, w, f)) return f;
  Eigen::VectorXd wrench(d_);
  for (int j = 0; j < d_; ++j) wrench[j] = value(w[j]);
  throw infeasibleTensions(wrench, bounds_);
}

template <class Scalar>
bool BasicTensionDistributor<Scalar>::finish(bool found, Eigen::Ref<Vector> f) {
  if (!found) return false;
  f = trial_;
  active_ = state_;
  return true;
}

template <class Scalar>
bool BasicTensionDistributor<Scalar>::inside(const Eigen::Ref<const Vector>& f) const {
  const double tol = 1e-9 * bounds_.max;
  for (int i = 0; i < N_; ++i)
    if (!(value(f[i]) >= bounds_.min - tol && value(f[i]) <= bounds_.max + tol)) return false;
  return true;
}

template <class Scalar>
bool BasicTensionDistributor<Scalar>::solveWith(const Eigen::Ref<const Matrix>& A,
                                                const Eigen::Ref<const Vector>& w,
                                                Eigen::Ref<Vector> f, bool held) {
  // Plain loops at these sizes (d <= 3, N a few): Eigen's dispatch for blocks of a Ref
  // costs more than the arithmetic.
  int k = 0;
  for (int j = 0; j < d_; ++j) r_[j] = w[j];
  for (int i = 0; i < N_; ++i) {
    Scalar fi(bounds_.mean);
    if (state_[i] != 0) {
      fi = fF_[i] = fixedValue(i, held);
    } else {
      free_[k] = i;
      for (int j = 0; j < d_; ++j) AF_(j, k) = A(j, i);
      ++k;
    }
    for (int j = 0; j < d_; ++j) r_[j] -= A(j, i) * fi;
  }
  if (k < d_ || !factorise(A, k)) return false;
  y_ = r_;
  gram_.solveInPlace(y_);
  bool finite = true;
  for (int c = 0; c < k; ++c) {
    const Scalar fc = fF_[free_[c]] = bounds_.mean + AF_.col(c).dot(y_);
    finite = finite && isFinite(fc);
  }
  if (!finite) return false;
  // A singular system passes the Cholesky test with a tiny pivot: check the balance,
  // |w - A f|^2 <= 1e-18 (1 + |w|^2 + |A|^2 |f|^2) (Frobenius |A|; a regular system's
  // residual is rounding, some 1e-16 of the terms).
  double residual = 0, wn = 0, An = 0, fn = 0;
  for (int j = 0; j < d_; ++j) {
    double rj = value(w[j]);
    for (int i = 0; i < N_; ++i) {
      const double a = value(A(j, i));
      rj -= a * value(fF_[i]), An += a * a;
    }
    residual += rj * rj, wn += value(w[j]) * value(w[j]);
  }
  for (int i = 0; i < N_; ++i) fn += value(fF_[i]) * value(fF_[i]);
  if (!(residual <= 1e-18 * (1 + wn + An * fn))) return false;
  f = fF_;
  return true;
}

template <class Scalar>
bool BasicTensionDistributor<Scalar>::improved(const Eigen::Ref<const Matrix>& A, const Eigen::Ref<const Vector>& w) {
  state_.setZero();
  for (int free = N_; free >= d_; --free) {
    if (!solveWith(A, w, trial_, false)) return false;
    int worst = -1;
    double violation = 1e-9 * bounds_.max;
    for (int i = 0; i < N_; ++i) {
      if (state_[i] != 0) continue;
      const double below = bounds_.min - value(trial_[i]), above = value(trial_[i]) - bounds_.max;
      if (below > violation) worst = i, violation = below;
      if (above > violation) worst = i, violation = above;
    }
    if (worst < 0) return true;
    state_[worst] = value(trial_[worst]) < bounds_.min ? -1 : 1;
  }
  return false;
}

template <class Scalar>
bool BasicTensionDistributor<Scalar>::exact(const Eigen::Ref<const Matrix>& A, const Eigen::Ref<const Vector>& w) {
  double best = std::numeric_limits<double>::infinity();
  long combinations = 1;
  for (int i = 0; i < N_; ++i) combinations *= 3;
  for (long c = 0; c < combinations; ++c) {
    long code = c;
    int fixed = 0;
    for (int i = 0; i < N_; ++i, code /= 3) {
      state_[i] = static_cast<int>(code % 3) - 1;
      fixed += state_[i] != 0;
    }
    if (N_ - fixed < d_) continue;
    if (!solveWith(A, w, trial_, false) || !inside(trial_)) continue;
    const double cost = value((trial_.array() - Scalar(bounds_.mean)).matrix().squaredNorm());
    if (cost < best) best = cost, best_ = trial_, best_state_ = state_;
  }
  if (!(best < std::numeric_limits<double>::infinity())) return false;
  trial_ = best_;
  state_ = best_state_;
  return true;
}

}  // namespace cablestiff
