#pragma once
/// @file analysis/sampled_loop.hpp
/// The stand's sampled torque loop (the cascade of control/controller.hpp at its sample
/// period Ts, zero-order hold, the plant continuous) as a map from one sample to the next,
/// with the reference resting at 0 (docs/control.md, "The one-sample map"):
///   z_k = (plant 6, filters 3, estimate NX) right after the controller's step at t_k
///   [rad, rad, m, rad/s, rad/s, m/s | rad, rad, m s | the observer's units];
///   the currents the drives hold over [t_k, t_k + Ts] follow from z_k (the step's output).
/// The map integrates the plant over Ts under the held currents with fixed-step classical
/// Runge-Kutta (rk4Flow); its Jacobian is by central differences; its fixed point and
/// spectral radius say whether the sampled loop rests and is locally stable there.
/// Needs only Eigen: the SUNDIALS integrators (sim/integrator.hpp) can be passed in as the
/// flow, which is how the tests check the map.

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "cablestiff/analysis/loop_linearization.hpp"
#include "cablestiff/control/continuous_loop.hpp"
#include "cablestiff/control/controller.hpp"
#include "cablestiff/control/observer.hpp"
#include "cablestiff/newton.hpp"
#include "cablestiff/systems.hpp"

namespace cablestiff {

/// The state of `sys` (size, rhs(t, x, dx) of systems.hpp) `duration` [s] after x0 at t0,
/// by `steps` classical RK4 steps (rk4 of control/observer.hpp, the stage times t, t + h/2,
/// t + h). Global error O(h^4), h = duration / steps: for the stand's torque-mode plant
/// (TorqueModeSystem, paper eq. 1) over Ts = 1 ms, 1 mm and 5 cm/s off its rest, 1.9e-12
/// with 64 steps and 1.1e-13 with 128, against 256 (tests/test_scenarios.cpp, SampledLoopMap).
template <class System>
Eigen::Matrix<double, System::size, 1> rk4Flow(const System& sys, double t0,
                                               const Eigen::Matrix<double, System::size, 1>& x0,
                                               double duration, int steps) {
  using State = Eigen::Matrix<double, System::size, 1>;
  if (steps < 1 || !std::isfinite(duration))
    throw std::invalid_argument("cablestiff: rk4Flow needs at least one step over a finite duration, got " +
                                std::to_string(steps) + " steps over " + std::to_string(duration) + " s");
  const double h = duration / steps;
  State x = x0;
  for (int n = 0; n < steps; ++n) {
    const double t = t0 + n * h;
    x = rk4(
        [&](int stage, const State& y) {
          State d;
          sys.rhs(t + stage * h / 2, y, d);
          return d;
        },
        x, h);
  }
  return x;
}

/// The flow the sampled-loop map integrates the plant with by default: rk4Flow with
/// `steps` steps per sample (128: the plant within ~1e-13 of the exact flow, see rk4Flow).
struct Rk4SampleFlow {
  int steps = 128;
  template <class System>
  Eigen::Matrix<double, System::size, 1> operator()(const System& sys,
                                                    const Eigen::Matrix<double, System::size, 1>& x0,
                                                    double duration) const {
    return rk4Flow(sys, 0.0, x0, duration, steps);
  }
};

namespace detail {

/// d next(z) / dz of a one-sample map `loop` (next(z)) by central differences, column j
/// with the step h_j = 1e-3 max(1e-2, |z_j|) (units of z_j). For the stand the truncation
/// error (h^2/6 of the map's third derivative) is then below 2e-10 of a column and the
/// rounding (the map's, ~1e-13 in the state's units, over 2 h) below ~5e-9; smaller steps
/// are worse (1e-6 of the state: ~1e-6 of a column).
template <class Loop, class State>
Eigen::Matrix<double, State::RowsAtCompileTime, State::RowsAtCompileTime> mapJacobian(const Loop& loop, const State& z) {
  const Eigen::Index n = z.size();
  Eigen::Matrix<double, State::RowsAtCompileTime, State::RowsAtCompileTime> J(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double h = 1e-3 * std::max(1e-2, std::abs(z[j]));
    State zp = z, zm = z;
    zp[j] += h;
    zm[j] -= h;
    J.col(j) = (loop.next(zp) - loop.next(zm)) / (zp[j] - zm[j]);
  }
  return J;
}

/// The sampled torque loop with the reference resting at 0, for maps from one sample to
/// the next. Flow: `flow(sys, x0, duration)` returns the state of the plant system `sys`
/// (a TorqueModeSystem) `duration` [s] after x0.
template <template <DriveMode> class ObserverOf, class Flow>
class SampledTorqueLoop {
 public:
  using Controller = CascadeController<DriveMode::torque, ObserverOf<DriveMode::torque>>;
  using Observer = typename Controller::ObserverType;
  static constexpr int size = 9 + Observer::NX;
  using State = Eigen::Matrix<double, size, 1>;

