#pragma once
/// @file sim/mechanism_loop.hpp
/// Runs a mechanism's continuous loop (mechanism/continuous_loop.hpp) and its sampled loop
/// (mechanism/sampled_loop.hpp) with the plant under SUNDIALS, and records them
/// (docs/mechanisms.md, "The cascade", "The sampled loop"). Needs SUNDIALS
/// (sim/integrator.hpp).

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "cablestiff/mechanism/continuous_loop.hpp"
#include "cablestiff/mechanism/run_record.hpp"
#include "cablestiff/mechanism/sampled_loop.hpp"
#include "cablestiff/series.hpp"
#include "cablestiff/sim/integrator.hpp"

namespace cablestiff {

/// Integrates `loop` from its rest for `duration` [s], restarting at `breakpoints` (the
/// reference's), and records every `record_period` [s] the columns of MechanismRunRecord
/// (mechanism/run_record.hpp).
/// @throws InfeasibleTensionsAt where the cascade finds no tensions; IntegrationError.
template <class Loop>
Series simulateMechanismLoop(Loop loop, double duration, std::vector<double> breakpoints, double record_period,
                             const IntegratorOptions& options = {}) {
  MechanismRunRecord record(loop.plant());
  const typename Loop::State x0 = loop.restState();
  Loop probe = loop;  // evaluates the laws and the plant's forces at the recorded states
  integrateObserved(std::move(loop), 0.0, x0, sampleTimes(duration, record_period), std::move(breakpoints), options,
                    [&](double t, const typename Loop::State& x) {
                      typename Loop::State dx;
                      probe.rhs(t, x, dx);
                      record.add(t, probe.reference(t), probe.plantData(), probe.output().currents);
                    });
  return record.series();
}

namespace detail {
/// A sampled loop's plant between two samples, for the integrators: the entries of its
/// state that the drive mode integrates (integratedStates) in the world frame
/// (shiftCartFrame: each direction's first mode carries the cart's displacement and rate;
/// on paperStand() the stand's own coordinates, x_n absolute), under the command *held,
/// the cart at the reference from the right, the servos (position mode) on the held
/// ramps from the sample *t_held.
template <int Size, class ReferenceFn>
class HeldMechanismPlant {
 public:
  static constexpr int size = Size;
  using State = Eigen::Matrix<double, Size, 1>;

  /// @throws std::invalid_argument if the drive mode integrates another number of states.
  HeldMechanismPlant(const Mechanism<double>& plant, const ReferenceFn& reference, DriveMode mode,
                     const MechanismCommand* const* held, const double* t_held)
      : plant_(&plant),
        reference_(&reference),
        held_(held),
        t_held_(t_held),
        data_(plant),
        input_(plant),
        r_(plant.directionCount()),
        states_(integratedStates(data_.layout, mode)),
        world_(Eigen::VectorXd::Zero(data_.layout.states())),
        cart_frame_(world_),
        rate_(world_) {
    input_.drive_mode = mode;
    if (states_.size() != Size) {
      std::ostringstream os;
      os << "cablestiff: mechanism '" << plant.name << "' integrates " << states_.size() << " states in "
         << driveModeName(mode) << " mode, the sampled loop's plant holds " << Size;
      throw std::invalid_argument(os.str());
    }
  }

  /// @throws std::domain_error naming the time where the cables stop reaching the tip.
  void rhs(double t, const State& z, State& dz) const {
    at(t, z);
    if (!worldFrameRhs(*plant_, data_, world_, input_, cart_frame_, rate_)) {
      std::ostringstream os;
      os << "cablestiff: mechanism '" << plant_->name << "': the cables stop reaching the tip at t = " << t << " s";
      throw std::domain_error(os.str());
    }
    for (int k = 0; k < Size; ++k) dz[k] = rate_[states_[k]];
  }

