#pragma once
/// @file analysis/spillover.hpp
/// A mechanism's sampled controller (mechanism/controller.hpp) on a plant with as much or
/// more structure than its model knows, such as the M-mode cantilever under the lumped
/// beam's cascade (docs/mechanisms.md, "Spillover"). The controller measures the drives
/// (torque mode) and the TCP's deflections. As in analysis/sampled_loop.hpp, the loop with the
/// reference at rest is a map from one sample to the next,
///   z_k = (plant's state, filters N + d, estimate and any tip-force estimate) right after
///   the controller's step (position mode: the plant's and the estimate's structure
///   alone, integratedStates; the servos are at the filters),
/// the plant integrated over Ts under the held command by classical RK4
/// (mechanismFlow); its fixed point, Jacobian (central differences) and spectral radius
/// say whether the loop rests and is locally stable, and the map linearised there gives
/// the loop's frequency responses at the samples. Needs only Eigen.

#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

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
    // The map's state holds no held command: the one a delay or the compensation would
    // hold is not a function of z.
    if (controller_.settings().computation_delay || controller_.settings().half_sample_compensation)
      throw std::invalid_argument(
          "cablestiff: the sampled loop's map is for a controller without computation delay and half-sample "
          "compensation");
    // Nor the drives at the ramps' end: what the laws see then is the previous command.
    const MechanismControllerSettings& s = controller_.settings();
    if (s.drive_mode == DriveMode::position && s.servo_reading != ServoReading::command)
      throw std::invalid_argument(
          "cablestiff: the sampled loop's map in position mode is for the servos read at the command");
    const MechanismLayout p(plant_), m(controller_.cascade().model());
    plant_states_ = integratedStates(p, s.drive_mode);
    model_states_ = integratedStates(m, s.drive_mode);
    plant_size_ = static_cast<int>(plant_states_.size());
    filter_size_ = m.cables + m.directions;
    estimate_size_ = static_cast<int>(model_states_.size() + controller_.observer().tipForce().size());
  }

  /// The length of z: plant, filters, estimate.
  int size() const { return plant_size_ + filter_size_ + estimate_size_; }

  /// z_{k+1} from z_k (as SampledTorqueLoop::next: the controller restarted at z_k, the
  /// plant under its held command over Ts, the controller's step with the measurement),
  /// the reference at rest.
  /// @throws std::runtime_error if the controller did not take the sample.
  State next(const State& z) const { return next(z, RestingTip{}, NoTipForce{}); }

  /// The same with a tip reference and an external tip force (mechanismFlow) over the
  /// sample, in the time since z_k's sample [s].
  template <class ReferenceFn, class TipForceFn>
  State next(const State& z, const ReferenceFn& reference, const TipForceFn& tip_force) const {
    const double Ts = controller_.samplePeriod();
    MechanismController ctl = controller_;
    ctl.setState(0.0, estimate(z), filters(z), reference);
    MechanismData<double> data(plant_);
    const Eigen::VectorXd x1 =
        mechanismFlow(plant_, data, ctl.command(), reference, 0.0, plantState(z), Ts, steps_, tip_force);
    Eigen::VectorXd y(ctl.observer().measurementSize());
    measuredOutputs(data.layout, x1, y, controller_.settings().drive_mode);  // the plant's modes
    const MechanismCommand& cmd = ctl.step(Ts, y, reference);
    if (!cmd.status.regular() || cmd.infeasible)
      throw std::runtime_error("cablestiff: the sampled loop's controller did not take the sample from this state");
    return pack(x1, ctl.filters(), ctl.observer().estimate(), ctl.observer().tipForce());
  }

  /// dz_{k+1}/dz_k by central differences (detail::mapJacobian).
  Eigen::MatrixXd jacobian(const State& z) const { return detail::mapJacobian(*this, z); }

  const Mechanism<double>& plant() const { return plant_; }
  const MechanismController& controller() const { return controller_; }
  double samplePeriod() const { return controller_.samplePeriod(); }
  int plantSize() const { return plant_size_; }
  /// The parts of z: the plant's state in its layout (position mode: the servos' entries
  /// zero, a flow's command sets them), the filters, and the estimate in the model's
  /// layout with any tip-force estimate after it (setState's; position mode: the servos'
  /// entries zero, the start puts them at the filters).
  Eigen::VectorXd plantState(const State& z) const {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(MechanismLayout(plant_).states());
    for (int k = 0; k < plant_size_; ++k) x[plant_states_[k]] = z[k];
    return x;
  }
  Eigen::VectorXd filters(const State& z) const { return z.segment(plant_size_, filter_size_); }
  Eigen::VectorXd estimate(const State& z) const {
    const Eigen::Index ns = model_states_.size(), nf = estimate_size_ - ns;
    Eigen::VectorXd e = Eigen::VectorXd::Zero(controller_.observer().restState().size() + nf);
    for (Eigen::Index k = 0; k < ns; ++k) e[model_states_[k]] = z[plant_size_ + filter_size_ + k];
    e.tail(nf) = z.tail(nf);
    return e;
  }
  /// Where the plant's state entry k (MechanismLayout) sits in z; -1 where z does not hold
  /// it (a servo in position mode).
  int plantEntry(int k) const {
    for (int i = 0; i < plant_size_; ++i)
      if (plant_states_[i] == k) return i;
    return -1;
  }

  /// A start for the fixed point: the plant at the rest the controller's rest tensions
  /// hold, the filters and the estimate at the controller's rest, no tip-force estimate.
  State restGuess() const {
    return pack(mechanismRest(plant_, controller_.restTensions()).state, controller_.restFilters(),
                controller_.observer().restState(), Eigen::VectorXd::Zero(controller_.observer().tipForce().size()));
  }

 private:
  /// z from the plant's state, the filters, the estimate (in their layouts) and the
  /// tip-force estimate.
  State pack(const Eigen::VectorXd& x, const Eigen::VectorXd& filters, const Eigen::VectorXd& estimate,
             const Eigen::VectorXd& force) const {
    State z(size());
    for (int k = 0; k < plant_size_; ++k) z[k] = x[plant_states_[k]];
    z.segment(plant_size_, filter_size_) = filters;
    for (Eigen::Index k = 0; k < model_states_.size(); ++k) z[plant_size_ + filter_size_ + k] = estimate[model_states_[k]];
    z.tail(force.size()) = force;
    return z;
  }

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
  Eigen::VectorXi plant_states_, model_states_;  // the layouts' entries z holds
};

