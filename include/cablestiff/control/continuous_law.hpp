#pragma once
/// @file control/continuous_law.hpp
/// A continuous control law of one's own and the loop it closes with the plant
/// (docs/control.md, "Your own continuous law"): the law's states (filters, integrators,
/// an observer's estimate) integrated with the plant, the law fed the exact measurement.
/// Its right-hand side is templated on the scalar, so that the loop is linearised exactly
/// (analysis/law_linearization.hpp) and integrated by simulate() (sim/closed_loop.hpp).
/// Needs only Eigen.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "cablestiff/control/cascade.hpp"
#include "cablestiff/disturbance.hpp"
#include "cablestiff/jet.hpp"
#include "cablestiff/plant.hpp"
#include "cablestiff/systems.hpp"
#include "cablestiff/trajectory.hpp"

namespace cablestiff {

/// What a law commands the drives: currents [A] in torque mode, the servos' motion
/// (angles [rad] and rates [rad/s]) in position mode.
template <DriveMode Mode, class S>
using LawCommand = std::conditional_t<Mode == DriveMode::torque, DriveCurrents<S>, DriveMotion<S>>;

/// The exact measurement a law gets: torque mode (phi1, phi2, x_n), position mode x_n.
template <DriveMode Mode, class S>
using LawMeasurement = Eigen::Matrix<S, Mode == DriveMode::torque ? 3 : 1, 1>;

namespace detail {
// Static members `mode` and `size` (a data member of that name, as LoopSettings::mode, is
// not one: its address is a member pointer).
template <class L, class = void>
struct hasLawTypes : std::false_type {};
template <class L>
struct hasLawTypes<L, std::void_t<decltype(&L::mode), decltype(&L::size)>>
    : std::bool_constant<std::is_same_v<decltype(&L::mode), const DriveMode*> &&
                         std::is_same_v<decltype(&L::size), const int*>> {};

template <class L, class S, class = void>
struct hasLawRate : std::false_type {};
template <class L, class S>
struct hasLawRate<L, S,
                  std::void_t<decltype(std::declval<const L&>().rate(
                      0.0, std::declval<const Eigen::Matrix<S, L::size, 1>&>(),
                      std::declval<const LawMeasurement<L::mode, S>&>(), std::declval<const ReferenceOf<S>&>(),
                      std::declval<Eigen::Matrix<S, L::size, 1>&>()))>>
    : std::is_convertible<decltype(std::declval<const L&>().rate(
                              0.0, std::declval<const Eigen::Matrix<S, L::size, 1>&>(),
                              std::declval<const LawMeasurement<L::mode, S>&>(),
                              std::declval<const ReferenceOf<S>&>(), std::declval<Eigen::Matrix<S, L::size, 1>&>())),
                          LawCommand<L::mode, S>> {};

template <class L, class = void>
struct hasLawRest : std::false_type {};
template <class L>
struct hasLawRest<L, std::void_t<decltype(std::declval<const L&>().restState())>>
    : std::is_convertible<decltype(std::declval<const L&>().restState()), Eigen::Matrix<double, L::size, 1>> {};

template <class L, bool = hasLawTypes<L>::value>
struct LawMembersCheck {
  static constexpr bool value = false;
};
template <class L>
struct LawMembersCheck<L, true> {
  static_assert(hasLawRate<L, double>::value,
                "cablestiff: a continuous law needs template <class S> rate(t, c, q, reference, dc) const: its "
                "state c and measurement q in scalar S, its state rate written to dc, returning the command "
                "(LawCommand<mode, S>: currents or servo motion)");
  static_assert(hasLawRate<L, Jet<double, 1>>::value,
                "cablestiff: a continuous law's rate must be a template on the scalar S (the loop is linearised "
                "by automatic differentiation)");
  static_assert(hasLawRest<L>::value, "cablestiff: a continuous law needs restState(): its state at rest");
  static constexpr bool value = true;
};
}  // namespace detail

/// Checks at compile time that L is a continuous control law (docs/control.md, "Your own
/// continuous law"), with one message per requirement.
template <class L>
struct ContinuousLawCheck {
  static_assert(detail::hasLawTypes<L>::value,
                "cablestiff: a continuous law needs static constexpr DriveMode mode and static constexpr int "
                "size (its number of states)");
  static constexpr bool value = detail::LawMembersCheck<L>::value;
};

/// The plant closed by a continuous law, a system for the integrator whose rhs is
/// templated on the scalar. State: the plant (torque mode 6, position mode the tip's 2),
/// then the law's `Law::size` states. The cart follows the reference (eq. 20); the tip
/// force acts on the plant.
template <class Law, class Traj>
struct LawLoop {
  static_assert(ContinuousLawCheck<Law>::value);
  static constexpr DriveMode mode = Law::mode;
  static constexpr int NP = mode == DriveMode::torque ? 6 : 2;  ///< plant states
  static constexpr int size = NP + Law::size;
  using State = Eigen::Matrix<double, size, 1>;
  Parameters<double> plant;
  Law law;
  const Traj* traj;
  const TipForce* tip = nullptr;  ///< external force on the plant's tip (none: null)