  /// z from x (MechanismLayout, the cart's frame) at time t.
  void worldState(double t, const Eigen::VectorXd& x, State& z) const {
    tipReferenceAt(*reference_, t, Side::right, r_);
    copyEntries(world_, x);
    shiftCartFrame(data_.layout, world_, r_.x, r_.dx, +1);
    for (int k = 0; k < Size; ++k) z[k] = world_[states_[k]];
  }
  /// x (MechanismLayout, the cart's frame) at time t from z, the servos on the held ramps.
  void cartFrameState(double t, const State& z, Eigen::VectorXd& x) const {
    at(t, z);
    shiftCartFrame(data_.layout, world_, r_.x, r_.dx, -1);
    copyEntries(x, world_);
  }

 private:
  /// world_ and input_ at time t and z.
  void at(double t, const State& z) const {
    tipReferenceAt(*reference_, t, Side::right, r_);
    const MechanismCommand& held = **held_;
    copyEntries(input_.currents, held.currents);
    copyEntries(input_.cart, r_.x);
    copyEntries(input_.cart_rate, r_.dx);
    copyEntries(input_.cart_acceleration, r_.ddx);
    for (int k = 0; k < Size; ++k) world_[states_[k]] = z[k];
    if (input_.drive_mode == DriveMode::position)
      placeServos(data_.layout, held.servo_angles + (t - *t_held_) * held.servo_rates, held.servo_rates, world_);
  }

  const Mechanism<double>* plant_;
  const ReferenceFn* reference_;
  const MechanismCommand* const* held_;
  const double* t_held_;
  mutable MechanismData<double> data_;
  mutable MechanismInput<double> input_;
  mutable TipReference r_;
  Eigen::VectorXi states_;
  mutable Eigen::VectorXd world_, cart_frame_, rate_;
};
}  // namespace detail

/// runSampledMechanismLoop (mechanism/sampled_loop.hpp) with the plant integrated by
/// SUNDIALS between the samples, as the stand's simulate() integrates its plant: the
/// states the drive mode integrates (PlantSize = 2 (N + d M) in torque mode, 2 d M in
/// position mode) in the world frame, the integrator restarted at every sample and at
/// `breakpoints` (the reference's), by default ARKODE's explicit Runge-Kutta at rtol
/// 1e-7 (loopIntegrator). On paperStand() these are the stand's coordinates and steps:
/// the run gives simulate()'s sampled figures to the rounding of the two controllers
/// (docs/mechanisms.md, "The sampled loop").
/// @throws as runSampledMechanismLoop; IntegrationError; std::domain_error naming the
///         time where the plant's cables stop reaching the tip.
template <int PlantSize, class ReferenceFn, class Observer>
Series simulateSampledMechanismLoop(const Mechanism<double>& plant, BasicMechanismController<Observer> controller,
                                    const ReferenceFn& reference, double duration, std::vector<double> breakpoints,
                                    const IntegratorOptions& options = loopIntegrator()) {
  using Plant = detail::HeldMechanismPlant<PlantSize, ReferenceFn>;
  const MechanismCommand* held = &controller.command();
  double t_held = 0;
  const Plant system(plant, reference, controller.settings().drive_mode, &held, &t_held);
  breakpoints.erase(std::remove_if(breakpoints.begin(), breakpoints.end(), [](double b) { return !std::isfinite(b); }),
                    breakpoints.end());
  std::sort(breakpoints.begin(), breakpoints.end());
  auto next_break = breakpoints.begin();
  std::optional<Integrator<Plant>> integrator;
  typename Plant::State z;
  return detail::runSampledLoop(
      plant, controller, reference, duration, [&](const MechanismCommand& cmd, double t0, double t1, Eigen::VectorXd& x) {
        held = &cmd;
        t_held = t0;
        if (!integrator) {
          system.worldState(t0, x, z);
          integrator.emplace(system, t0, z, options);
        } else {
          integrator->restart(t0, integrator->state());  // the command changed at t0
        }
        while (true) {
          while (next_break != breakpoints.end() && *next_break <= integrator->time()) ++next_break;
          const double stop = next_break != breakpoints.end() && *next_break < t1 ? *next_break : t1;
          z = integrator->advanceTo(stop);
          if (stop == t1) break;
          integrator->restart(stop, z);
        }
        system.cartFrameState(t1, z, x);
      });
}

}  // namespace cablestiff
