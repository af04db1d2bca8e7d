#pragma once
/// @file mechanism/tension_distribution.hpp
/// Tension distributions (docs/mechanisms.md, "Tension distribution"): the N cable
/// tensions f that give the tip a desired force w (d entries), A f = w, where column i of
/// the structure matrix A is the tip force per newton of tension in cable i (M3). Three
/// methods:
///   preload        the paper's: N = d + 1, one cable held (at `mean`, or at what
///                  setRegulatedTension() gives), the others from the balance (a
///                  square system);
///   closedForm     Pott's closed form around the mean tension (Pott, Bruckmann and
///                  Mikelsons 2009): f = f_m + A^+ (w - A f_m), A^+ = A^T (A A^T)^-1;
///   improved       Pott's improved closed form (2013): a cable that leaves
///                  [min, max] is fixed at the bound it crosses worst and the rest
///                  solved again, while more than d cables remain free; where that
///                  finds nothing, an exact search (every set of cables at their
///                  bounds, 3^N small solves) decides, so that "infeasible" is only
///                  reported where no tensions within the bounds exist.
/// A distributor holds its workspace: after construction, distribute() allocates
/// nothing and throws nothing (the controller's real-time step); tensionsFor() is the
/// throwing form for analysis.

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "cablestiff/mechanism/dynamics.hpp"

namespace cablestiff {

enum class TensionMethod { preload, closedForm, improved };

/// The tension window and the tension the distributions centre on [N].
struct TensionBounds {
  double min = 10;    ///< F_min [N]
  double max = 100;   ///< F_max [N]
  double mean = 30;   ///< f_m: the pre-load, the closed forms' centre [N]
  int regulated = -1;  ///< preload: the cable held at `mean` (0-based); -1: the last
};

/// No tensions within the bounds give the wrench: what, where and between which bounds.
class InfeasibleTensions : public std::runtime_error {
 public:
  InfeasibleTensions(const std::string& what, Eigen::VectorXd wrench, TensionBounds bounds)
      : std::runtime_error(what), wrench_(std::move(wrench)), bounds_(bounds) {}
  const Eigen::VectorXd& wrench() const { return wrench_; }  ///< [N]
  const TensionBounds& bounds() const { return bounds_; }

