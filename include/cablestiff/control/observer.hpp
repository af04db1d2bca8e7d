#pragma once
/// @file control/observer.hpp
/// The spec's Luenberger observer (section 2, "State observer"): the nonlinear model with
/// the known inputs plus output injection of the measured coordinates.
///   torque mode:   state (phi1, phi2, x_n, rates), measured (phi1, phi2, x_n), input currents;
///   position mode: state (x_n, x_n'), measured x_n, the commanded drive motion as input.
/// Gains place the error dynamics linearised at the pre-loaded rest exactly at
/// s^2 + 2 zeta w s + w^2 per coordinate: continuous, Lq = diag(2 zeta w) - M^-1 D and
/// Lv = diag(w^2) - M^-1 K - M^-1 D Lq; sampled (a current estimator: one RK4 step of the
/// model under the held input, then the correction), the same decoupled construction on
/// the RK4 step's Jacobian with the poles at exp(s Ts).

#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>
#include <Eigen/LU>

#include "cablestiff/control/cascade.hpp"
#include "cablestiff/linearize.hpp"
#include "cablestiff/systems.hpp"

namespace cablestiff {

/// Observer error poles (spec): w [rad/s] per coordinate, common damping ratio.
struct ObserverPoles {
  double w_phi1 = 378.0, w_phi2 = 454.0, w_xn = 529.0;
  double zeta = 0.5;
};

/// Model of the observer in each drive mode (NQ measured coordinates, 2 NQ states).
template <DriveMode Mode>
struct ObserverModel;

template <>
struct ObserverModel<DriveMode::torque> {
  static constexpr int NQ = 3;
  template <class S>
  using Input = DriveCurrents<S>;
  template <class S>
  static Eigen::Matrix<S, 6, 1> rhs(const Parameters<S>& p, const Eigen::Matrix<S, 6, 1>& x,
                                    const CartInput<S>& cart, const Input<S>& u) {
    return torqueModeRhs(p, PlantState<S>(x), cart, u);
  }
  static Eigen::Vector3d omegas(const ObserverPoles& w) { return {w.w_phi1, w.w_phi2, w.w_xn}; }
};

template <>
struct ObserverModel<DriveMode::position> {
  static constexpr int NQ = 1;
  template <class S>
  using Input = DriveMotion<S>;
  template <class S>
  static Eigen::Matrix<S, 2, 1> rhs(const Parameters<S>& p, const Eigen::Matrix<S, 2, 1>& x,
                                    const CartInput<S>& cart, const Input<S>& u) {
    return positionModeRhs(p, TipState<S>(x), cart, u);
  }
  static Eigen::Matrix<double, 1, 1> omegas(const ObserverPoles& w) {
    return Eigen::Matrix<double, 1, 1>(w.w_xn);
  }
};

/// Inputs over one sample interval for the RK4 prediction: at its start (right limit),
/// middle and end (left limit).
template <DriveMode Mode>
struct IntervalInputs {
  CartInput<double> cart[3];
  typename ObserverModel<Mode>::template Input<double> drive[3];
};

/// One classical RK4 step over h of dy/dt = f(stage, y), where stage 0, 1, 2 selects the
/// inputs at the step's start, middle and end.
template <class F, class State>
State rk4(F&& f, const State& x, double h) {
  const State k1 = f(0, x);
  const State k2 = f(1, State(x + (h / 2) * k1));
  const State k3 = f(1, State(x + (h / 2) * k2));
  const State k4 = f(2, State(x + h * k3));
  return x + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
}

/// One RK4 step of the observer model over h with the given stage inputs.
template <DriveMode Mode, class S>
Eigen::Matrix<S, 2 * ObserverModel<Mode>::NQ, 1> rk4Step(
    const Parameters<S>& p, const Eigen::Matrix<S, 2 * ObserverModel<Mode>::NQ, 1>& x, double h,
    const IntervalInputs<Mode>& in) {
  using M = ObserverModel<Mode>;
  return rk4(
      [&](int stage, const Eigen::Matrix<S, 2 * M::NQ, 1>& y) {
        return M::rhs(p, y, detail::castInput<S>(in.cart[stage]), detail::castInput<S>(in.drive[stage]));
      },
      x, h);
}

/// Luenberger observer. Continuous: rate() is the estimate's right-hand side for the
/// integrator. Sampled: step() predicts over one sample and corrects.
template <DriveMode Mode>
class Observer {
 public:
  using M = ObserverModel<Mode>;
  static constexpr int NQ = M::NQ, NX = 2 * NQ;
  using State = Eigen::Matrix<double, NX, 1>;
  using Measurement = Eigen::Matrix<double, NQ, 1>;
  using Gain = Eigen::Matrix<double, NX, NQ>;

