#pragma once
/// @file control/continuous_loop.hpp
/// The continuous closed loop as a model: the cascade, its filters and the observer
/// integrated with the plant (docs/control.md, "The continuous loop"). Its right-hand side
/// is templated on the scalar, so that the loop can be linearised exactly
/// (analysis/loop_linearization.hpp) and integrated (sim/closed_loop.hpp). This header
/// needs only Eigen: algebraic work on the loop does not reach the integrator.

#include <optional>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "cablestiff/control/controller.hpp"
#include "cablestiff/disturbance.hpp"
#include "cablestiff/systems.hpp"
#include "cablestiff/trajectory.hpp"

namespace cablestiff {

/// What defines a closed loop of the stand apart from how it is run: the drive mode, the
/// controller, what it measures and the external tip force. The observer is a type: the
/// functions that build a loop take it as their template argument ObserverOf
/// (LuenbergerObserver by default, or DisturbanceObserver).
struct LoopSettings {
  DriveMode mode = DriveMode::torque;
  CascadeSettings controller{};     ///< the controller's gains, poles, F2d, Ts, compensation
  /// The parameters the controller and observer believe; unset: the plant's own (a
  /// controller that knows the stand it runs on). Set it to study a mismatched model.
  std::optional<Parameters<double>> controller_model;
  bool ideal_measurement = false;   ///< the controllers use the true state, no observer
  TipForce tip_force;               ///< external force on the tip [N], acting on the plant only
};

/// The parameters the loop's controller and observer believe: o.controller_model, or the
/// plant's.
inline const Parameters<double>& controllerModel(const Parameters<double>& plant, const LoopSettings& o) {
  return o.controller_model ? *o.controller_model : plant;
}

/// The size of the continuous loop's state for a drive mode and observer.
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
int loopSize(DriveMode mode) {
  return mode == DriveMode::torque ? 9 + ObserverOf<DriveMode::torque>::NX : 5 + ObserverOf<DriveMode::position>::NX;
}

/// A cascade model in scalar S (the model itself for S = double).
template <class S>
decltype(auto) modelAs(const CascadeModel<double>& model) {
  if constexpr (std::is_same_v<S, double>) {
    return (model);
  } else {
    return CascadeModel<S>(model.p.template cast<S>(), model.gains, S(model.F2d));
  }
}

/// The continuous closed loop (controller, filters and observer integrated with the
/// plant), a system for the integrator whose rhs is templated on the scalar, so that its
/// linearisation is exact (analysis/loop_linearization.hpp). State layout: torque mode (plant 6, filters 3, estimate 6);
/// position mode (tip 2, filters 3, tip estimate 2), the drives sitting at the filter
/// states (their commands); the disturbance observer's tip-force estimate last.
template <DriveMode Mode, class Traj, class Observer = LuenbergerObserver<Mode>>
struct ContinuousLoop {
  static_assert(ContinuousObserverCheck<Observer, Mode>::value);
  using ObserverType = Observer;
  static constexpr DriveMode mode = Mode;
  static constexpr int NP = Mode == DriveMode::torque ? 6 : 2;  ///< plant (and model estimate) states
  static constexpr int NE = ObserverType::NX;                    ///< estimated states
  static constexpr int size = NP + 3 + NE;
  static constexpr int filters = NP;  ///< index of the first filter state
  using State = Eigen::Matrix<double, size, 1>;
  Parameters<double> plant;
  CascadeModel<double> model;
  ObserverType observer;
  const Traj* traj;
  bool ideal;
  const TipForce* tip = nullptr;  ///< external force on the plant's tip (none: null)

  template <class S>
  void rhs(double t, const Eigen::Matrix<S, size, 1>& x, Eigen::Matrix<S, size, 1>& dx) const {
    dynamics(modelAs<S>(model), x, referenceAs<S>(traj->evaluate(t)), ActuatorInjection<S>{}, dx,
             S(tipForce(t)));
  }

  double tipForce(double t) const { return tip ? (*tip)(t) : 0.0; }

  /// The loop's right-hand side for a given reference, actuator injection and tip force
  /// (on the plant; the controller's model and the observer do not see it); returns the
  /// cascade's output.
  template <class S>
  CascadeOutput<S> dynamics(const CascadeModel<S>& mS, const Eigen::Matrix<S, size, 1>& x,
                            const ReferenceOf<S>& r, const ActuatorInjection<S>& inj,
                            Eigen::Matrix<S, size, 1>& dx, const S& f_tip = S(0)) const {
    const CartInput<S> cart{r.x, r.dx, S(0)}, plant_cart{r.x, r.dx, f_tip};
    const Eigen::Matrix<S, NP, 1> xp = x.template head<NP>();
    const Eigen::Matrix<S, NE, 1> est = x.template tail<NE>();
    const Eigen::Matrix<S, NP, 1> xm = ObserverType::modelState(est);
    const FilterState<S> c = x.template segment<3>(NP);
    dx.template segment<3>(NP) = FilterState<S>::Zero();
    if constexpr (Mode == DriveMode::torque) {
      const CascadeOutput<S> out = evaluateCascade(mS, c, ideal ? xp : xm, r, Mode, false, inj);
      dx.template head<6>() = torqueModeRhs(plant.cast<S>(), PlantState<S>(xp), plant_cart, out.currents);
      dx.template segment<3>(NP) = out.rates;
      const Eigen::Matrix<S, 3, 1> q = xp.template head<3>();
      if (ideal) {
        dx.template tail<NE>() = observer.rate(mS.p, est, q, cart, out.currents);
      } else {  // the laws saw the estimate: their forces are the observer model's
        const PlantState<S> model_rates = torqueModeRhs(mS.p, PlantState<S>(xm), out.forces,
                                                        ObserverType::withTipForce(cart, est), out.currents);
        dx.template tail<NE>() = observer.rate(Eigen::Matrix<S, NP, 1>(model_rates), est, q);
      }
      return out;
    } else {
      PlantState<S> m = PlantState<S>::Zero();
      m[idx::xn] = ideal ? xp[0] : xm[0];
      m[idx::dxn] = ideal ? xp[1] : xm[1];
      const CascadeOutput<S> out = evaluateCascade(mS, c, m, r, Mode, true, inj);
      const DriveMotion<S> drives{out.seen[idx::phi1], out.seen[idx::dphi1], out.seen[idx::phi2],
                                  out.seen[idx::dphi2]};
      dx.template head<2>() = positionModeRhs(plant.cast<S>(), TipState<S>(xp), plant_cart, drives);
      dx.template segment<3>(NP) = out.rates;
      dx.template tail<NE>() = observer.rate(mS.p, est, Eigen::Matrix<S, 1, 1>(xp[0]), cart, drives);
      return out;
    }
  }