 private:
  Eigen::VectorXd wrench_;
  TensionBounds bounds_;
};

/// The structure matrix A (d x N) at the state `data` was last evaluated at:
/// A_ji = -g_i . e_j (M3).
template <class Scalar>
void structureMatrix(const Mechanism<Scalar>& m, const MechanismData<Scalar>& data,
                     Eigen::Ref<DynamicMatrix<detail::NonDeduced<Scalar>>> A) {
  for (int i = 0; i < data.layout.cables; ++i)
    for (int j = 0; j < data.layout.directions; ++j)
      A(j, i) = -data.cables[static_cast<std::size_t>(i)].pull.dot(m.directions[static_cast<std::size_t>(j)].axis);
}

/// Distributes wrenches over N cables for d directions with one method and window.
class TensionDistributor {
 public:
  /// @throws std::invalid_argument for d < 1, N < d + 1 (N = d + 1 for preload), bounds
  ///         not finite with 0 <= min < max and mean inside, or a regulated cable out of range.
  TensionDistributor(int cables, int directions, TensionMethod method, TensionBounds bounds = {})
      : N_(cables), d_(directions), method_(method), bounds_(bounds) {
    if (directions < 1 || cables < directions + 1) {
      std::ostringstream os;
      os << "cablestiff: a tension distribution needs N >= d + 1 cables for d >= 1 directions, got N = "
         << cables << ", d = " << directions;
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
  }

  int cables() const { return N_; }
  int directions() const { return d_; }
  TensionMethod method() const { return method_; }
  const TensionBounds& bounds() const { return bounds_; }

  /// preload: the regulated cable's tension in the balance [N] (default `mean`; a
  /// controller sets its cable's present force, as the paper's eq. 34 does).
  void setRegulatedTension(double T) { held_ = T; }

  /// How the last successful distribute() ended, per cable: 0 free (solved), -1 at
  /// F_min, +1 at F_max or (preload) the regulated cable. The answer is the closed form
  /// on the free cables with the others held: its time derivative follows from this set.
  const Eigen::VectorXi& activeSet() const { return active_; }

  /// Tensions f (N) with A f = w within the bounds, for A (d x N) and w (d) [N].
  /// @return false, f untouched, where the method finds none. No allocation, no throw.
  bool distribute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& w,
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

  /// distribute(), throwing where it finds nothing.
  /// @throws InfeasibleTensions naming the wrench and the bounds.
  Eigen::VectorXd tensionsFor(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& w) {
    Eigen::VectorXd f(N_);
    if (distribute(A, w, f)) return f;
    std::ostringstream os;
    os << "cablestiff: no cable tensions within [" << bounds_.min << ", " << bounds_.max
       << "] N give the tip force (";
    for (Eigen::Index j = 0; j < w.size(); ++j) os << (j ? ", " : "") << w[j];
    os << ") N";
    throw InfeasibleTensions(os.str(), w, bounds_);
  }

 private:
  // state_[i]: 0 free, -1 at min, +1 at max (preload: +1 means held at held_).
  double fixedValue(int i, bool held) const {
    if (held) return held_;
    return state_[i] < 0 ? bounds_.min : bounds_.max;
  }

  /// The answer in trial_ with its set in state_, if found, to f and active_.
  bool finish(bool found, Eigen::Ref<Eigen::VectorXd> f) {
    if (!found) return false;
    f = trial_;
    active_ = state_;
    return true;
  }

  bool inside(const Eigen::Ref<const Eigen::VectorXd>& f) const {
    const double tol = 1e-9 * bounds_.max;
    for (int i = 0; i < N_; ++i)
      if (!(f[i] >= bounds_.min - tol && f[i] <= bounds_.max + tol)) return false;
    return true;
  }

  /// Solves A f = w with the cables of state_ != 0 fixed and the free ones
  /// f_F = mean + A_F^T (A_F A_F^T)^-1 (w - A_fixed f_fixed - A_F mean); false where fewer
  /// than d cables are free or A_F A_F^T is singular.
  bool solveWith(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& w,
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
    if (k < d_) return false;
    G_.noalias() = AF_.leftCols(k) * AF_.leftCols(k).transpose();
    gram_.compute(G_);
    if (gram_.info() != Eigen::Success) return false;
    y_ = r_;
    gram_.solveInPlace(y_);
    for (int c = 0; c < k; ++c) fF_[free_[c]] = bounds_.mean + AF_.col(c).dot(y_);
    if (!fF_.allFinite()) return false;
    // A singular system passes the Cholesky test with a tiny pivot: check the balance.
    r_ = w;
    r_.noalias() -= A * fF_;
    if (!(r_.norm() <= 1e-9 * (1 + w.norm() + A.norm() * fF_.norm()))) return false;
    f = fF_;
    return true;
  }

  /// Pott's improved closed form; the answer in trial_, its set in state_.
  bool improved(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& w) {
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

  /// The tensions closest to the mean (2-norm) among every choice of cables at their
  /// bounds whose free cables' solution stays within them: the minimiser of the convex
  /// problem lies on one such face, so none found means none exists.
  bool exact(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& w) {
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

  int N_, d_;
  TensionMethod method_;
  TensionBounds bounds_;
  double held_ = 0;
  Eigen::VectorXi free_, state_, best_state_, active_;
  Eigen::MatrixXd AF_, G_;
  Eigen::VectorXd fF_, r_, y_, best_, trial_;
  Eigen::LLT<Eigen::MatrixXd> gram_;
};

}  // namespace cablestiff
