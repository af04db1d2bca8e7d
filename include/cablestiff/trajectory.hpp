#pragma once
/// @file trajectory.hpp
/// Desired TCP motions x_nd(t) with their first three derivatives (the jerk feeds the
/// exact linearisation, docs/control.md): the trajectory concept (TrajectoryCheck), move
/// sequences with C1 (paper), C2 (quintic) or C3 (septic) moves, also through a table of
/// points, and a trajectory from a function of time (excitation signals for frequency
/// responses: excitation.hpp). Each exposes its breakpoints (where a derivative jumps) so
/// that the integrator stops there.

#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace cablestiff {

/// x_nd and its derivatives at one instant [m, m/s, m/s^2, m/s^3].
struct Reference {
  double x = 0, dx = 0, ddx = 0, dddx = 0;
};

/// Which one-sided limit to take at a breakpoint.
enum class Side { left, right };

/// Shape of one point-to-point move, normalised s in [0, 1] -> fraction of the distance.
enum class MoveProfile {
  c1,  ///< paper: uniform acceleration for T/2, uniform deceleration for T/2 (acceleration jumps)
  c2,  ///< quintic 10s^3 - 15s^4 + 6s^5 (jerk jumps at the ends)
  c3,  ///< septic 35s^4 - 84s^5 + 70s^6 - 20s^7 (jerk continuous)
};

namespace detail {
[[noreturn]] inline void badTrajectory(const std::string& what, double got) {
  std::ostringstream os;
  os << "cablestiff: trajectory " << what << ", got " << got;
  throw std::invalid_argument(os.str());
}

/// Profile value and its first three derivatives with respect to s at s in [0, 1];
/// for c1 the side picks the acceleration at s = 1/2.
inline void profile(MoveProfile p, double s, Side side, double d[4]) {
  switch (p) {
    case MoveProfile::c1: {
      const bool first = s < 0.5 || (s == 0.5 && side == Side::left);
      if (first) {
        d[0] = 2 * s * s, d[1] = 4 * s, d[2] = 4;
      } else {
        const double u = 1 - s;
        d[0] = 1 - 2 * u * u, d[1] = 4 * u, d[2] = -4;
      }
      d[3] = 0;
      return;
    }
    case MoveProfile::c2: {
      const double s2 = s * s;
      d[0] = s2 * s * (10 - 15 * s + 6 * s2);
      d[1] = 30 * s2 * (1 - 2 * s + s2);
      d[2] = 60 * s * (1 - 3 * s + 2 * s2);
      d[3] = 60 * (1 - 6 * s + 6 * s2);
      return;
    }
    case MoveProfile::c3: {
      const double s2 = s * s, s3 = s2 * s;
      d[0] = s2 * s2 * (35 - 84 * s + 70 * s2 - 20 * s3);
      d[1] = 140 * s3 * (1 - 3 * s + 3 * s2 - s3);
      d[2] = 420 * s2 * (1 - 4 * s + 5 * s2 - 2 * s3);
      d[3] = 840 * s * (1 - 6 * s + 10 * s2 - 5 * s3);
      return;
    }
  }
}
}  // namespace detail

/// A sequence of holds and point-to-point moves, starting at rest at `start`.
/// Built with hold() and move(); evaluate() gives x_nd and its derivatives at any time.
class MoveSequence {
 public:
  /// @throws std::invalid_argument for a non-finite start.
  explicit MoveSequence(double start = 0.0) : start_(start), end_(start) {
    if (!std::isfinite(start)) detail::badTrajectory("start position must be finite", start);
  }

  /// Rests at the current position for `duration` [s] (> 0).
  MoveSequence& hold(double duration) {
    checkDuration(duration);
    segments_.push_back({t_end_, duration, end_, end_, MoveProfile::c1});
    t_end_ += duration;
    return *this;
  }

  /// Moves to `to` [m] in `duration` [s] (> 0) with the given profile.
  MoveSequence& move(double to, double duration, MoveProfile profile = MoveProfile::c1) {
    checkDuration(duration);
    if (!std::isfinite(to)) detail::badTrajectory("move target must be finite", to);
    segments_.push_back({t_end_, duration, end_, to, profile});
    t_end_ += duration;
    end_ = to;
    return *this;
  }