  /// Designs the gains at the model's pre-loaded rest (cart at 0, holding input).
  /// @param sample_period 0 for the continuous observer, else Ts [s] (> 0)
  /// @throws std::invalid_argument for non-positive poles or a bad sample period.
  Observer(const Parameters<double>& model, const ObserverPoles& poles, double F2d,
           double sample_period = 0.0)
      : p_(model), Ts_(sample_period) {
    const Eigen::Matrix<double, NQ, 1> w = M::omegas(poles);
    for (int i = 0; i < NQ; ++i)
      if (!std::isfinite(w[i]) || !(w[i] > 0)) badArgument("observer pole frequency w", w[i]);
    if (!std::isfinite(poles.zeta) || !(poles.zeta >= 0) || !(poles.zeta < 1))
      badArgument("observer damping zeta (0 <= zeta < 1)", poles.zeta);
    if (!std::isfinite(sample_period) || sample_period < 0) badArgument("sample period", sample_period);
    const auto rest = preloadedRest(model, F2d);
    rest_input_ = restInput(rest);
    rest_state_ = restState(rest);
    x_ = rest_state_;
    L_ = Ts_ > 0 ? discreteGains(w, poles.zeta) : continuousGains(w, poles.zeta);
  }

  const Gain& gain() const { return L_; }
  double samplePeriod() const { return Ts_; }
  const State& estimate() const { return x_; }
  void setEstimate(const State& x) { x_ = x; }
  /// Back to the pre-loaded rest.
  void reset() { x_ = rest_state_; }
  /// The pre-loaded rest the gains were designed at.
  const State& restState() const { return rest_state_; }
  const typename M::template Input<double>& restInput() const { return rest_input_; }

  /// Continuous observer: d(x_hat)/dt = f(x_hat, u) + L (q - C x_hat).
  template <class S>
  Eigen::Matrix<S, NX, 1> rate(const Parameters<S>& p, const Eigen::Matrix<S, NX, 1>& xhat,
                               const Eigen::Matrix<S, NQ, 1>& q, const CartInput<S>& cart,
                               const typename M::template Input<S>& u) const {
    return M::rhs(p, xhat, cart, u) + injection(xhat, q);
  }

  /// The output injection L (q - C x_hat) alone, for a caller that has f(x_hat, u).
  template <class S>
  Eigen::Matrix<S, NX, 1> injection(const Eigen::Matrix<S, NX, 1>& xhat, const Eigen::Matrix<S, NQ, 1>& q) const {
    return L_.template cast<S>() * (q - xhat.template head<NQ>());
  }

  /// Sampled observer, one step: predict over Ts from the last estimate with the stage
  /// inputs, then correct with the measurement q_k.
  const State& step(const Measurement& q, const IntervalInputs<Mode>& in) {
    const State pred = rk4Step<Mode>(p_, x_, Ts_, in);
    x_ = pred + L_ * (q - pred.template head<NQ>());
    return x_;
  }

  /// The error dynamics linearised at the rest: A - L C (continuous) or (I - L C) Phi (sampled).
  Eigen::Matrix<double, NX, NX> errorDynamics() const {
    Eigen::Matrix<double, NQ, NX> Cq = Eigen::Matrix<double, NQ, NX>::Zero();
    Cq.template leftCols<NQ>().setIdentity();
    const Eigen::Matrix<double, NX, NX> J = Ts_ > 0 ? stepJacobian() : modelJacobian();
    if (Ts_ > 0) return (Eigen::Matrix<double, NX, NX>::Identity() - L_ * Cq) * J;
    return J - L_ * Cq;
  }

 private:
  [[noreturn]] static void badArgument(const char* what, double v) {
    std::ostringstream os;
    os << "cablestiff: observer " << what << " must be positive and finite, got " << v;
    throw std::invalid_argument(os.str());
  }

