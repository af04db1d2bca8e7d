#pragma once
/// @file mechanism/tension_distribution-inl.hpp
/// The definitions of mechanism/tension_distribution.hpp: included by that header for
/// header-only use, compiled once into cablestiff::compiled otherwise (compiled.hpp).

#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "cablestiff/mechanism/tension_distribution.hpp"
#include "cablestiff/parameters.hpp"

namespace cablestiff {

CABLESTIFF_INLINE TensionDistributor::TensionDistributor(int cables, int directions, TensionMethod method,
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
  held_ = bounds_.mean;
  gram_ = Eigen::LLT<Eigen::MatrixXd>(d_);
  G_.resize(d_, d_);
  gram_A_ = Eigen::MatrixXd::Zero(d_, N_);
  gram_free_ = Eigen::VectorXi::Zero(N_);
}

CABLESTIFF_INLINE bool TensionDistributor::factorise(const Eigen::Ref<const Eigen::MatrixXd>& A, int k) {
  if (k == gram_k_ && free_.head(k) == gram_free_.head(k) && A == gram_A_) return gram_ok_;
  detail::gramProduct(AF_, AF_, k, G_);
  gram_.compute(G_);
  gram_ok_ = gram_.info() == Eigen::Success;
  gram_A_ = A;
  gram_free_.head(k) = free_.head(k);
  gram_k_ = k;
  return gram_ok_;
}

CABLESTIFF_INLINE const Eigen::LLT<Eigen::MatrixXd>& TensionDistributor::activeGram(
    const Eigen::Ref<const Eigen::MatrixXd>& A) {
  int k = 0;
  for (int i = 0; i < N_; ++i)
    if (active_[i] == 0) free_[k] = i, AF_.col(k++) = A.col(i);
  factorise(A, k);
  return gram_;
}

CABLESTIFF_INLINE bool TensionDistributor::distribute(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                                      const Eigen::Ref<const Eigen::VectorXd>& w,
                                                      Eigen::Ref<Eigen::VectorXd> f) {
  switch (method_) {
    case TensionMethod::preload:
      state_.setZero();
      state_[bounds_.regulated] = 1;  // held at held_
      return finish(solveWith(A, w, trial_, /*held=*/true) && inside(trial_), f);
    case TensionMethod::closedForm:
      state_.setZero();
      return finish(solveWith(A, w, trial_, false) && inside(trial_), f);
    case TensionMethod::improved:
      return finish(improved(A, w) || exact(A, w), f);
  }
  return false;
}

CABLESTIFF_INLINE Eigen::VectorXd TensionDistributor::tensionsFor(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                                                  const Eigen::Ref<const Eigen::VectorXd>& w) {
  Eigen::VectorXd f(N_);
  if (distribute(A, w, f)) return f;
  throw infeasibleTensions(w, bounds_);
}

CABLESTIFF_INLINE bool TensionDistributor::finish(bool found, Eigen::Ref<Eigen::VectorXd> f) {
  if (!found) return false;
  f = trial_;
  active_ = state_;
  return true;
}

CABLESTIFF_INLINE bool TensionDistributor::inside(const Eigen::Ref<const Eigen::VectorXd>& f) const {
  const double tol = 1e-9 * bounds_.max;
  for (int i = 0; i < N_; ++i)
    if (!(f[i] >= bounds_.min - tol && f[i] <= bounds_.max + tol)) return false;
  return true;
}

CABLESTIFF_INLINE bool TensionDistributor::solveWith(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                                     const Eigen::Ref<const Eigen::VectorXd>& w,
                                                     Eigen::Ref<Eigen::VectorXd> f, bool held) {
  int k = 0;
  r_ = w;
  for (int i = 0; i < N_; ++i) {
    if (state_[i] != 0) {
      fF_[i] = fixedValue(i, held);
      r_.noalias() -= A.col(i) * fF_[i];
    } else {
      free_[k] = i;
      AF_.col(k++) = A.col(i);
      r_.noalias() -= A.col(i) * bounds_.mean;
    }
  }
  if (k < d_ || !factorise(A, k)) return false;
  y_ = r_;
  detail::solveGram(gram_, y_);
  for (int c = 0; c < k; ++c) fF_[free_[c]] = bounds_.mean + AF_.col(c).dot(y_);
  if (!fF_.allFinite()) return false;
  // A singular system passes the Cholesky test with a tiny pivot: check the balance.
  r_ = w;
  r_.noalias() -= A * fF_;
  if (!(r_.norm() <= 1e-9 * (1 + w.norm() + A.norm() * fF_.norm()))) return false;
  f = fF_;
  return true;
}

CABLESTIFF_INLINE bool TensionDistributor::improved(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                                    const Eigen::Ref<const Eigen::VectorXd>& w) {
  state_.setZero();
  for (int free = N_; free >= d_; --free) {
    if (!solveWith(A, w, trial_, false)) return false;
    int worst = -1;
    double violation = 1e-9 * bounds_.max;
    for (int i = 0; i < N_; ++i) {
      if (state_[i] != 0) continue;
      const double below = bounds_.min - trial_[i], above = trial_[i] - bounds_.max;
      if (below > violation) worst = i, violation = below;
      if (above > violation) worst = i, violation = above;
    }
    if (worst < 0) return true;
    state_[worst] = trial_[worst] < bounds_.min ? -1 : 1;
  }
  return false;
}

CABLESTIFF_INLINE bool TensionDistributor::exact(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                                 const Eigen::Ref<const Eigen::VectorXd>& w) {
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
    const double cost = (trial_.array() - bounds_.mean).matrix().squaredNorm();
    if (cost < best) best = cost, best_ = trial_, best_state_ = state_;
  }
  if (!(best < std::numeric_limits<double>::infinity())) return false;
  trial_ = best_;
  state_ = best_state_;
  return true;
}

}  // namespace cablestiff