  /// Moves through the points (t_i [s], x_i [m]): rest at x_0 until t_0 (>= 0), then from
  /// each point to the next in t_{i+1} - t_i with the given profile (a hold where x repeats).
  /// @throws std::invalid_argument for non-increasing times, a negative t_0 or NaN.
  static MoveSequence throughPoints(const std::vector<std::pair<double, double>>& points,
                                    MoveProfile profile = MoveProfile::c1) {
    if (points.empty()) detail::badTrajectory("needs at least one point, count", 0);
    const double t0 = points.front().first;
    if (!std::isfinite(t0) || t0 < 0) detail::badTrajectory("first time must be >= 0 s and finite", t0);
    MoveSequence m(points.front().second);
    if (t0 > 0) m.hold(t0);
    for (std::size_t i = 1; i < points.size(); ++i) {
      const double dt = points[i].first - points[i - 1].first;
      if (!std::isfinite(points[i].first) || !(dt > 0)) {
        std::ostringstream os;
        os << "times must increase: point " << i << " has t = " << points[i].first
           << " s after t = " << points[i - 1].first << " s";
        detail::badTrajectory(os.str(), points[i].first);
      }
      if (points[i].second == points[i - 1].second)
        m.hold(dt);
      else
        m.move(points[i].second, dt, profile);
    }
    return m;
  }

  double duration() const { return t_end_; }

  /// The same sequence with every move's profile replaced (e.g. a C3 version of the default).
  MoveSequence withProfile(MoveProfile profile) const {
    MoveSequence m = *this;
    for (auto& s : m.segments_) s.profile = profile;
    return m;
  }

  /// x_nd and derivatives at t (at rest before 0 and after the end); at a breakpoint
  /// `side` picks the left or right limit. A time within rounding (1e-12 relative) of a
  /// breakpoint counts as the breakpoint, so that a move starting at 0.2 + 0.1 + 0.4 s
  /// starts at the sample instant 0.7 s and not one rounding error after it.
  Reference evaluate(double t, Side side = Side::right) const {
    if (std::isnan(t)) detail::badTrajectory("time must not be NaN", t);
    const bool left = side == Side::left;
    const double tol = 1e-12 * std::max(1.0, std::abs(t));
    if (segments_.empty() || t < -tol || (t <= tol && left)) return {start_, 0, 0, 0};
    if (t > t_end_ + tol || (t >= t_end_ - tol && !left)) return {end_, 0, 0, 0};
    // The last segment starting before t (left limit) or at or before t (right limit).
    auto it = left ? std::lower_bound(segments_.begin(), segments_.end(), t - tol,
                                      [](const Segment& s, double tt) { return s.t0 < tt; })
                   : std::upper_bound(segments_.begin(), segments_.end(), t + tol,
                                      [](double tt, const Segment& s) { return tt < s.t0; });
    const Segment& s = *std::prev(it);
    double u = std::clamp((t - s.t0) / s.T, 0.0, 1.0);
    if (std::abs(u - 0.5) * s.T <= tol) u = 0.5;  // the C1 mid-point
    if ((1 - u) * s.T <= tol) u = 1.0;
    if (u * s.T <= tol) u = 0.0;
    double d[4] = {0, 0, 0, 0};
    detail::profile(s.profile, u, side, d);
    const double D = s.p1 - s.p0;
    return {s.p0 + D * d[0], D * d[1] / s.T, D * d[2] / (s.T * s.T), D * d[3] / (s.T * s.T * s.T)};
  }

  /// Instants where a derivative of x_nd may jump: segment ends, and C1 mid-points.
  std::vector<double> breakpoints() const {
    std::vector<double> b;
    for (const auto& s : segments_) {
      b.push_back(s.t0);
      if (s.profile == MoveProfile::c1 && s.p0 != s.p1) b.push_back(s.t0 + s.T / 2);
    }
    if (!segments_.empty()) b.push_back(t_end_);
    return b;
  }

 private:
  struct Segment {
    double t0, T, p0, p1;
    MoveProfile profile;
  };
  static void checkDuration(double d) {
    if (!std::isfinite(d) || !(d > 0)) detail::badTrajectory("segment duration must be > 0 s and finite", d);
  }
  double start_, end_;
  double t_end_ = 0;
  std::vector<Segment> segments_;
};

/// The default tracking scenario (paper Figs. 10, 12; docs/model.md, "Scenarios"), C1 moves
/// from rest at 0: hold 0.2 s; to +1 mm in 0.1 s; hold 0.4 s; to -1 mm in 0.2 s; hold 0.4 s;
/// to 0 in 0.1 s; hold 0.3 s.
inline MoveSequence defaultMoves(MoveProfile profile = MoveProfile::c1) {
  MoveSequence m(0.0);
  m.hold(0.2).move(1e-3, 0.1, profile).hold(0.4).move(-1e-3, 0.2, profile).hold(0.4)
      .move(0.0, 0.1, profile).hold(0.3);
  return m;
}