  static typename M::template Input<double> restInput(const PreloadedRest<double>& r) {
    if constexpr (Mode == DriveMode::torque) {
      return r.holding;
    } else {
      return DriveMotion<double>{r.state[idx::phi1], 0.0, r.state[idx::phi2], 0.0};
    }
  }
  static State restState(const PreloadedRest<double>& r) {
    if constexpr (Mode == DriveMode::torque) {
      return r.state;
    } else {
      return State::Zero();
    }
  }

  IntervalInputs<Mode> restInterval() const {
    IntervalInputs<Mode> in;
    for (int i = 0; i < 3; ++i) {
      in.cart[i] = CartInput<double>{};
      in.drive[i] = rest_input_;
    }
    return in;
  }

  Eigen::Matrix<double, NX, NX> modelJacobian() const {
    return jacobian<NX>(
        [&](const auto& x) {
          using S = typename std::decay_t<decltype(x)>::Scalar;
          return M::rhs(p_.cast<S>(), Eigen::Matrix<S, NX, 1>(x), CartInput<S>{},
                        detail::castInput<S>(rest_input_));
        },
        rest_state_);
  }

  Eigen::Matrix<double, NX, NX> stepJacobian() const {
    const IntervalInputs<Mode> in = restInterval();
    return jacobian<NX>(
        [&](const auto& x) {
          using S = typename std::decay_t<decltype(x)>::Scalar;
          return rk4Step<Mode>(p_.cast<S>(), Eigen::Matrix<S, NX, 1>(x), Ts_, in);
        },
        rest_state_);
  }

  using Block = Eigen::Matrix<double, NQ, NQ>;

  static Gain stack(const Block& top, const Block& bottom) {
    Gain L;
    for (int i = 0; i < NQ; ++i)
      for (int j = 0; j < NQ; ++j) {
        L(i, j) = top(i, j);
        L(NQ + i, j) = bottom(i, j);
      }
    return L;
  }

  Gain continuousGains(const Eigen::Matrix<double, NQ, 1>& w, double zeta) const {
    const Eigen::Matrix<double, NX, NX> A = modelJacobian();
    const Block Aq = A.template bottomLeftCorner<NQ, NQ>();   // -M^-1 K
    const Block Av = A.template bottomRightCorner<NQ, NQ>();  // -M^-1 D
    const Block Lq = Block((2 * zeta * w).asDiagonal()) + Av;
    const Block Lv = Block(w.cwiseAbs2().asDiagonal()) + Aq + Av * Lq;
    return stack(Lq, Lv);
  }

  Gain discreteGains(const Eigen::Matrix<double, NQ, 1>& w, double zeta) const {
    // Poles z = exp(s Ts) for s = w (-zeta +- j sqrt(1 - zeta^2)): z^2 - a z + b.
    Eigen::Matrix<double, NQ, 1> a, b;
    for (int i = 0; i < NQ; ++i) {
      const std::complex<double> s(-zeta * w[i], w[i] * std::sqrt(1 - zeta * zeta));
      const std::complex<double> z = std::exp(s * Ts_);
      a[i] = 2 * z.real();
      b[i] = std::norm(z);
    }
    const Eigen::Matrix<double, NX, NX> Phi = stepJacobian();
    const Block Pqq = Phi.template topLeftCorner<NQ, NQ>(), Pqv = Phi.template topRightCorner<NQ, NQ>();
    const Block Pvq = Phi.template bottomLeftCorner<NQ, NQ>(), Pvv = Phi.template bottomRightCorner<NQ, NQ>();
    const Block PqvInv = Pqv.inverse();
    // Predictor gains Lt for Phi - Lt C with the decoupled companion form; then L = Phi^-1 Lt,
    // since (I - L C) Phi and Phi - Phi L C share their eigenvalues.
    const Block Ltq = Pqq + Pqv * Pvv * PqvInv - Block(a.asDiagonal());
    const Block Ltv = Pvq - Pvv * PqvInv * (Pqq - Ltq) + PqvInv * Block(b.asDiagonal());
    return Phi.inverse() * stack(Ltq, Ltv);
  }

  Parameters<double> p_;
  double Ts_;
  typename M::template Input<double> rest_input_;
  State rest_state_;
  State x_;
  Gain L_;
};

}  // namespace cablestiff
