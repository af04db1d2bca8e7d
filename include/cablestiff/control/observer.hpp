#pragma once
/// @file control/observer.hpp
/// The Luenberger observer of docs/control.md ("The observer"): the nonlinear model with
/// the known inputs plus output injection of the measured coordinates.
///   torque mode:   state (phi1, phi2, x_n, rates), measured (phi1, phi2, x_n), input currents;
///   position mode: state (x_n, x_n'), measured x_n, the commanded drive motion as input.
/// Gains place the error dynamics linearised at the pre-loaded rest exactly at
/// s^2 + 2 zeta w s + w^2 per coordinate: continuous, Lq = diag(2 zeta w) - M^-1 D and
/// Lv = diag(w^2) - M^-1 K - M^-1 D Lq; sampled (a current estimator: one RK4 step of the
/// model under the held input, then the correction), the same decoupled construction on
/// the RK4 step's Jacobian with the poles at exp(s Ts).
///
/// The disturbance observer (ObserverKind::disturbance) adds a constant tip force f_tip
/// [N] to the state (f_tip' = 0, entering m x_n'' like the external force of plant.hpp):
/// an unmodelled constant tip force then leaves no estimate error, so the integral action
/// holds the true tip. Its gains place the error poles of the phi_i channels as above and
/// those of the x_n channel at (s^2 + 2 zeta w s + w^2)(s + w_force) (sampled: their
/// images), by Luenberger's Sylvester equation T A - F T = G C, L = T^-1 G.

#include <array>
#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>
#include <Eigen/LU>

#include "cablestiff/control/cascade.hpp"
#include "cablestiff/control/observer_design.hpp"
#include "cablestiff/jacobian.hpp"
#include "cablestiff/systems.hpp"

namespace cablestiff {

/// Observer error poles: w [rad/s] per coordinate, common damping ratio (docs/control.md).
struct ObserverPoles {
  double w_phi1 = 378.0, w_phi2 = 454.0, w_xn = 529.0;
  double zeta = 0.5;
  /// The disturbance observer's tip-force pole s = -w_force [rad/s] (beyond the paper: a
  /// force estimate settling in about 4 / w_force = 13 ms, below the x_n poles).
  double w_force = 300.0;
};

/// What the observer estimates besides the model's state.
enum class ObserverKind {
  plain,        ///< the observer of docs/control.md: the model's state
  disturbance,  ///< the model's state and a constant tip force [N]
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
/// inputs at the step's start, middle and end. The stages are combined element by
/// element: with an automatic-differentiation scalar, Eigen's expression templates cost
/// far more to compile than the loops (docs/performance.md, "Build cost").
template <class F, class State>
State rk4(F&& f, const State& x, double h) {
  const auto along = [&](const State& k, double c) {  // x + c k
    State y = x;
    for (Eigen::Index i = 0; i < x.size(); ++i) y[i] += c * k[i];
    return y;
  };
  const State k1 = f(0, x);
  const State k2 = f(1, along(k1, h / 2));
  const State k3 = f(1, along(k2, h / 2));
  const State k4 = f(2, along(k3, h));
  State y = x;
  for (Eigen::Index i = 0; i < x.size(); ++i)
    y[i] += (h / 6) * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  return y;
}

/// Luenberger observer. Continuous: rate() is the estimate's right-hand side for the
/// integrator. Sampled: step() predicts over one sample and corrects.
/// @tparam Kind plain (the model's 2 NQ states) or disturbance (and the tip force, last)
template <DriveMode Mode, ObserverKind Kind = ObserverKind::plain>
class Observer {
 public:
  using M = ObserverModel<Mode>;
  static constexpr int NQ = M::NQ;
  static constexpr int NS = 2 * NQ;                                  ///< the model's states
  static constexpr int NX = NS + (Kind == ObserverKind::disturbance);  ///< estimated states
  static constexpr int XN = NQ - 1;  ///< index of x_n among the measured coordinates
  using State = Eigen::Matrix<double, NX, 1>;
  using ModelState = Eigen::Matrix<double, NS, 1>;
  using Measurement = Eigen::Matrix<double, NQ, 1>;
  using Gain = Eigen::Matrix<double, NX, NQ>;