  /// z in the loop layout, checked for its size.
  static State stateOf(const Eigen::VectorXd& z) {
    if (z.size() != size)
      throw std::invalid_argument("cablestiff: the sampled loop's state has " + std::to_string(size) +
                                  " entries, got " + std::to_string(z.size()));
    return z;
  }

  /// @throws std::invalid_argument for settings the map does not model (see checked()).
  SampledTorqueLoop(const Parameters<double>& plant, const LoopSettings& o, const Flow& flow)
      : plant_(plant), controller_(controllerModel(plant, o), checked(o).controller), ideal_(o.ideal_measurement), flow_(flow) {}

  /// z_{k+1} from z_k: the controller restarted at z_k (setState recomputes the currents
  /// it holds), the plant under them over Ts, the controller's step at t_k + Ts with the
  /// exact measurement (phi1, phi2, x_n) or, with ideal measurement, the true state.
  /// @throws std::runtime_error if the step did not take the sample (status not regular).
  State next(const State& z) const {
    const RestingReference rest;
    const double Ts = controller_.samplePeriod();
    Controller ctl = controller_;  // each sample from the controller as constructed
    ctl.setState(0.0, typename Observer::State(z.template tail<Observer::NX>()),
                 FilterState<double>(z.template segment<3>(6)), rest);
    const DriveCommand* held = &ctl.command();
    const TorqueModeSystem<FixedCart, HeldCurrents> sys{plant_, FixedCart{}, HeldCurrents{&held}};
    const PlantState<double> x1 = flow_(sys, PlantState<double>(z.template head<6>()), Ts);
    const DriveCommand& cmd = ideal_ ? ctl.stepIdeal(Ts, x1, rest) : ctl.step(Ts, Eigen::Vector3d(x1.head<3>()), rest);
    if (!cmd.status.regular())
      throw std::runtime_error("cablestiff: the sampled loop's controller did not take the sample from this state");
    State out;
    out << x1, ctl.filters(), ctl.observer().estimate();
    return out;
  }

  /// dz_{k+1}/dz_k by central differences (mapJacobian).
  Eigen::Matrix<double, size, size> jacobian(const State& z) const { return mapJacobian(*this, z); }

 private:
  static const LoopSettings& checked(const LoopSettings& o) {
    if (o.mode != DriveMode::torque)
      throw std::invalid_argument(
          "cablestiff: the sampled-loop map is for torque mode (not implemented for position mode)");
    if (o.controller.computation_delay || o.controller.half_sample_compensation)
      throw std::invalid_argument(
          "cablestiff: the sampled-loop map models neither the computation delay nor the half-sample "
          "compensation (the held currents would not follow from plant, filters and estimate)");
    if (o.tip_force.active())
      throw std::invalid_argument("cablestiff: the sampled-loop map is for the loop without a tip force");
    return o;
  }

