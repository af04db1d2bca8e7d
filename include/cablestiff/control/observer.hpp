#pragma once
/// @file control/observer.hpp
/// The library's two observers of the sampled and the continuous loop (docs/control.md,
/// "The observer"): the nonlinear model with the known inputs plus output injection of
/// the measured coordinates.
///   torque mode:   state (phi1, phi2, x_n, rates), measured (phi1, phi2, x_n), input currents;
///   position mode: state (x_n, x_n'), measured x_n, the commanded drive motion as input.
/// LuenbergerObserver estimates the model's state. DisturbanceObserver adds a constant tip
/// force f_tip [N] (f_tip' = 0, entering m x_n'' like the external force of plant.hpp): an
/// unmodelled constant tip force then leaves no estimate error, so the integral action
/// holds the true tip.
///
/// Either takes its gain from the caller (a steady-state Kalman gain, say) or from
/// placeObserverPoles, which designs it at the model's pre-loaded rest: the plain
/// observer's error at s^2 + 2 zeta w s + w^2 per coordinate exactly (continuous:
/// Lq = diag(2 zeta w) - M^-1 D, Lv = diag(w^2) - M^-1 K - M^-1 D Lq; sampled, a current
/// estimator of one RK4 step under the held input and the correction: the same
/// decoupled construction on the RK4 step's Jacobian with the poles at exp(s Ts)); the
/// disturbance observer's phi_i channels as above and its x_n channel at
/// (s^2 + 2 zeta w s + w^2)(s + w_force) (sampled: their images), by Luenberger's
/// Sylvester equation T A - F T = G C, L = T^-1 G.

#include <array>
#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

#include "cablestiff/control/cascade.hpp"
#include "cablestiff/control/observer_design.hpp"
#include "cablestiff/jacobian.hpp"
#include "cablestiff/systems.hpp"

namespace cablestiff {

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

namespace detail {

[[noreturn]] inline void badObserverArgument(const char* what, double v, const char* must = "positive and finite") {
  std::ostringstream os;
  os << "cablestiff: observer " << what << " must be " << must << ", got " << v;
  throw std::invalid_argument(os.str());
}

/// An observer's sample period [s]: 0 (continuous) or positive, finite.
inline double checkedSamplePeriod(double Ts) {
  if (!std::isfinite(Ts) || Ts < 0) badObserverArgument("sample period", Ts, ">= 0 s (0: continuous) and finite");
  return Ts;
}

/// The model-based observer both library observers are: the model's 2 NQ states and, with
/// `WithTipForce`, a constant tip force last. Continuous: rate() is the estimate's
/// right-hand side for the integrator. Sampled: step() predicts over one interval and
/// corrects.
template <DriveMode Mode, bool WithTipForce>
class ModelObserver {
 public:
  using M = ObserverModel<Mode>;
  static constexpr DriveMode mode = Mode;
  static constexpr int NQ = M::NQ;
  static constexpr int NS = 2 * NQ;               ///< the model's states
  static constexpr int NX = NS + WithTipForce;    ///< estimated states
  static constexpr int XN = NQ - 1;  ///< index of x_n among the measured coordinates
  using State = Eigen::Matrix<double, NX, 1>;
  using ModelState = Eigen::Matrix<double, NS, 1>;
  using Measurement = Eigen::Matrix<double, NQ, 1>;
  using Gain = Eigen::Matrix<double, NX, NQ>;
  using Input = typename M::template Input<double>;

  /// An observer of `model` with the gain L, started at the model's pre-loaded rest.
  /// @param sample_period 0 for the continuous observer, else Ts [s] (> 0)
  /// @throws std::invalid_argument for a bad sample period, pre-load or a gain that is
  ///         not finite.
  ModelObserver(const Parameters<double>& model, double F2d, double sample_period, const Gain& L)
      : p_(model), F2d_(F2d), Ts_(checkedSamplePeriod(sample_period)), L_(L) {
    for (Eigen::Index i = 0; i < L.size(); ++i)
      if (!std::isfinite(L(i))) badObserverArgument("gain entry", L(i), "finite");
    const auto rest = preloadedRest(model, F2d);
    rest_input_ = restInput(rest);
    rest_state_ = restState(rest);
    x_ = rest_state_;
  }