  /// Designs the gains at the model's pre-loaded rest (cart at 0, holding input, no tip
  /// force).
  /// @param sample_period 0 for the continuous observer, else Ts [s] (> 0)
  /// @throws std::invalid_argument for non-positive poles or a bad sample period.
  Observer(const Parameters<double>& model, const ObserverPoles& poles, double F2d,
           double sample_period = 0.0)
      : p_(model), Ts_(sample_period) {
    const Eigen::VectorXd w = M::omegas(poles);
    for (int i = 0; i < NQ; ++i)
      if (!std::isfinite(w[i]) || !(w[i] > 0)) badArgument("pole frequency w", w[i]);
    if (!std::isfinite(poles.zeta) || !(poles.zeta >= 0) || !(poles.zeta < 1))
      badArgument("damping zeta (0 <= zeta < 1)", poles.zeta);
    if (Kind == ObserverKind::disturbance && (!std::isfinite(poles.w_force) || !(poles.w_force > 0)))
      badArgument("tip-force pole w_force", poles.w_force);
    if (!std::isfinite(sample_period) || sample_period < 0) badArgument("sample period", sample_period);
    const auto rest = preloadedRest(model, F2d);
    rest_input_ = restInput(rest);
    rest_state_ = restState(rest);
    x_ = rest_state_;
    L_ = designGains(w, poles);
  }

  const Gain& gain() const { return L_; }
  double samplePeriod() const { return Ts_; }
  const State& estimate() const { return x_; }
  void setEstimate(const State& x) { x_ = x; }
  /// Back to the pre-loaded rest.
  void reset() { x_ = rest_state_; }
  /// The pre-loaded rest the gains were designed at (no tip force).
  const State& restState() const { return rest_state_; }
  const typename M::template Input<double>& restInput() const { return rest_input_; }

  /// The model's part of an estimate.
  template <class S>
  static Eigen::Matrix<S, NS, 1> modelState(const Eigen::Matrix<S, NX, 1>& xhat) {
    return xhat.template head<NS>();
  }
  /// The estimated tip force [N] (the plain observer assumes none).
  template <class S>
  static S tipForce(const Eigen::Matrix<S, NX, 1>& xhat) {
    if constexpr (Kind == ObserverKind::disturbance) {
      return xhat[NS];
    } else {
      (void)xhat;
      return S(0);
    }
  }
  /// The cart input with the estimated tip force added, for the observer's model.
  template <class S>
  static CartInput<S> withTipForce(CartInput<S> cart, const Eigen::Matrix<S, NX, 1>& xhat) {
    cart.f_tip += tipForce(xhat);
    return cart;
  }

  /// Continuous observer: d(x_hat)/dt = f(x_hat, u) + L (q - C x_hat).
  template <class S>
  Eigen::Matrix<S, NX, 1> rate(const Parameters<S>& p, const Eigen::Matrix<S, NX, 1>& xhat,
                               const Eigen::Matrix<S, NQ, 1>& q, const CartInput<S>& cart,
                               const typename M::template Input<S>& u) const {
    Eigen::Matrix<S, NX, 1> d = modelRate(p, xhat, cart, u);
    addInjection(xhat, q, d);
    return d;
  }

  /// The same for a caller that has the model's rates f(x_hat, u) (with the estimated tip
  /// force, see withTipForce).
  template <class S>
  Eigen::Matrix<S, NX, 1> rate(const Eigen::Matrix<S, NS, 1>& model_rates, const Eigen::Matrix<S, NX, 1>& xhat,
                               const Eigen::Matrix<S, NQ, 1>& q) const {
    Eigen::Matrix<S, NX, 1> d;
    d.template head<NS>() = model_rates;
    if constexpr (Kind == ObserverKind::disturbance) d[NS] = S(0);  // f_tip' = 0
    addInjection(xhat, q, d);
    return d;
  }