  /// The cascade's output at loop state x and time t.
  CascadeOutput<double> output(double t, const State& x) const {
    State unused;
    return dynamics(model, x, referenceAs<double>(traj->evaluate(t)), ActuatorInjection<double>{}, unused,
                    tipForce(t));
  }

  /// The full plant state at loop state x (position mode: the drives at their commands,
  /// from the cascade's output e at x).
  PlantState<double> plantState(const State& x, const CascadeOutput<double>& e) const {
    if constexpr (Mode == DriveMode::torque) {
      (void)e;
      return x.template head<6>();
    } else {
      PlantState<double> s = e.seen;
      s[idx::xn] = x[0], s[idx::dxn] = x[1];
      return s;
    }
  }

  /// Root function: the cables' elastic forces (eq. 2 before the cable law) [N].
  static constexpr int root_count = 2;
  void roots(double t, const State& x, double* g) const {
    if constexpr (Mode == DriveMode::torque) {
      detail::cableRoots(plant, plantState(x, CascadeOutput<double>{}), g);
    } else {
      detail::cableRoots(plant, plantState(x, output(t, x)), g);
    }
  }
};

template <class Traj, class Observer = LuenbergerObserver<DriveMode::torque>>
using ContinuousTorqueLoop = ContinuousLoop<DriveMode::torque, Traj, Observer>;
template <class Traj, class Observer = LuenbergerObserver<DriveMode::position>>
using ContinuousPositionLoop = ContinuousLoop<DriveMode::position, Traj, Observer>;

/// A reference resting at x_nd = 0 (for equilibria and linearisation).
struct RestingReference {
  Reference evaluate(double /*t*/, Side /*side*/ = Side::right) const { return {}; }
  std::vector<double> breakpoints() const { return {}; }
  double duration() const { return 0.0; }
};

/// A view of the reference resting at 0, for equilibria and linearisation.
inline TrajectoryRef restingReference() {
  static const RestingReference resting;
  return resting;
}

namespace detail {
/// Calls fn(mode) with the settings' drive mode as std::integral_constant: the loops are
/// compiled per mode, chosen at run time.
template <class F>
decltype(auto) dispatchMode(const LoopSettings& o, F&& fn) {
  using Torque = std::integral_constant<DriveMode, DriveMode::torque>;
  using Position = std::integral_constant<DriveMode, DriveMode::position>;
  if (o.mode == DriveMode::torque) return fn(Torque{});
  return fn(Position{});
}
}  // namespace detail

/// The continuous loop of drive mode Mode with the settings' controller, measurement and
/// tip force on `traj` (both must outlive it: the loop points at them), its observer of type ObserverOf<Mode> with
/// the gain placed at the settings' poles.
template <DriveMode Mode, template <DriveMode> class ObserverOf, class Traj>
ContinuousLoop<Mode, Traj, ObserverOf<Mode>> makeContinuousLoop(const Parameters<double>& plant,
                                                                const LoopSettings& o, const Traj& traj) {
  using Loop = ContinuousLoop<Mode, Traj, ObserverOf<Mode>>;
  const CascadeSettings& s = o.controller;
  const Parameters<double>& model = controllerModel(plant, o);
  return Loop{plant,
              CascadeModel<double>(model, s.gains, s.F2d),
              typename Loop::ObserverType(model, s.poles, s.F2d),
              &traj,
              o.ideal_measurement,
              o.tip_force.active() ? &o.tip_force : nullptr};
}
/// Not from a temporary trajectory: the loop would point at it after it is gone.
template <DriveMode Mode, template <DriveMode> class ObserverOf, class Traj>
void makeContinuousLoop(const Parameters<double>&, const LoopSettings&, const Traj&&) = delete;

/// The pre-loaded rest in the loop layout: the plant at the plant's rest, the filters at
/// the controller model's rest values (phi1d = phi10, phi2d = phi20, integral 0), the
/// estimate at the model's rest (no tip-force estimate).
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
Eigen::VectorXd initialLoopState(const Parameters<double>& plant, const LoopSettings& o) {
  const CascadeSettings& s = o.controller;
  const auto rest = preloadedRest(plant, s.F2d);
  const auto mrest = preloadedRest(controllerModel(plant, o), s.F2d);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(loopSize<ObserverOf>(o.mode));
  if (o.mode == DriveMode::torque)
    x.head<15>() << rest.state, mrest.state[idx::phi1], mrest.state[idx::phi2], 0.0, mrest.state;
  else
    x.head<7>() << 0.0, 0.0, mrest.state[idx::phi1], mrest.state[idx::phi2], 0.0, 0.0, 0.0;
  return x;
}

}  // namespace cablestiff
