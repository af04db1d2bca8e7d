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
///
/// The disturbance observer (ObserverKind::disturbance) adds a constant tip force f_tip
/// [N] to the state (f_tip' = 0, entering m x_n'' like the external force of plant.hpp):
/// an unmodelled constant tip force then leaves no estimate error, so the integral action
/// holds the true tip. Its gains place the error poles of the phi_i channels as above and
/// those of the x_n channel at (s^2 + 2 zeta w s + w^2)(s + w_force) (sampled: their
/// images), by Luenberger's Sylvester equation T A - F T = G C, L = T^-1 G.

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
  /// The disturbance observer's tip-force pole s = -w_force [rad/s] (not in the spec: a
  /// force estimate settling in about 4 / w_force = 13 ms, below the x_n poles).
  double w_force = 300.0;
};

/// What the observer estimates besides the model's state.
enum class ObserverKind {
  plain,        ///< the spec's observer: the model's state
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
/// inputs at the step's start, middle and end.
template <class F, class State>
State rk4(F&& f, const State& x, double h) {
  const State k1 = f(0, x);
  const State k2 = f(1, State(x + (h / 2) * k1));
  const State k3 = f(1, State(x + (h / 2) * k2));
  const State k4 = f(2, State(x + h * k3));
  return x + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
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
    const Eigen::Matrix<double, NQ, 1> w = M::omegas(poles);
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
    if constexpr (Kind == ObserverKind::plain)
      L_ = Ts_ > 0 ? discreteGains(w, poles.zeta) : continuousGains(w, poles.zeta);
    else
      L_ = disturbanceGains(w, poles.zeta, poles.w_force);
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
    return modelRate(p, xhat, cart, u) + injection(xhat, q);
  }

  /// The same for a caller that has the model's rates f(x_hat, u) (with the estimated tip
  /// force, see withTipForce).
  template <class S>
  Eigen::Matrix<S, NX, 1> rate(const Eigen::Matrix<S, NS, 1>& model_rates, const Eigen::Matrix<S, NX, 1>& xhat,
                               const Eigen::Matrix<S, NQ, 1>& q) const {
    Eigen::Matrix<S, NX, 1> d;
    d.template head<NS>() = model_rates;
    if constexpr (Kind == ObserverKind::disturbance) d[NS] = S(0);  // f_tip' = 0
    return d + injection(xhat, q);
  }

  /// The output injection L (q - C x_hat).
  template <class S>
  Eigen::Matrix<S, NX, 1> injection(const Eigen::Matrix<S, NX, 1>& xhat, const Eigen::Matrix<S, NQ, 1>& q) const {
    return L_.template cast<S>() * (q - xhat.template head<NQ>());
  }

  /// Sampled observer, one step: predict over Ts from the last estimate with the stage
  /// inputs, then correct with the measurement q_k.
  const State& step(const Measurement& q, const IntervalInputs<Mode>& in) {
    const State pred = predict(p_, x_, in);
    x_ = pred + L_ * (q - pred.template head<NQ>());
    return x_;
  }

  /// The error dynamics linearised at the rest: A - L C (continuous) or (I - L C) Phi (sampled).
  Eigen::Matrix<double, NX, NX> errorDynamics() const {
    const Eigen::Matrix<double, NX, NX> J = Ts_ > 0 ? stepJacobian() : modelJacobian();
    if (Ts_ > 0) return (Eigen::Matrix<double, NX, NX>::Identity() - L_ * measuredRows()) * J;
    return J - L_ * measuredRows();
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

  static Eigen::Matrix<double, NQ, NX> measuredRows() {
    Eigen::Matrix<double, NQ, NX> C = Eigen::Matrix<double, NQ, NX>::Zero();
    C.template leftCols<NQ>().setIdentity();
    return C;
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

  // One RK4 step of the observer's model over Ts with the stage inputs.
  template <class S>
  Eigen::Matrix<S, NX, 1> predict(const Parameters<S>& p, const Eigen::Matrix<S, NX, 1>& x,
                                  const IntervalInputs<Mode>& in) const {
    return rk4(
        [&](int stage, const Eigen::Matrix<S, NX, 1>& y) {
          return modelRate(p, y, detail::castInput<S>(in.cart[stage]), detail::castInput<S>(in.drive[stage]));
        },
        x, Ts_);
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
          return modelRate(p_.cast<S>(), Eigen::Matrix<S, NX, 1>(x), CartInput<S>{},
                           detail::castInput<S>(rest_input_));
        },
        rest_state_);
  }