  Parameters<double> plant_;
  Controller controller_;
  bool ideal_;
  Flow flow_;
};

}  // namespace detail

/// The sampled torque loop's one-sample map z_k -> z_{k+1} with the reference resting at 0
/// (z in the continuous loop's layout: plant 6, filters 3, estimate NX; see the file's
/// comment), the plant integrated over Ts by `flow` (default: rk4Flow, 128 steps).
/// @throws std::invalid_argument for position mode, the computation delay, the half-sample
///         compensation, a tip force or a z of the wrong size; std::runtime_error if the
///         controller did not take the sample.
template <template <DriveMode> class ObserverOf = LuenbergerObserver, class Flow = Rk4SampleFlow>
Eigen::VectorXd sampledLoopMap(const Parameters<double>& plant, const LoopSettings& o, const Eigen::VectorXd& z,
                               const Flow& flow = {}) {
  using Loop = detail::SampledTorqueLoop<ObserverOf, Flow>;
  return Loop(plant, o, flow).next(Loop::stateOf(z));
}

/// The one-sample map's Jacobian dz_{k+1}/dz_k at z, by central differences (within ~5e-9
/// of a column for the stand; docs/control.md, "The one-sample map").
template <template <DriveMode> class ObserverOf = LuenbergerObserver, class Flow = Rk4SampleFlow>
Eigen::MatrixXd sampledLoopMapJacobian(const Parameters<double>& plant, const LoopSettings& o,
                                       const Eigen::VectorXd& z, const Flow& flow = {}) {
  using Loop = detail::SampledTorqueLoop<ObserverOf, Flow>;
  return Loop(plant, o, flow).jacobian(Loop::stateOf(z));
}

/// The sampled loop at rest: the one-sample map's fixed point, its Jacobian there and the
/// spectral radius (< 1: the sampled loop is locally stable at its rest).
struct SampledLoopRest {
  Eigen::VectorXd state;     ///< z* = map(z*), the loop layout
  Eigen::MatrixXd jacobian;  ///< dz_{k+1}/dz_k at z*
  double spectral_radius;    ///< the largest |eigenvalue| of the Jacobian
};

namespace detail {
/// The fixed point of a one-sample map `loop` (next(z), jacobian(z)) by Newton's method
/// from z0, with its Jacobian and spectral radius there.
/// @throws std::runtime_error naming `what` if Newton's method does not converge in 20 steps.
template <class Loop>
SampledLoopRest mapRest(const Loop& loop, const typename Loop::State& z0, const char* what) {
  using State = typename Loop::State;
  // The solves and the eigenvalues on dynamic-size matrices: one instantiation for every
  // map (a fixed-size 15-19 state LU and eigensolver each cost a translation unit tens of
  // seconds). The map's rounding (about 1e-13 of the state) through (J - I)^-1, large
  // with the spectral radius near 1 (0.997 for the stand), leaves up to ~1e-12 in
  // Newton's step: it stops below 1e-11.
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(z0.size(), z0.size());
  const State z = newton(
      z0, [&](const State& x) { return State(loop.next(x) - x); },
      [&](const State& x) { return Eigen::MatrixXd(loop.jacobian(x) - I); }, 1e-11, 20, what);
  const Eigen::MatrixXd Jz = loop.jacobian(z);
  return {z, Jz, Jz.eigenvalues().cwiseAbs().maxCoeff()};
}
}  // namespace detail

/// The one-sample map's fixed point by Newton's method from the continuous loop's
/// equilibrium (loopEquilibrium), with the Jacobian and spectral radius there.
/// @throws std::runtime_error if Newton's method does not converge in 20 steps; as
///         sampledLoopMap otherwise.
template <template <DriveMode> class ObserverOf = LuenbergerObserver, class Flow = Rk4SampleFlow>
SampledLoopRest sampledLoopRest(const Parameters<double>& plant, const LoopSettings& o, const Flow& flow = {}) {
  using Loop = detail::SampledTorqueLoop<ObserverOf, Flow>;
  const Loop loop(plant, o, flow);
  return detail::mapRest(loop, Loop::stateOf(loopEquilibrium<ObserverOf>(plant, o)), "the sampled loop's fixed point");
}

}  // namespace cablestiff