/// The loop at rest: the one-sample map's fixed point by Newton's method, its Jacobian
/// and spectral radius.
/// @throws std::runtime_error if Newton's method does not converge in 20 steps.
inline SampledLoopRest sampledMechanismLoopRest(const SampledMechanismLoop& loop) {
  return detail::mapRest(loop, loop.restGuess(), "the sampled loop's fixed point on the mechanism");
}

/// `controller` at rest on the mechanism `plant` (the plant by 128 RK4 steps per sample).
inline SampledLoopRest sampledMechanismLoopRest(const Mechanism<double>& plant, const MechanismController& controller) {
  return sampledMechanismLoopRest(SampledMechanismLoop(plant, controller));
}

/// The sampled loop's steady response at the samples t_k to a reference and to an
/// external tip force, each e^{j w t} along one direction (docs/mechanisms.md,
/// "Spillover"), d x d, column j the input's direction.
struct SampledMechanismResponse {
  /// H_ij = x_n,i / x_d,j, the TCP (the cart at the reference plus the deflection) [-]
  Eigen::MatrixXcd reference_to_tcp;
  /// G_ij = w_i / f_ext,j, the deflection under a force the controller does not know [m/N]
  Eigen::MatrixXcd compliance;
};

namespace detail {
/// eps cos(w t - phase) along direction j, with its first three derivatives.
struct HarmonicTip {
  double eps, w, phase;
  int j;
  void operator()(double t, TipReference& r) const {
    r.x.setZero(), r.dx.setZero(), r.ddx.setZero(), r.dddx.setZero();
    const double c = std::cos(w * t - phase), s = std::sin(w * t - phase);
    r.x[j] = eps * c, r.dx[j] = -eps * w * s, r.ddx[j] = -eps * w * w * c, r.dddx[j] = eps * w * w * w * s;
  }
};
struct HarmonicForce {
  double eps, w, phase;
  int j;
  void operator()(double t, Eigen::VectorXd& f) const {
    f.setZero();
    f[j] = eps * std::cos(w * t - phase);
  }
};
}  // namespace detail