  Eigen::Matrix<double, NX, NX> stepJacobian() const {
    const IntervalInputs<Mode> in = restInterval();
    return jacobian<NX>(
        [&](const auto& x) {
          using S = typename std::decay_t<decltype(x)>::Scalar;
          return predict(p_.cast<S>(), Eigen::Matrix<S, NX, 1>(x), in);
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

  // The pole s of a coordinate's error, as used: s itself or, sampled, z = exp(s Ts).
  std::complex<double> image(std::complex<double> s) const { return Ts_ > 0 ? std::exp(s * Ts_) : s; }
  static std::complex<double> pole(double w, double zeta) {
    return {-zeta * w, w * std::sqrt(1 - zeta * zeta)};
  }

  Gain discreteGains(const Eigen::Matrix<double, NQ, 1>& w, double zeta) const {
    // Poles z = exp(s Ts) for s = w (-zeta +- j sqrt(1 - zeta^2)): z^2 - a z + b.
    Eigen::Matrix<double, NQ, 1> a, b;
    for (int i = 0; i < NQ; ++i) {
      const std::complex<double> z = image(pole(w[i], zeta));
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

  // Disturbance observer: Luenberger's construction. F is block diagonal, one companion
  // block per measured coordinate with its error polynomial (x_n's third order with the
  // force pole), G feeds each block's last row from its coordinate. T solves
  // T A - F T = G C (A: the model's Jacobian, or sampled the RK4 step's); then
  // A - T^-1 G C = T^-1 F T has F's eigenvalues. Solved in scaled states (rates over w_i,
  // the force over m w_xn^2; continuous: time in units of 1 / w_xn), which keeps T well
  // conditioned. Sampled, the current estimator's gain is Phi^-1 times the predictor's
  // (see discreteGains).
  Gain disturbanceGains(const Eigen::Matrix<double, NQ, 1>& w, double zeta, double w_force) const {
    using Square = Eigen::Matrix<double, NX, NX>;
    const bool sampled = Ts_ > 0;
    const double w0 = sampled ? 1.0 : w[XN];  // time scale
    Square F = Square::Zero();
    Gain G = Gain::Zero();
    int row = 0;
    for (int i = 0; i < NQ; ++i) {
      const std::complex<double> z = image(pole(w[i], zeta)) / w0;
      // Characteristic polynomial coefficients, lowest first: (x^2 - 2 Re z x + |z|^2)(x - r).
      Eigen::Vector4d c(std::norm(z), -2 * z.real(), 1.0, 0.0);
      int n = 2;
      if (i == XN) {
        const double r = image(std::complex<double>(-w_force, 0.0)).real() / w0;
        c = Eigen::Vector4d(-r * c[0], c[0] - r * c[1], c[1] - r, 1.0);
        n = 3;
      }
      for (int k = 0; k + 1 < n; ++k) F(row + k, row + k + 1) = 1.0;
      for (int k = 0; k < n; ++k) F(row + n - 1, row + k) = -c[k];
      G(row + n - 1, i) = 1.0;
      row += n;
    }
    const Square A = sampled ? stepJacobian() : modelJacobian();
    Eigen::Matrix<double, NX, 1> d;  // scaled state = d .* state
    for (int i = 0; i < NQ; ++i) d[i] = 1.0, d[NQ + i] = 1.0 / w[i];
    d[NS] = 1.0 / (p_.m * w[XN] * w[XN]);
    const Square As = d.asDiagonal() * A * d.cwiseInverse().asDiagonal() / w0;
    const Eigen::Matrix<double, NQ, NX> C = measuredRows();  // unchanged by the scaling
    // vec(T As - F T) = (As^T (x) I - I (x) F) vec(T), column-major vec.
    using Big = Eigen::Matrix<double, NX * NX, NX * NX>;
    Big K = Big::Zero();
    for (int i = 0; i < NX; ++i)
      for (int j = 0; j < NX; ++j) {
        K.block(i * NX, j * NX, NX, NX).diagonal().setConstant(As(j, i));
        if (i == j) K.block(i * NX, j * NX, NX, NX) -= F;
      }
    const Square GC = G * C;
    const Eigen::Matrix<double, NX * NX, 1> t =
        K.fullPivLu().solve(Eigen::Map<const Eigen::Matrix<double, NX * NX, 1>>(GC.data()));
    const Eigen::FullPivLU<Square> T(Eigen::Map<const Square>(t.data()));
    if (!T.isInvertible())
      throw std::invalid_argument("cablestiff: disturbance observer: the tip force is not observable at these poles");
    const Gain Lt = w0 * d.cwiseInverse().asDiagonal() * T.solve(G);
    return sampled ? Gain(A.inverse() * Lt) : Lt;
  }

  Parameters<double> p_;
  double Ts_;
  typename M::template Input<double> rest_input_;
  State rest_state_;
  State x_;
  Gain L_;
};

}  // namespace cablestiff
