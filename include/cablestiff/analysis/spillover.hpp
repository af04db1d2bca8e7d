#pragma once
/// @file analysis/spillover.hpp
/// The stand's sampled torque cascade (control/controller.hpp, built on a lumped model of
/// the stand) on a plant with more structure than it knows: any two-cable, one-direction
/// mechanism, such as the M-mode cantilever (docs/mechanisms.md, "Spillover"). The
/// controller measures phi1, phi2 and the TCP x_n = x + sum_n q_n. As in
/// analysis/sampled_loop.hpp, the loop with the reference at rest is a map from one
/// sample to the next,
///   z_k = (plant's state, filters 3, estimate NX) right after the controller's step,
/// the plant integrated over Ts under the held currents by classical RK4; its fixed point,
/// Jacobian (central differences) and spectral radius say whether the loop rests and is
/// locally stable. Needs only Eigen.

#include <sstream>
#include <stdexcept>

#include <Eigen/Core>

#include "cablestiff/analysis/sampled_loop.hpp"
#include "cablestiff/mechanism/statics.hpp"
#include "cablestiff/mechanism/system.hpp"

namespace cablestiff {

namespace detail {
/// The currents of the command the controller returned last, as a mechanism's input.
struct HeldMechanismCurrents {
  const DriveCommand* const* cmd;
  void operator()(double /*t*/, MechanismInput<double>& u) const {
    u.currents[0] = (*cmd)->currents.i1;
    u.currents[1] = (*cmd)->currents.i2;
  }
};
}  // namespace detail

/// The one-sample map of the stand's sampled torque cascade on a mechanism plant.
/// @tparam PlantSize the plant's state length 2 (2 + M)
template <int PlantSize, template <DriveMode> class ObserverOf = LuenbergerObserver>
class SampledCascadeOnMechanism {
 public:
  using Controller = CascadeController<DriveMode::torque, ObserverOf<DriveMode::torque>>;
  using Observer = typename Controller::ObserverType;
  static constexpr int size = PlantSize + 3 + Observer::NX;
  using State = Eigen::Matrix<double, size, 1>;
  using Plant = MechanismSystem<PlantSize, detail::HeldMechanismCurrents>;

  /// @param plant two cables, one direction (the stand's layout with any modes)
  /// @param model the controller's lumped model of it
  /// @param steps RK4 steps per sample (128: within ~1e-13 of the flow for the stand)
  /// @throws std::invalid_argument for another layout or invalid settings.
  SampledCascadeOnMechanism(const Mechanism<double>& plant, const Parameters<double>& model,
                            const CascadeSettings& settings = {}, int steps = 128)
      : plant_(plant), controller_(model, settings), model_(model), settings_(settings), steps_(steps) {
    if (plant.cableCount() != 2 || plant.directionCount() != 1) {
      std::ostringstream os;
      os << "cablestiff: the stand's cascade drives two cables in one direction; mechanism '" << plant.name
         << "' has " << plant.cableCount() << " and " << plant.directionCount();
      throw std::invalid_argument(os.str());
    }
  }

  /// z_{k+1} from z_k (as SampledTorqueLoop::next: the controller restarted at z_k, the
  /// plant under its held currents over Ts, the controller's step with the measurement).
  /// @throws std::runtime_error if the controller did not take the sample.
  State next(const State& z) const {
    const RestingReference rest;
    const double Ts = controller_.samplePeriod();
    Controller ctl = controller_;
    ctl.setState(0.0, typename Observer::State(z.template tail<Observer::NX>()),
                 FilterState<double>(z.template segment<3>(PlantSize)), rest);
    const DriveCommand* held = &ctl.command();
    const Plant sys(plant_, detail::HeldMechanismCurrents{&held});
    const Eigen::Matrix<double, PlantSize, 1> x1 =
        rk4Flow(sys, 0.0, Eigen::Matrix<double, PlantSize, 1>(z.template head<PlantSize>()), Ts, steps_);
    const MechanismLayout l(plant_);
    const double xn = tipDeflection(l, x1, 0);  // the cart rests at 0: the TCP is the deflection
    const DriveCommand& cmd = ctl.step(Ts, Eigen::Vector3d(x1[l.drive(0)], x1[l.drive(1)], xn), rest);
    if (!cmd.status.regular())
      throw std::runtime_error("cablestiff: the sampled loop's controller did not take the sample from this state");
    State out;
    out << x1, ctl.filters(), ctl.observer().estimate();
    return out;
  }

  /// dz_{k+1}/dz_k by central differences (detail::mapJacobian).
  Eigen::Matrix<double, size, size> jacobian(const State& z) const { return detail::mapJacobian(*this, z); }

  /// A start for the fixed point: the plant at the rest its cables' pre-load holds (the
  /// controller model's F1 and F2d), the filters and estimate at the model's rest.
  State restGuess() const {
    const PreloadedRest<double> r = preloadedRest(model_, settings_.F2d);
    const Eigen::Vector2d T(r.F1, r.F2);
    State z = State::Zero();
    z.template head<PlantSize>() = mechanismRest(plant_, DynamicVector<double>(T)).state;
    z.template segment<3>(PlantSize) << r.state[idx::phi1], r.state[idx::phi2], 0.0;
    z.template segment<6>(PlantSize + 3) = r.state;
    return z;
  }

 private:
  Mechanism<double> plant_;
  Controller controller_;
  Parameters<double> model_;
  CascadeSettings settings_;
  int steps_;
};

/// The stand's sampled cascade (its model `model`) at rest on the mechanism `plant`: the
/// one-sample map's fixed point by Newton's method, its Jacobian and spectral radius.
/// @throws std::runtime_error if Newton's method does not converge in 20 steps.
template <int PlantSize, template <DriveMode> class ObserverOf = LuenbergerObserver>
SampledLoopRest sampledCascadeRestOnMechanism(const Mechanism<double>& plant, const Parameters<double>& model,
                                              const CascadeSettings& settings = {}) {
  const SampledCascadeOnMechanism<PlantSize, ObserverOf> loop(plant, model, settings);
  return detail::mapRest(loop, loop.restGuess(), "the sampled loop's fixed point on the mechanism");
}

}  // namespace cablestiff
