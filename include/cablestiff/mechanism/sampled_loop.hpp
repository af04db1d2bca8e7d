#pragma once
/// @file mechanism/sampled_loop.hpp
/// A mechanism under its sampled controller (mechanism/controller.hpp) in time
/// (docs/mechanisms.md, "The sampled loop"): the plant continuous between the samples,
/// integrated by fixed-step classical RK4 under the held currents with the cart at the
/// reference (zero-order hold), the controller measuring at each sample t_k = k Ts. Needs
/// only Eigen.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "cablestiff/mechanism/controller.hpp"
#include "cablestiff/mechanism/run_record.hpp"
#include "cablestiff/mechanism/statics.hpp"
#include "cablestiff/series.hpp"

namespace cablestiff {

/// No external force on the tip: mechanismFlow's default.
struct NoTipForce {};

namespace detail {
/// Position mode: x's drive entries at the servos' angles and rates of `held` (they jump
/// there at the sample); torque mode nothing.
/// @throws std::invalid_argument for a command not sized for the layout
inline void holdServos(const MechanismLayout& l, const MechanismCommand& held, Eigen::VectorXd& x) {
  const bool servos = held.drive_mode == DriveMode::position;
  if (held.currents.size() != l.cables ||
      (servos && (held.servo_angles.size() != l.cables || held.servo_rates.size() != l.cables)))
    throw std::invalid_argument("cablestiff: a command for " + std::to_string(l.cables) + " drives has " +
                                std::to_string(held.currents.size()) + " currents, " +
                                std::to_string(held.servo_angles.size()) + " servo angles and " +
                                std::to_string(held.servo_rates.size()) + " servo rates");
  if (servos) placeServos(l, held.servo_angles, held.servo_rates, x);
}

/// mechanismFlow in either drive mode (position: x's drive entries are the servos', ramping).
template <class ReferenceFn, class TipForceFn>
Eigen::VectorXd flow(const Mechanism<double>& plant, MechanismData<double>& data, DriveMode mode,
                     const Eigen::VectorXd& currents, const ReferenceFn& reference, double t0, Eigen::VectorXd x,
                     double duration, int steps, const TipForceFn& tip_force) {
  static_assert(std::is_same_v<TipForceFn, NoTipForce> ||
                    std::is_invocable_v<const TipForceFn&, double, Eigen::VectorXd&>,
                "cablestiff: a tip force is given as tip_force(t, Eigen::VectorXd& f)");
  if (steps < 1 || !std::isfinite(duration))
    throw std::invalid_argument("cablestiff: mechanismFlow needs at least one step over a finite duration, got " +
                                std::to_string(steps) + " steps over " + std::to_string(duration) + " s");
  if (currents.size() != data.layout.cables)
    throw std::invalid_argument("cablestiff: mechanism '" + plant.name + "' has " + std::to_string(data.layout.cables) +
                                " drives, the flow got " + std::to_string(currents.size()) + " currents");
  const int n = data.layout.states(), d = data.layout.directions;
  MechanismInput<double> u[3] = {MechanismInput<double>(plant), MechanismInput<double>(plant),
                                 MechanismInput<double>(plant)};
  Eigen::VectorXd k[5], next(n);
  for (Eigen::VectorXd& v : k) v.resize(n);
  TipReference r(d);
  const double h = duration / steps;
  for (int s = 0; s < steps; ++s) {
    const double t = t0 + s * h;
    for (int i = 0; i < 3; ++i) {
      tipReferenceAt(reference, t + i * h / 2, i < 2 ? Side::right : Side::left, r);
      u[i].drive_mode = mode;
      u[i].currents = currents;
      u[i].cart = r.x;
      u[i].cart_rate = r.dx;
      u[i].cart_acceleration = r.ddx;
      if constexpr (!std::is_same_v<TipForceFn, NoTipForce>) tip_force(t + i * h / 2, u[i].tip_force);
    }
    if (!mechanismRk4Step(plant, data, u, x, h, k, next)) {
      std::ostringstream os;
      os << "cablestiff: mechanism '" << plant.name << "': the cables stop reaching the tip between t = " << t
         << " s and " << t + h << " s";
      throw std::domain_error(os.str());
    }
    x.swap(next);
  }
  return x;
}
}  // namespace detail

/// The plant's state `duration` [s] after x at t0 under `currents` [A], the cart at the
/// tip reference (isTipReference), by `steps` RK4 steps (mechanismRk4Step, the stage
/// times t, t + h/2 from the right and t + h from the left). For the stand over Ts = 1 ms,
/// 128 steps are within ~1e-13 of the flow (analysis/sampled_loop.hpp, rk4Flow: the same
/// arithmetic). `tip_force(t, f)`, if given, fills the external force on the tip along
/// each direction f (d entries) [N].
/// @throws std::domain_error naming the time where the plant's cables stop reaching;
///         std::invalid_argument for currents not one per drive.
template <class ReferenceFn, class TipForceFn = NoTipForce>
Eigen::VectorXd mechanismFlow(const Mechanism<double>& plant, MechanismData<double>& data,
                              const Eigen::VectorXd& currents, const ReferenceFn& reference, double t0,
                              Eigen::VectorXd x, double duration, int steps, const TipForceFn& tip_force = {}) {
  return detail::flow(plant, data, DriveMode::torque, currents, reference, t0, std::move(x), duration, steps,
                      tip_force);
}

/// The same under a sampled controller's held command: its currents, or in position
/// mode its servo ramps from their angles and rates at t0 (x's drive entries are set to
/// them; the ramps are exact under RK4).
/// @throws std::invalid_argument for a command not sized for the plant
template <class ReferenceFn, class TipForceFn = NoTipForce>
Eigen::VectorXd mechanismFlow(const Mechanism<double>& plant, MechanismData<double>& data,
                              const MechanismCommand& held, const ReferenceFn& reference, double t0,
                              Eigen::VectorXd x, double duration, int steps, const TipForceFn& tip_force = {}) {
  detail::holdServos(data.layout, held, x);
  return detail::flow(plant, data, held.drive_mode, held.currents, reference, t0, std::move(x), duration, steps,
                      tip_force);
}

namespace detail {
/// @throws std::invalid_argument unless `controller` drives `plant`'s cables and directions.
template <class Observer>
void requireControllerFits(const Mechanism<double>& plant, const BasicMechanismController<Observer>& controller) {
  const MechanismLayout p(plant), m(controller.cascade().model());
  if (p.cables != m.cables || p.directions != m.directions) {
    std::ostringstream os;
    os << "cablestiff: the controller drives " << m.cables << " cables in " << m.directions
       << " directions, the plant '" << plant.name << "' has " << p.cables << " and " << p.directions;
    throw std::invalid_argument(os.str());
  }
}
}  // namespace detail

namespace detail {
/// The sampled loop of runSampledMechanismLoop with the plant moved over each sample by
/// `flow(held, t0, t1, x)`: x (MechanismLayout, the cart's frame) from the last sample t0
/// to the next, t1, under the command `held`.
template <class ReferenceFn, class Observer, class Flow>
Series runSampledLoop(const Mechanism<double>& plant, BasicMechanismController<Observer>& controller,
                      const ReferenceFn& reference, double duration, Flow&& flow) {
  requireControllerFits(plant, controller);
  MechanismData<double> data(plant);
  const MechanismLayout& l = data.layout;
  Eigen::VectorXd x = mechanismRest(plant, controller.restTensions()).state;
  controller.initialise(0.0, reference);
  const double Ts = controller.samplePeriod();
  const int samples = static_cast<int>(std::floor(duration / Ts + 1e-9));
  MechanismRunRecord record(plant);
  Eigen::VectorXd y(controller.observer().measurementSize());
  TipReference r(l.directions);
  MechanismInput<double> u(plant);
  for (int k = 0; k <= samples; ++k) {
    const double t = k * Ts;
    if (k > 0) {
      flow(controller.command(), controller.lastSampleTime(), t, x);
      measuredOutputs(l, x, y, controller.settings().drive_mode);  // the plant's modes
      const MechanismCommand& cmd = controller.step(t, y, reference);
      if (cmd.infeasible)
        throw InfeasibleTensionsAt(
            t, infeasibleTensions(controller.output().wrench, controller.cascade().settings().bounds));
      if (!cmd.status.regular()) {
        std::ostringstream os;
        os << "cablestiff: the sampled controller did not take the sample at t = " << t << " s";
        throw std::runtime_error(os.str());
      }
    }
    holdServos(l, controller.command(), x);
    tipReferenceAt(reference, t, Side::right, r);
    u.cart = r.x;
    u.cart_rate = r.dx;
    computeCables(plant, data, x, u);
    record.add(t, r, data, controller.command().currents);
  }
  return record.series();
}
}  // namespace detail

/// Runs `controller` on `plant` (the same cables and directions; the controller's model
/// may have other modes) from the plant's rest under the controller's rest tensions,
/// sampling every Ts for `duration` [s], the plant by `steps` RK4 steps per sample.
/// Records at every sample, after the controller's step, the columns of
/// MechanismRunRecord (mechanism/run_record.hpp), the currents those held from then on
/// (position mode: zero; the drives are the servos'). sim/mechanism_loop.hpp's
/// simulateSampledMechanismLoop integrates the plant by SUNDIALS instead.
/// @throws std::invalid_argument for another layout; InfeasibleTensionsAt where the
///         controller found no tensions (the time, the wrench and the bounds);
///         std::runtime_error naming the time of a sample it did not take regularly.
template <class ReferenceFn, class Observer>
Series runSampledMechanismLoop(const Mechanism<double>& plant, BasicMechanismController<Observer> controller,
                               const ReferenceFn& reference, double duration, int steps = 128) {
  MechanismData<double> data(plant);
  const double Ts = controller.samplePeriod();
  return detail::runSampledLoop(plant, controller, reference, duration,
                                [&](const MechanismCommand& held, double /*t0*/, double t1, Eigen::VectorXd& x) {
                                  x = mechanismFlow(plant, data, held, reference, t1 - Ts, std::move(x), Ts, steps);
                                });
}

}  // namespace cablestiff