/// The loop linearised at its rest z* (Jacobian Phi) with an input u(t) = e^{j w t}: over
/// the sample from t_k the input is e^{j w t_k} (cos w tau + j sin w tau), tau = t - t_k,
/// so that z_{k+1} - z* = Phi (z_k - z*) + e^{j w t_k} b, b = b_c + j b_s, with b_c and b_s
/// the map's derivatives in the amplitude of cos w tau and sin w tau (central
/// differences: 1e-6 m of reference, 1e-2 N of force). The steady state is
/// z_k - z* = Z e^{j w t_k}, Z = (e^{j w Ts} I - Phi)^-1 b, and its TCP deflection
/// w_i = sum_n q_in. At f = 0 this is the loop's static response.
/// @param f_hz the frequency [Hz], >= 0 and finite
/// @throws std::invalid_argument for another f_hz; std::runtime_error where the map
///         does not exist around z*.
inline SampledMechanismResponse sampledMechanismResponse(const SampledMechanismLoop& loop, const SampledLoopRest& rest,
                                                         double f_hz) {
  if (!std::isfinite(f_hz) || !(f_hz >= 0))
    throw std::invalid_argument("cablestiff: a frequency response needs a frequency >= 0 Hz, got " +
                                std::to_string(f_hz));
  const MechanismLayout l(loop.plant());
  const int d = l.directions;
  const Eigen::Index n = rest.state.size();
  const double w = 2 * 3.14159265358979323846 * f_hz;
  const Eigen::MatrixXcd M =
      std::exp(std::complex<double>(0.0, w * loop.samplePeriod())) * Eigen::MatrixXcd::Identity(n, n) -
      rest.jacobian.cast<std::complex<double>>();
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
  const auto deflection = [&](const Eigen::VectorXcd& Z, int i) {
    std::complex<double> s = 0;
    for (int m = 0; m < l.modes; ++m) s += Z[loop.plantEntry(l.mode(i, m))];
    return s;
  };
  SampledMechanismResponse r{Eigen::MatrixXcd::Zero(d, d), Eigen::MatrixXcd::Zero(d, d)};
  const double e_ref = 1e-6, e_force = 1e-2;  // [m], [N]
  const detail::HarmonicTip at_rest{0.0, w, 0.0, 0};
  for (int j = 0; j < d; ++j) {
    Eigen::VectorXd b_ref[2], b_force[2];  // cos, sin
    for (int part = 0; part < 2; ++part) {
      const double phase = part * 3.14159265358979323846 / 2;
      b_ref[part] = (loop.next(rest.state, detail::HarmonicTip{e_ref, w, phase, j}, NoTipForce{}) -
                     loop.next(rest.state, detail::HarmonicTip{-e_ref, w, phase, j}, NoTipForce{})) /
                    (2 * e_ref);
      b_force[part] = (loop.next(rest.state, at_rest, detail::HarmonicForce{e_force, w, phase, j}) -
                       loop.next(rest.state, at_rest, detail::HarmonicForce{-e_force, w, phase, j})) /
                      (2 * e_force);
    }
    const std::complex<double> J(0.0, 1.0);
    const Eigen::VectorXcd Zr = lu.solve(Eigen::VectorXcd(b_ref[0].cast<std::complex<double>>() +
                                                          J * b_ref[1].cast<std::complex<double>>()));
    const Eigen::VectorXcd Zf = lu.solve(Eigen::VectorXcd(b_force[0].cast<std::complex<double>>() +
                                                          J * b_force[1].cast<std::complex<double>>()));
    for (int i = 0; i < d; ++i) {
      r.reference_to_tcp(i, j) = (i == j ? 1.0 : 0.0) + deflection(Zr, i);
      r.compliance(i, j) = deflection(Zf, i);
    }
  }
  return r;
}

}  // namespace cablestiff