  /// @throws std::runtime_error naming the time and the command if the law's command is
  ///         not finite at a finite state (the integrator passes it on).
  template <class S>
  void rhs(double t, const Eigen::Matrix<S, size, 1>& x, Eigen::Matrix<S, size, 1>& dx) const {
    const LawCommand<mode, S> u = dynamics(t, x, referenceAs<S>(traj->evaluate(t)), S(tipForce(t)), dx);
    // A state that is not finite is the integrator's to reject (it retries a smaller step).
    if constexpr (std::is_same_v<S, double>)
      if (x.allFinite()) checkCommand(t, u);
  }

  double tipForce(double t) const { return tip ? (*tip)(t) : 0.0; }

  /// The loop's right-hand side for a given reference and tip force; returns the law's
  /// command.
  template <class S>
  LawCommand<mode, S> dynamics(double t, const Eigen::Matrix<S, size, 1>& x, const ReferenceOf<S>& r,
                               const S& f_tip, Eigen::Matrix<S, size, 1>& dx) const {
    const CartInput<S> cart{r.x, r.dx, f_tip};
    const Eigen::Matrix<S, NP, 1> xp = x.template head<NP>();
    const Eigen::Matrix<S, Law::size, 1> c = x.template tail<Law::size>();
    Eigen::Matrix<S, Law::size, 1> dc;
    LawMeasurement<mode, S> q;
    if constexpr (mode == DriveMode::torque) {
      q = xp.template head<3>();
    } else {
      q << xp[0];
    }
    const LawCommand<mode, S> u = law.rate(t, c, q, r, dc);
    if constexpr (mode == DriveMode::torque) {
      dx.template head<NP>() = torqueModeRhs(plant.cast<S>(), PlantState<S>(xp), cart, u);
    } else {
      dx.template head<NP>() = positionModeRhs(plant.cast<S>(), TipState<S>(xp), cart, u);
    }
    dx.template tail<Law::size>() = dc;
    return u;
  }

  /// The law's command at loop state x and time t.
  LawCommand<mode, double> command(double t, const State& x) const {
    State unused;
    return dynamics(t, x, referenceAs<double>(traj->evaluate(t)), tipForce(t), unused);
  }

  /// The full plant state at loop state x (position mode: the drives at the law's servo
  /// command at t).
  PlantState<double> plantState(double t, const State& x) const {
    if constexpr (mode == DriveMode::torque) {
      (void)t;
      return x.template head<6>();
    } else {
      return positionModeState(command(t, x), TipState<double>(x.template head<2>()));
    }
  }

  /// Root function: the cables' elastic forces (eq. 2 before the cable law) [N].
  static constexpr int root_count = 2;
  void roots(double t, const State& x, double* g) const { detail::cableRoots(plant, plantState(t, x), g); }

 private:
  static void checkCommand(double t, const LawCommand<mode, double>& u) {
    if constexpr (mode == DriveMode::torque) {
      if (std::isfinite(u.i1) && std::isfinite(u.i2)) return;
      std::ostringstream os;
      os << "cablestiff: at t = " << t << " s the law's command is not finite: i1 = " << u.i1 << " A, i2 = " << u.i2
         << " A";
      throw std::runtime_error(os.str());
    } else {
      if (std::isfinite(u.phi1) && std::isfinite(u.dphi1) && std::isfinite(u.phi2) && std::isfinite(u.dphi2)) return;
      std::ostringstream os;
      os << "cablestiff: at t = " << t << " s the law's command is not finite: phi1 = " << u.phi1
         << " rad, phi1' = " << u.dphi1 << " rad/s, phi2 = " << u.phi2 << " rad, phi2' = " << u.dphi2 << " rad/s";
      throw std::runtime_error(os.str());
    }
  }
};

/// The loop of `law` on `plant` following `traj` with the tip force `tip` (null: none);
/// traj and tip must outlive it.
template <class Law, class Traj>
LawLoop<Law, Traj> makeLawLoop(const Parameters<double>& plant, Law law, const Traj& traj,
                               const TipForce* tip = nullptr) {
  return LawLoop<Law, Traj>{plant, std::move(law), &traj, tip && tip->active() ? tip : nullptr};
}
/// Not from a temporary trajectory: the loop would point at it after it is gone.
template <class Law, class Traj>
void makeLawLoop(const Parameters<double>&, Law, const Traj&&, const TipForce* = nullptr) = delete;

}  // namespace cablestiff