  /// Sampled observer, one step: predict over the interval h [s] (Ts by default) from the
  /// last estimate with the stage inputs, then correct with the measurement q_k. The gain
  /// stays the one designed for Ts.
  const State& step(const Measurement& q, const IntervalInputs<Mode>& in, double h) {
    const State pred = propagate(p_, x_, in, h);
    x_ = pred;
    addInjection(pred, q, x_);
    return x_;
  }
  const State& step(const Measurement& q, const IntervalInputs<Mode>& in) { return step(q, in, Ts_); }

  /// The prediction alone over h [s], for a sample whose measurement is not usable.
  const State& predict(const IntervalInputs<Mode>& in, double h) {
    x_ = propagate(p_, x_, in, h);
    return x_;
  }

  /// The error dynamics linearised at the rest: A - L C (continuous) or (I - L C) Phi (sampled).
  Eigen::Matrix<double, NX, NX> errorDynamics() const {
    const Eigen::MatrixXd J = Ts_ > 0 ? stepJacobian() : modelJacobian();
    const Eigen::MatrixXd LC = detail::product(Eigen::MatrixXd(L_), measuredCoordinates(NQ, NX));
    if (Ts_ > 0) return detail::product(Eigen::MatrixXd(Eigen::MatrixXd::Identity(NX, NX) - LC), J);
    return J - LC;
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
    State x = State::Zero();
    if constexpr (Mode == DriveMode::torque) x.template head<NS>() = r.state;
    return x;
  }

  // Adds the output injection L (q - C x_hat) to d, element by element (an Eigen product
  // with an automatic-differentiation scalar costs far more to compile).
  template <class S>
  void addInjection(const Eigen::Matrix<S, NX, 1>& xhat, const Eigen::Matrix<S, NQ, 1>& q,
                    Eigen::Matrix<S, NX, 1>& d) const {
    std::array<S, NQ> e;
    for (int j = 0; j < NQ; ++j) e[j] = q[j] - xhat[j];
    for (int i = 0; i < NX; ++i) {
      S s = L_(i, 0) * e[0];
      for (int j = 1; j < NQ; ++j) s += L_(i, j) * e[j];
      d[i] += s;
    }
  }

  // The observer's model: the plant model with the estimated tip force, f_tip' = 0.
  template <class S>
  static Eigen::Matrix<S, NX, 1> modelRate(const Parameters<S>& p, const Eigen::Matrix<S, NX, 1>& x,
                                           const CartInput<S>& cart, const typename M::template Input<S>& u) {
    Eigen::Matrix<S, NX, 1> d;
    d.template head<NS>() = M::rhs(p, modelState(x), withTipForce(cart, x), u);
    if constexpr (Kind == ObserverKind::disturbance) d[NS] = S(0);
    return d;
  }

  // One RK4 step of the observer's model over h with the stage inputs.
  template <class S>
  static Eigen::Matrix<S, NX, 1> propagate(const Parameters<S>& p, const Eigen::Matrix<S, NX, 1>& x,
                                           const IntervalInputs<Mode>& in, double h) {
    return rk4(
        [&](int stage, const Eigen::Matrix<S, NX, 1>& y) {
          return modelRate(p, y, detail::castInput<S>(in.cart[stage]), detail::castInput<S>(in.drive[stage]));
        },
        x, h);
  }

  IntervalInputs<Mode> restInterval() const {
    IntervalInputs<Mode> in;
    for (int i = 0; i < 3; ++i) {
      in.cart[i] = CartInput<double>{};
      in.drive[i] = rest_input_;
    }
    return in;
  }