namespace detail {
template <class T, class = void>
struct hasTrajectoryMembers : std::false_type {};
template <class T>
struct hasTrajectoryMembers<T, std::void_t<decltype(std::declval<const T&>().evaluate(0.0, Side::right)),
                                           decltype(std::declval<const T&>().breakpoints()),
                                           decltype(std::declval<const T&>().duration())>>
    : std::bool_constant<std::is_convertible_v<decltype(std::declval<const T&>().evaluate(0.0, Side::right)),
                                               Reference> &&
                         std::is_convertible_v<decltype(std::declval<const T&>().breakpoints()),
                                               std::vector<double>> &&
                         std::is_convertible_v<decltype(std::declval<const T&>().duration()), double>> {};
}  // namespace detail

/// Checks at compile time that T is a trajectory: evaluate(t, side) gives x_nd and its
/// derivatives to the jerk (a Reference; the cascade feeds velocity, acceleration and jerk
/// forward, the cart follows position and velocity, eq. 20), side picking the one-sided
/// limit at a breakpoint; breakpoints() the instants where a derivative jumps (the
/// integrator stops there); duration() [s].
template <class T>
struct TrajectoryCheck {
  static_assert(detail::hasTrajectoryMembers<T>::value,
                "cablestiff: a trajectory needs evaluate(t, side) returning Reference (x_nd to its jerk, fed "
                "forward), breakpoints() returning std::vector<double> and duration() [s]");
  static constexpr bool value = true;
};

/// A trajectory from a function of time: f(t) (or f(t, side)) returns the Reference, x_nd
/// and its first three derivatives [m, m/s, m/s^2, m/s^3], which the controller feeds
/// forward, so they must be the function's true derivatives; `breakpoints` are the
/// instants where one of them jumps (the integrator stops there).
template <class F>
class FunctionTrajectory {
 public:
  /// @throws std::invalid_argument for a duration that is not finite and >= 0, or a
  ///         breakpoint outside [0, duration].
  FunctionTrajectory(F f, double duration, std::vector<double> breakpoints = {})
      : f_(std::move(f)), duration_(duration), breakpoints_(std::move(breakpoints)) {
    static_assert(std::is_invocable_r_v<Reference, const F&, double, Side> ||
                      std::is_invocable_r_v<Reference, const F&, double>,
                  "cablestiff: a trajectory's function is called as f(t) or f(t, side) and returns Reference");
    if (!std::isfinite(duration) || duration < 0) {
      std::ostringstream os;
      os << "cablestiff: a trajectory's duration must be finite and >= 0 s, got " << duration;
      throw std::invalid_argument(os.str());
    }
    for (double b : breakpoints_)
      if (!(b >= 0 && b <= duration)) {
        std::ostringstream os;
        os << "cablestiff: a trajectory's breakpoint must lie in [0, " << duration << "] s, got " << b;
        throw std::invalid_argument(os.str());
      }
    std::sort(breakpoints_.begin(), breakpoints_.end());
  }
  Reference evaluate(double t, Side side = Side::right) const {
    if constexpr (std::is_invocable_r_v<Reference, const F&, double, Side>) {
      return f_(t, side);
    } else {
      (void)side;
      return f_(t);
    }
  }
  std::vector<double> breakpoints() const { return breakpoints_; }
  double duration() const { return duration_; }

 private:
  F f_;
  double duration_;
  std::vector<double> breakpoints_;
};

/// A trajectory of `duration` [s] from the function f (see FunctionTrajectory), e.g.
///   trajectoryOf([](double t) { return Reference{a * sin(w t), a w cos(w t), ...}; }, 2.0)
template <class F>
FunctionTrajectory<F> trajectoryOf(F f, double duration, std::vector<double> breakpoints = {}) {
  return FunctionTrajectory<F>(std::move(f), duration, std::move(breakpoints));
}

/// A non-owning, type-erased view of any trajectory (TrajectoryCheck): the simulation code
/// is compiled once for all of them. The viewed trajectory must outlive the view.
class TrajectoryRef {
 public:
  template <class Traj, std::enable_if_t<!std::is_same_v<Traj, TrajectoryRef>, int> = 0>
  TrajectoryRef(const Traj& traj)  // NOLINT: implicit, a view of the argument
      : object_((static_cast<void>(TrajectoryCheck<Traj>::value), &traj)),  // the concept's message first
        evaluate_([](const void* o, double t, Side s) { return static_cast<const Traj*>(o)->evaluate(t, s); }),
        breakpoints_([](const void* o) { return static_cast<const Traj*>(o)->breakpoints(); }),
        duration_([](const void* o) { return static_cast<const Traj*>(o)->duration(); }) {}

  Reference evaluate(double t, Side side = Side::right) const { return evaluate_(object_, t, side); }
  std::vector<double> breakpoints() const { return breakpoints_(object_); }
  double duration() const { return duration_(object_); }

 private:
  const void* object_;
  Reference (*evaluate_)(const void*, double, Side);
  std::vector<double> (*breakpoints_)(const void*);
  double (*duration_)(const void*);
};

}  // namespace cablestiff