  const Gain& gain() const { return L_; }
  double samplePeriod() const { return Ts_; }
  const State& estimate() const { return x_; }
  void setEstimate(const State& x) { x_ = x; }
  /// Back to the pre-loaded rest.
  void reset() { x_ = rest_state_; }
  /// The pre-loaded rest the observer starts at (no tip force).
  const State& restState() const { return rest_state_; }
  const Input& restInput() const { return rest_input_; }

  /// The model's part of an estimate.
  template <class S>
  static Eigen::Matrix<S, NS, 1> modelState(const Eigen::Matrix<S, NX, 1>& xhat) {
    return xhat.template head<NS>();
  }
  /// The estimated tip force [N] (the plain observer assumes none).
  template <class S>
  static S tipForce(const Eigen::Matrix<S, NX, 1>& xhat) {
    if constexpr (WithTipForce) {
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
    if constexpr (WithTipForce) d[NS] = S(0);  // f_tip' = 0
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

  /// The observer's model linearised at the pre-loaded rest of `model` with pre-load F2d:
  /// its Jacobian (Ts = 0) or the Jacobian of its one-step map over Ts (the RK4 step with
  /// the held rest input), exact by automatic differentiation.
  static Eigen::MatrixXd linearisedAtRest(const Parameters<double>& model, double F2d, double Ts) {
    const auto rest = preloadedRest(model, F2d);
    const Input u = restInput(rest);
    if (Ts > 0) {
      IntervalInputs<Mode> in;
      for (int i = 0; i < 3; ++i) in.cart[i] = CartInput<double>{}, in.drive[i] = u;
      return jacobian<NX>(
          [&](const auto& x) {
            using S = typename std::decay_t<decltype(x)>::Scalar;
            return propagate(model.cast<S>(), Eigen::Matrix<S, NX, 1>(x), in, Ts);
          },
          restState(rest));
    }
    return jacobian<NX>(
        [&](const auto& x) {
          using S = typename std::decay_t<decltype(x)>::Scalar;
          return modelRate(model.cast<S>(), Eigen::Matrix<S, NX, 1>(x), CartInput<S>{}, detail::castInput<S>(u));
        },
        restState(rest));
  }

  /// The error dynamics linearised at the rest: A - L C (continuous) or (I - L C) Phi (sampled).
  Eigen::Matrix<double, NX, NX> errorDynamics() const {
    const Eigen::MatrixXd J = linearisedAtRest(p_, F2d_, Ts_);
    const Eigen::MatrixXd LC = detail::product(Eigen::MatrixXd(L_), measuredCoordinates(NQ, NX));
    if (Ts_ > 0) return detail::product(Eigen::MatrixXd(Eigen::MatrixXd::Identity(NX, NX) - LC), J);
    return J - LC;
  }

 private:

  static Input restInput(const PreloadedRest<double>& r) {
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
    if constexpr (WithTipForce) d[NS] = S(0);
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

  Parameters<double> p_;
  double F2d_;
  double Ts_;
  Gain L_;
  Input rest_input_;
  State rest_state_;
  State x_;
};

}  // namespace detail

/// The observer of docs/control.md: the model's state (2 NQ states).
template <DriveMode Mode>
class LuenbergerObserver : public detail::ModelObserver<Mode, false> {
  using Base = detail::ModelObserver<Mode, false>;

 public:
  using Base::Base;
  /// With the gain of placeObserverPoles for `poles`.
  LuenbergerObserver(const Parameters<double>& model, const ObserverPoles& poles, double F2d,
                     double sample_period = 0.0);
};

/// The model's state and a constant tip force [N], last (2 NQ + 1 states).
template <DriveMode Mode>
class DisturbanceObserver : public detail::ModelObserver<Mode, true> {
  using Base = detail::ModelObserver<Mode, true>;

 public:
  using Base::Base;
  /// With the gain of placeObserverPoles for `poles`.
  DisturbanceObserver(const Parameters<double>& model, const ObserverPoles& poles, double F2d,
                      double sample_period = 0.0);
};

namespace detail {

// The disturbance observer's gain (luenbergerObserverGain) for the linearisation A: the
// phi_i errors at s^2 + 2 zeta w_i s + w_i^2, x_n's at that times (s + w_force)
// (sampled: their images), solved in scaled states (rates over w_i, the force over
// m w_xn^2; continuous: time in units of 1 / w_xn), which keeps T well conditioned.
// Sampled, the current estimator's gain is Phi^-1 times the predictor's.
template <int NQ>
Eigen::MatrixXd disturbanceGain(const Eigen::MatrixXd& A, const Eigen::VectorXd& w, double zeta, double w_force,
                                double m, double Ts) {
  constexpr int NS = 2 * NQ, NX = NS + 1, XN = NQ - 1;
  const bool sampled = Ts > 0;
  const auto image = [&](std::complex<double> s) { return sampled ? std::exp(s * Ts) : s; };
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
  Eigen::VectorXd d(NX);  // scaled state = d .* state
  for (int i = 0; i < NQ; ++i) d[i] = 1.0, d[NQ + i] = 1.0 / w[i];
  d[NS] = 1.0 / (m * w[XN] * w[XN]);
  const Eigen::MatrixXd As = d.asDiagonal() * A * d.cwiseInverse().asDiagonal() / w0;
  const Eigen::MatrixXd Lt =
      w0 * d.cwiseInverse().asDiagonal() * luenbergerObserverGain(As, measuredCoordinates(NQ, NX), F, G);
  if (sampled) return detail::solve(Eigen::FullPivLU<Eigen::MatrixXd>(A), Lt);
  return Lt;
}
}  // namespace detail

/// The gain of observer type `Observer` (LuenbergerObserver<Mode> or
/// DisturbanceObserver<Mode>) that places its error poles at `poles`, designed at the
/// pre-loaded rest of `model` with pre-load F2d [N] (cart at 0, holding input, no tip
/// force); continuous for sample_period 0, else the current estimator for Ts [s].
/// @throws std::invalid_argument for non-positive poles, a damping outside [0, 1) or a
///         bad sample period.
template <class Observer>
typename Observer::Gain placeObserverPoles(const Parameters<double>& model, const ObserverPoles& poles, double F2d,
                                           double sample_period = 0.0) {
  constexpr int NQ = Observer::NQ;
  constexpr bool with_force = Observer::NX > Observer::NS;
  const Eigen::VectorXd w = ObserverModel<Observer::mode>::omegas(poles);
  for (int i = 0; i < NQ; ++i)
    if (!std::isfinite(w[i]) || !(w[i] > 0)) detail::badObserverArgument("pole frequency w", w[i]);
  if (!std::isfinite(poles.zeta) || !(poles.zeta >= 0) || !(poles.zeta < 1))
    detail::badObserverArgument("damping zeta (0 <= zeta < 1)", poles.zeta);
  if (with_force && (!std::isfinite(poles.w_force) || !(poles.w_force > 0)))
    detail::badObserverArgument("tip-force pole w_force", poles.w_force);
  detail::checkedSamplePeriod(sample_period);
  const Eigen::MatrixXd A = Observer::linearisedAtRest(model, F2d, sample_period);
  if constexpr (with_force) {
    return detail::disturbanceGain<NQ>(A, w, poles.zeta, poles.w_force, model.m, sample_period);
  } else {
    if (sample_period > 0) return sampledDecoupledObserverGain(A, w, poles.zeta, sample_period);
    return decoupledObserverGain(A, w, poles.zeta);
  }
}

template <DriveMode Mode>
LuenbergerObserver<Mode>::LuenbergerObserver(const Parameters<double>& model, const ObserverPoles& poles, double F2d,
                                             double sample_period)
    : Base(model, F2d, sample_period, placeObserverPoles<LuenbergerObserver>(model, poles, F2d, sample_period)) {}

template <DriveMode Mode>
DisturbanceObserver<Mode>::DisturbanceObserver(const Parameters<double>& model, const ObserverPoles& poles,
                                               double F2d, double sample_period)
    : Base(model, F2d, sample_period, placeObserverPoles<DisturbanceObserver>(model, poles, F2d, sample_period)) {}

/// What the loops need of an observer (docs/control.md, "Your own observer"), checked at
/// compile time with one message per requirement.
namespace detail {
template <class O, class = void>
struct hasObserverTypes : std::false_type {};
template <class O>
struct hasObserverTypes<O, std::void_t<typename O::State, typename O::Measurement, typename O::ModelState,
                                       decltype(O::NQ + O::NS + O::NX)>> : std::true_type {};

template <class O, DriveMode Mode, class = void>
struct hasSampledStep : std::false_type {};
template <class O, DriveMode Mode>
struct hasSampledStep<
    O, Mode,
    std::void_t<decltype(std::declval<O&>().step(std::declval<const typename O::Measurement&>(),
                                                 std::declval<const IntervalInputs<Mode>&>(), 0.0)),
                decltype(std::declval<O&>().predict(std::declval<const IntervalInputs<Mode>&>(), 0.0))>>
    : std::true_type {};

template <class O, class = void>
struct hasEstimateAccess : std::false_type {};
template <class O>
struct hasEstimateAccess<
    O, std::void_t<decltype(std::declval<const O&>().estimate()),
                   decltype(std::declval<O&>().setEstimate(std::declval<const typename O::State&>())),
                   decltype(std::declval<const O&>().restState()), decltype(std::declval<const O&>().restInput()),
                   decltype(O::modelState(std::declval<const typename O::State&>())),
                   decltype(O::tipForce(std::declval<const typename O::State&>()))>> : std::true_type {};

template <class O, class = void>
struct hasSamplePeriod : std::false_type {};
template <class O>
struct hasSamplePeriod<O, std::void_t<decltype(std::declval<const O&>().samplePeriod())>> : std::true_type {};

template <class O, DriveMode Mode, class = void>
struct hasContinuousRate : std::false_type {};
template <class O, DriveMode Mode>
struct hasContinuousRate<
    O, Mode,
    std::void_t<decltype(std::declval<const O&>().rate(
                    std::declval<const Parameters<double>&>(), std::declval<const typename O::State&>(),
                    std::declval<const typename O::Measurement&>(), std::declval<const CartInput<double>&>(),
                    std::declval<const typename ObserverModel<Mode>::template Input<double>&>())),
                decltype(std::declval<const O&>().rate(std::declval<const typename O::ModelState&>(),
                                                       std::declval<const typename O::State&>(),
                                                       std::declval<const typename O::Measurement&>())),
                decltype(O::modelState(std::declval<const typename O::State&>())),
                decltype(O::withTipForce(std::declval<CartInput<double>>(), std::declval<const typename O::State&>()))>>
    : std::true_type {};

template <class O, DriveMode Mode>
constexpr bool fitsMode() {
  if constexpr (hasObserverTypes<O>::value) {
    return O::NQ == ObserverModel<Mode>::NQ && O::NS == 2 * O::NQ && O::NX >= O::NS;
  } else {
    return true;  // hasObserverTypes says what is missing
  }
}

// The types and sizes both kinds of observer need.
template <class O, DriveMode Mode>
struct ObserverLayoutCheck {
  static_assert(hasObserverTypes<O>::value,
                "cablestiff: an observer needs the types State, Measurement, ModelState and the sizes NQ, NS, NX");
  static_assert(fitsMode<O, Mode>(),
                "cablestiff: the observer's NQ must be the drive mode's measured coordinates (torque 3, position "
                "1), NS = 2 NQ model states first, NX >= NS");
};
}  // namespace detail

/// Checks at compile time that O is a sampled observer for drive mode Mode.
template <class O, DriveMode Mode>
struct SampledObserverCheck : detail::ObserverLayoutCheck<O, Mode> {
  static_assert(detail::hasSampledStep<O, Mode>::value,
                "cablestiff: a sampled observer needs step(q, IntervalInputs<Mode>, h) and predict(IntervalInputs<Mode>, h)");
  static_assert(detail::hasEstimateAccess<O>::value,
                "cablestiff: an observer needs estimate(), setEstimate(x), restState(), restInput() and static "
                "modelState(x), tipForce(x)");
  static constexpr bool value = true;
};

/// Checks at compile time that O is a continuous observer for drive mode Mode.
template <class O, DriveMode Mode>
struct ContinuousObserverCheck : detail::ObserverLayoutCheck<O, Mode> {
  static_assert(detail::hasContinuousRate<O, Mode>::value,
                "cablestiff: a continuous observer needs rate(p, x, q, cart, u), rate(model_rates, x, q) and static "
                "modelState(x), withTipForce(cart, x), templated on the scalar");
  static constexpr bool value = true;
};

}  // namespace cablestiff