  Eigen::MatrixXd modelJacobian() const {
    return jacobian<NX>(
        [&](const auto& x) {
          using S = typename std::decay_t<decltype(x)>::Scalar;
          return modelRate(p_.cast<S>(), Eigen::Matrix<S, NX, 1>(x), CartInput<S>{},
                           detail::castInput<S>(rest_input_));
        },
        rest_state_);
  }

  Eigen::MatrixXd stepJacobian() const {
    const IntervalInputs<Mode> in = restInterval();
    return jacobian<NX>(
        [&](const auto& x) {
          using S = typename std::decay_t<decltype(x)>::Scalar;
          return propagate(p_.cast<S>(), Eigen::Matrix<S, NX, 1>(x), in, Ts_);
        },
        rest_state_);
  }

  Gain designGains(const Eigen::VectorXd& w, const ObserverPoles& poles) const {
    if constexpr (Kind == ObserverKind::plain) {
      if (Ts_ > 0) return sampledDecoupledObserverGain(stepJacobian(), w, poles.zeta, Ts_);
      return decoupledObserverGain(modelJacobian(), w, poles.zeta);
    } else {
      return disturbanceGains(w, poles.zeta, poles.w_force);
    }
  }

  // The pole s of a coordinate's error, as used: s itself or, sampled, z = exp(s Ts).
  std::complex<double> image(std::complex<double> s) const {
    return Ts_ > 0 ? std::exp(s * Ts_) : s;
  }

  // The disturbance observer's gains (luenbergerObserverGain): the phi_i errors at
  // s^2 + 2 zeta w_i s + w_i^2, x_n's at that times (s + w_force) (sampled: their images),
  // solved in scaled states (rates over w_i, the force over m w_xn^2; continuous: time in
  // units of 1 / w_xn), which keeps T well conditioned. Sampled, the current estimator's
  // gain is Phi^-1 times the predictor's.
  Gain disturbanceGains(const Eigen::VectorXd& w, double zeta, double w_force) const {
    const bool sampled = Ts_ > 0;
    const double w0 = sampled ? 1.0 : w[XN];  // time scale
    Eigen::MatrixXd poly = Eigen::MatrixXd::Zero(NQ, 3);  // lowest coefficient first
    Eigen::VectorXi degree = Eigen::VectorXi::Constant(NQ, 2);
    for (int i = 0; i < NQ; ++i) {
      const std::complex<double> z = image(secondOrderPole(w[i], zeta)) / w0;
      const double c0 = std::norm(z), c1 = -2 * z.real();  // x^2 + c1 x + c0
      poly(i, 0) = c0, poly(i, 1) = c1;
      if (i == XN) {  // times (x - r)
        const double r = image(std::complex<double>(-w_force, 0.0)).real() / w0;
        poly.row(i) << -r * c0, c0 - r * c1, c1 - r;
        degree[i] = 3;
      }
    }
    Eigen::MatrixXd F, G;
    companionErrorDynamics(poly, degree, F, G);
    const Eigen::MatrixXd A = sampled ? stepJacobian() : modelJacobian();
    Eigen::VectorXd d(NX);  // scaled state = d .* state
    for (int i = 0; i < NQ; ++i) d[i] = 1.0, d[NQ + i] = 1.0 / w[i];
    d[NS] = 1.0 / (p_.m * w[XN] * w[XN]);
    const Eigen::MatrixXd As = d.asDiagonal() * A * d.cwiseInverse().asDiagonal() / w0;
    const Eigen::MatrixXd Lt = w0 * d.cwiseInverse().asDiagonal() *
                               luenbergerObserverGain(As, measuredCoordinates(NQ, NX), F, G);
    if (sampled) return detail::solve(Eigen::FullPivLU<Eigen::MatrixXd>(A), Lt);
    return Lt;
  }

  Parameters<double> p_;
  double Ts_;
  typename M::template Input<double> rest_input_;
  State rest_state_;
  State x_;
  Gain L_;
};

}  // namespace cablestiff
