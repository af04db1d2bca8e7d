#pragma once
/// @file analysis/spillover.hpp
/// A mechanism's sampled controller (mechanism/controller.hpp) on a plant with as much or
/// more structure than its model knows, such as the M-mode cantilever under the lumped
/// beam's cascade (docs/mechanisms.md, "Spillover"). The controller measures the drives
/// and the TCP's deflections. As in analysis/sampled_loop.hpp, the loop with the
/// reference at rest is a map from one sample to the next,
///   z_k = (plant's state, filters N + d, estimate) right after the controller's step,
/// the plant integrated over Ts under the held currents by classical RK4
/// (mechanismFlow); its fixed point, Jacobian (central differences) and spectral radius
/// say whether the loop rests and is locally stable. Needs only Eigen.

#include <stdexcept>
#include <utility>

#include <Eigen/Core>

#include "cablestiff/analysis/sampled_loop.hpp"
#include "cablestiff/mechanism/sampled_loop.hpp"

namespace cablestiff {

/// The one-sample map of a mechanism's sampled controller on a mechanism plant.
class SampledMechanismLoop {
 public:
  using State = Eigen::VectorXd;

  /// @param plant the same cables and directions as the controller's model, any modes
  /// @param steps RK4 steps per sample (128: within ~1e-13 of the flow for the stand)
  /// @throws std::invalid_argument for another layout.
  SampledMechanismLoop(Mechanism<double> plant, MechanismController controller, int steps = 128)
      : plant_(std::move(plant)), controller_(std::move(controller)), steps_(steps) {
    detail::requireControllerFits(plant_, controller_);
    const MechanismLayout p(plant_), m(controller_.cascade().model());
    plant_size_ = p.states();
    filter_size_ = m.cables + m.directions;
    estimate_size_ = m.states();
  }

  /// The length of z: plant, filters, estimate.
  int size() const { return plant_size_ + filter_size_ + estimate_size_; }

  /// z_{k+1} from z_k (as SampledTorqueLoop::next: the controller restarted at z_k, the
  /// plant under its held currents over Ts, the controller's step with the measurement).
  /// @throws std::runtime_error if the controller did not take the sample.
  State next(const State& z) const {
    const RestingTip rest;
    const double Ts = controller_.samplePeriod();
    MechanismController ctl = controller_;
    ctl.setState(0.0, z.tail(estimate_size_), z.segment(plant_size_, filter_size_), rest);
    MechanismData<double> data(plant_);
    const MechanismLayout& l = data.layout;
    const Eigen::VectorXd x1 =
        mechanismFlow(plant_, data, ctl.command().currents, rest, 0.0, z.head(plant_size_), Ts, steps_);
    Eigen::VectorXd y(l.cables + l.directions);
    measuredOutputs(l, x1, y);
    const MechanismCommand& cmd = ctl.step(Ts, y, rest);
    if (!cmd.status.regular() || cmd.infeasible)
      throw std::runtime_error("cablestiff: the sampled loop's controller did not take the sample from this state");
    State out(size());
    out << x1, ctl.filters(), ctl.observer().estimate();
    return out;
  }

  /// dz_{k+1}/dz_k by central differences (detail::mapJacobian).
  Eigen::MatrixXd jacobian(const State& z) const { return detail::mapJacobian(*this, z); }

  /// A start for the fixed point: the plant at the rest the controller's rest tensions
  /// hold, the filters and the estimate at the controller's rest.
  State restGuess() const {
    State z(size());
    z << mechanismRest(plant_, controller_.restTensions()).state, controller_.restFilters(),
        controller_.observer().restState();
    return z;
  }

 private:
  /// The tip reference at rest at 0.
  struct RestingTip {
    void operator()(double /*t*/, TipReference& r) const {
      r.x.setZero(), r.dx.setZero(), r.ddx.setZero(), r.dddx.setZero();
    }
  };

  Mechanism<double> plant_;
  MechanismController controller_;
  int steps_;
  int plant_size_ = 0, filter_size_ = 0, estimate_size_ = 0;
};

/// `controller` at rest on the mechanism `plant`: the one-sample map's fixed point by
/// Newton's method, its Jacobian and spectral radius.
/// @throws std::runtime_error if Newton's method does not converge in 20 steps.
inline SampledLoopRest sampledMechanismLoopRest(const Mechanism<double>& plant, const MechanismController& controller) {
  const SampledMechanismLoop loop(plant, controller);
  return detail::mapRest(loop, loop.restGuess(), "the sampled loop's fixed point on the mechanism");
}

}  // namespace cablestiff
