#pragma once
/// @file control/controller.hpp
/// The sampled-data cascade for a real 1 kHz loop (docs/control.md, "The sampled-data
/// loop"): measurements in, currents (torque mode) or servo commands (position mode) out.
/// PreloadController (drive 2) and TcpTrackingController (drive 1) hold the filter states;
/// CascadeController runs them with the observer in this order:
///   1. observer: RK4 prediction under the held input, correction with q_k;
///   2. filters: trapezoidal rule from t_{k-1} to t_k (f affine in c: an exact solve;
///      position mode at the command: repeated with the drives at c_k);
///   3. outputs from c_k, m_k and r_k+, with phi_d'' along the model's flow;
///   4. hold them until t_{k+1} (or, with the computation delay, from t_{k+1} to t_{k+2}).
/// Steps 1 and 2 span the real interval t_k - t_{k-1}. step() allocates nothing and lets
/// no exception out: what it could not use is flagged in the command's status.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

#include "cablestiff/control/cascade.hpp"
#include "cablestiff/control/drive_mode.hpp"
#include "cablestiff/control/observer.hpp"
#include "cablestiff/control/step_status.hpp"

namespace cablestiff {

/// Drive 2's loop (eqs. 21-29): the pre-load filter state phi2d. The model is passed to
/// each call (the state alone is held, so that the controller copies and moves freely).
class PreloadController {
 public:
  explicit PreloadController(const CascadeModel<double>& model) { reset(model); }
  /// phi2d at the pre-loaded rest.
  void reset(const CascadeModel<double>& model) {
    phi2d_ = preloadedRest(model.p, model.F2d).state[idx::phi2];
  }
  double phi2d() const { return phi2d_; }
  void setPhi2d(double v) { phi2d_ = v; }
  /// Trapezoidal step over h [s] to t_k: phi2d_k = phi2d + h/2 (f_prev + f2(phi2d_k, m_k))
  /// with f2 of eq. 24 at cable 2's measured state `c2`, solved exactly since f2 is affine
  /// in phi2d with slope preloadFilterSlope.
  void advance(const CascadeModel<double>& model, double h, double f_prev, const CableState<double>& c2) {
    const double f0 = preloadFilterRate(model.p, model.F2d, phi2d_, c2);
    phi2d_ += h / 2 * (f_prev + f0) / (1 - h / 2 * preloadFilterSlope(model.p));
  }

 private:
  double phi2d_ = 0;
};

/// Drive 1's loop (eqs. 30-40): the TCP filter state phi1d and the integral of e2. The
/// model is passed to each call, as for PreloadController.
class TcpTrackingController {
 public:
  explicit TcpTrackingController(const CascadeModel<double>& model) { reset(model); }
  /// phi1d at the pre-loaded rest, integral 0.
  void reset(const CascadeModel<double>& model) {
    c_ << preloadedRest(model.p, model.F2d).state[idx::phi1], 0.0;
  }
  /// (phi1d [rad], integral e2 [m s]).
  const Eigen::Vector2d& state() const { return c_; }
  void setState(const Eigen::Vector2d& c) { c_ = c; }
  /// Trapezoidal step over h [s] to t_k, exact since f1 (eqs. 33-35, the forces `f` at the
  /// measured state m) is affine in c with the slopes G of tcpFilterJacobian:
  /// (I - h/2 G) dc = h/2 (f_prev + f1(c_{k-1})). With `hold_integral` (anti-windup) the
  /// integral of e2 stays and phi1d alone steps.
  void advance(const CascadeModel<double>& model, double h, const Eigen::Vector2d& f_prev,
               const PlantState<double>& m, const ReferenceOf<double>& r, const PlantForces<double>& f,
               bool hold_integral = false) {
    const Eigen::Matrix2d G = tcpFilterJacobian(model.p, model.gains, f.left);
    const Eigen::Vector2d rhs = h / 2 * (f_prev + tcpFilterRates(model.p, model.gains, c_[0], c_[1], m, r, f));
    if (hold_integral)
      c_[0] += rhs[0] / (1 - h / 2 * G(0, 0));
    else
      c_ += (Eigen::Matrix2d::Identity() - h / 2 * G).inverse() * rhs;
  }

 private:
  Eigen::Vector2d c_ = Eigen::Vector2d::Zero();
};

/// Settings of the sampled cascade. The parameters it believes (its model) are not among
/// them: the controller takes them as its first argument.
struct CascadeSettings {
  ControlGains gains{};
  ObserverPoles poles{};
  double F2d = 30.0;            ///< cable 2 pre-load [N]
  double sample_period = 1e-3;  ///< Ts [s]
  bool half_sample_compensation = false;  ///< evaluate at t_k + Ts/2 (torque) / chord slope (position), docs/control.md
  ServoReading servo_reading = ServoReading::command;  ///< position mode: the drives the laws see
  /// Torque mode: the amplifiers' current limits |i1|, |i2| [A] (infinite: none); the
  /// commands are saturated there.
  double current_limit1 = INFINITY, current_limit2 = INFINITY;
  /// While drive 1's current is saturated the TCP loop's integral of e2 is held
  /// (conditional integration), so that it does not wind up.
  bool anti_windup = true;
  /// Torque mode: the currents computed at t_k reach the drives at t_k+1 (a real stand's
  /// one-sample computation and bus delay); the observer predicts with what the drives got.
  bool computation_delay = false;
  /// A sample whose interval since the last one differs from Ts by more than this
  /// fraction of Ts is flagged (StepStatus::interval_off); it is integrated over its real
  /// interval either way.
  double interval_tolerance = 0.1;
};

/// The servo ramp tau [s] after the sample that commanded `servo` (angle and slope there).
inline DriveMotion<double> rampAt(const DriveMotion<double>& servo, double tau) {
  return {servo.phi1 + servo.dphi1 * tau, servo.dphi1, servo.phi2 + servo.dphi2 * tau, servo.dphi2};
}

/// What a sampled controller gives the drives to hold until the next sample.
struct DriveCommand {
  DriveCurrents<double> currents;  ///< torque mode: the applied currents, after the limits [A]
  DriveMotion<double> servo;       ///< position mode: angle at t_k and ramp slope [rad, rad/s]
  bool saturated1 = false, saturated2 = false;  ///< torque mode: a limit cut the computed current
  StepStatus status;  ///< what the step that returned this command found
};

namespace detail {
/// The plant of the sampled loop with the held command: currents, or the servo ramp
/// phi_d,k + phi_d,k' (t - t_k).
struct HeldCurrents {
  const DriveCommand* const* cmd;  // the command the controller returned last
  DriveCurrents<double> operator()(double) const { return (*cmd)->currents; }
};
struct ServoRamp {
  const DriveCommand* const* cmd;
  const double* t_k;
  DriveMotion<double> operator()(double t) const { return rampAt((*cmd)->servo, t - *t_k); }
};
}  // namespace detail

/// The sampled cascade with its observer, for a real-time loop or the simulator.
/// Measurement: torque mode (phi1, phi2, x_n); position mode x_n (the drive angles are
/// its own commands).
/// @tparam Mode the drive mode
/// @tparam Observer LuenbergerObserver<Mode>, DisturbanceObserver<Mode>, or an observer of
///         the user's that models the same (docs/control.md, "Your own observer")
template <DriveMode Mode, class Observer = LuenbergerObserver<Mode>>
class CascadeController {
  static_assert(SampledObserverCheck<Observer, Mode>::value);

 public:
  static constexpr DriveMode mode = Mode;
  using ObserverType = Observer;
  static constexpr int NQ = ObserverType::NQ;
  using Measurement = typename ObserverType::Measurement;
  using Estimate = typename ObserverType::State;

  /// The cascade on `model` (the parameters the controller and observer believe: those of
  /// the stand it runs on, identified) with the library's observer, its gain placed at
  /// s.poles.
  /// @throws std::invalid_argument for invalid parameters, gains, poles, pre-load, a
  ///         sample period that is not positive and finite or a negative interval tolerance.
  CascadeController(const Parameters<double>& model, const CascadeSettings& s)
      : CascadeController(model, s, Observer(model, s.poles, s.F2d, s.sample_period)) {}

  /// The cascade on `model` with a given observer (its gain the user's, for instance a
  /// steady-state Kalman gain); s.poles is not used.
  /// @throws std::invalid_argument as above, or if the observer offers samplePeriod() and
  ///         it is not s.sample_period (a continuous gain in a sampled loop, say).
  CascadeController(const Parameters<double>& model, const CascadeSettings& s, Observer observer)
      : settings_(checked(s)), model_(model, s.gains, s.F2d), observer_(std::move(observer)),
        preload_(model_), tcp_(model_) {
    if constexpr (detail::hasSamplePeriod<Observer>::value) {
      if (observer_.samplePeriod() != s.sample_period) {
        std::ostringstream os;
        os << "cablestiff: the observer was designed for a sample period of " << observer_.samplePeriod()
           << " s, the controller samples at " << s.sample_period << " s";
        throw std::invalid_argument(os.str());
      }
    }
    reset();
  }

  /// Back to the pre-loaded rest at t = 0 with a resting reference.
  void reset() { start(0.0, ReferenceOf<double>{0, 0, 0, 0}, observer_.restState()); }

  /// Bumpless start at the pre-loaded rest at time t0 (reference r0): filters at their rest
  /// values, estimate = rest state, output = the cascade's output there (the holding
  /// currents or rest angles for a resting reference).
  template <class Traj>
  void initialise(double t0, const Traj& traj) {
    start(t0, referenceAs<double>(traj.evaluate(t0, Side::right)), observer_.restState());
  }

  /// Bumpless start from a first measurement q at time t0: the filters at their rest
  /// values, the estimate at the rest state with its measured coordinates set to q (rates
  /// zero), the output computed there.
  template <class Traj>
  void initialise(double t0, const Measurement& q, const Traj& traj) {
    checkMeasurement(q);
    Estimate est = observer_.restState();
    est.template head<NQ>() = q;
    est.template segment<NQ>(NQ).setZero();
    start(t0, referenceAs<double>(traj.evaluate(t0, Side::right)), est);
  }

  /// Starts from a given estimate and filter state at time t0 (position mode: the drives
  /// at the filter angles, at rest with ServoReading::rampEnd, at the laws' rates with
  /// ServoReading::command), recomputing the output there.
  template <class Traj>
  void setState(double t0, const Estimate& est, const FilterState<double>& c,
                const Traj& traj) {
    observer_.setEstimate(est);
    preload_.setPhi2d(c[1]);
    tcp_.setState(Eigen::Vector2d(c[0], c[2]));
    if constexpr (Mode == DriveMode::position) command_.servo = DriveMotion<double>{c[0], 0.0, c[1], 0.0};
    output(seenState(est, settings_.sample_period), referenceAs<double>(traj.evaluate(t0, Side::right)));
    applied_ = command_;
    t_last_ = t0;
  }

  /// One sample at t_k with measurement q_k; `traj` gives the reference (and the cart,
  /// which follows it). The observer and the filters advance over the real interval since
  /// the last sample. Allocates nothing and lets no exception out: a measurement that is
  /// not finite or out of the cables' reach is not used (the observer predicts only), a
  /// time that does not advance computes nothing, an estimate the laws cannot use undoes
  /// the step, and the returned command's status says which.
  /// @return the command the drives hold until the next sample (with the computation
  ///         delay: the one computed at the sample before)
  template <class Traj>
  const DriveCommand& step(double t, const Measurement& q, const Traj& traj) {
    StepStatus status;
    const double h = interval(t, status);
    if (status.sample_repeated) return held(status);
    const Estimate before = observer_.estimate();
    status.measurement_rejected = !q.allFinite() || !reachable(q[NQ - 1]);
    if (!validEstimate() || !advanceObserver(t, h, status.measurement_rejected ? nullptr : &q, traj) ||
        !validEstimate())
      return undo(before, status);
    return update(t, h, seenState(observer_.estimate(), h), traj, status);
  }

  /// One sample with the true plant state (ideal measurement): torque mode the 6 states,
  /// position mode (x_n, x_n'); a disturbance observer's force estimate is set to zero. A
  /// state that is not finite or out of reach is rejected like a measurement (the
  /// estimate predicted).
  template <class Traj>
  const DriveCommand& stepIdeal(double t, const typename ObserverType::ModelState& x, const Traj& traj) {
    StepStatus status;
    const double h = interval(t, status);
    if (status.sample_repeated) return held(status);
    const Estimate before = observer_.estimate();
    status.measurement_rejected = !x.allFinite() || !reachable(x[NQ - 1]);
    if (status.measurement_rejected) {
      if (!validEstimate() || !advanceObserver(t, h, nullptr, traj)) return undo(before, status);
    } else {
      Estimate est = Estimate::Zero();
      est.template head<ObserverType::NS>() = x;
      observer_.setEstimate(est);
    }
    if (!validEstimate()) return undo(before, status);
    return update(t, h, seenState(observer_.estimate(), h), traj, status);
  }

  /// What the drives hold until the next sample.
  const DriveCommand& command() const { return applied_; }
  /// The command computed at the last sample (the same as command() without the delay).
  const DriveCommand& computed() const { return command_; }
  /// The time of the last sample (or of the start) [s].
  double lastSampleTime() const { return t_last_; }
  double samplePeriod() const { return settings_.sample_period; }
  const ObserverType& observer() const { return observer_; }
  ObserverType& observer() { return observer_; }
  const PreloadController& preload() const { return preload_; }
  const TcpTrackingController& tcp() const { return tcp_; }
  /// (phi1d, phi2d, integral e2) at the last sample.
  FilterState<double> filters() const { return {tcp_.state()[0], preload_.phi2d(), tcp_.state()[1]}; }
  /// phi_d' and phi_d'' at the last sample (before any half-sample prediction).
  const CascadeOutput<double>& lastOutput() const { return out_; }
  /// What the laws believe: the parameters (model().p), gains and pre-load.
  const CascadeModel<double>& model() const { return model_; }
  const CascadeSettings& settings() const { return settings_; }

 private:
  static const CascadeSettings& checked(const CascadeSettings& s) {
    if (!std::isfinite(s.sample_period) || !(s.sample_period > 0)) {
      std::ostringstream os;
      os << "cablestiff: sample period Ts must be > 0 s and finite, got " << s.sample_period;
      throw std::invalid_argument(os.str());
    }
    if (s.computation_delay && (Mode == DriveMode::position || s.half_sample_compensation))
      throw std::invalid_argument(
          "cablestiff: the computation delay is modelled in torque mode without half-sample compensation");
    if (!std::isfinite(s.interval_tolerance) || !(s.interval_tolerance >= 0)) {
      std::ostringstream os;
      os << "cablestiff: interval tolerance must be >= 0 and finite (a fraction of Ts), got "
         << s.interval_tolerance;
      throw std::invalid_argument(os.str());
    }
    for (double limit : {s.current_limit1, s.current_limit2})
      if (!(limit > 0)) {
        std::ostringstream os;
        os << "cablestiff: current limits must be > 0 A (infinite: none), got " << limit;
        throw std::invalid_argument(os.str());
      }
    return s;
  }

  // Saturates the torque-mode currents at the limits and flags it.
  void limitCurrents() {
    DriveCurrents<double>& i = command_.currents;
    const double l1 = settings_.current_limit1, l2 = settings_.current_limit2;
    command_.saturated1 = std::abs(i.i1) > l1;
    command_.saturated2 = std::abs(i.i2) > l2;
    i.i1 = std::clamp(i.i1, -l1, l1);
    i.i2 = std::clamp(i.i2, -l2, l2);
  }

  void checkMeasurement(const Measurement& q) const {
    for (int i = 0; i < NQ; ++i)
      if (!std::isfinite(q[i])) {
        std::ostringstream os;
        os << "cablestiff: measurement component " << i << " is not finite: " << q[i];
        throw std::invalid_argument(os.str());
      }
  }

  // The interval since the last sample [s]: Ts itself when it is Ts within the rounding
  // of the sample times (so that a regular loop repeats the same arithmetic), flagged
  // when it is off Ts by more than the tolerance or not positive.
  double interval(double t, StepStatus& status) const {
    const double Ts = settings_.sample_period, h = t - t_last_;
    status.sample_repeated = !(h > 0) || !std::isfinite(h);
    if (std::abs(h - Ts) <= 1e-9 * Ts) return Ts;
    status.interval_off = std::abs(h - Ts) > settings_.interval_tolerance * Ts;
    return h;
  }

  // The held command with the status of a step that computed nothing.
  const DriveCommand& held(const StepStatus& status) {
    applied_.status = status;
    return applied_;
  }

  // Whether the model's cables reach a tip at x_n [m] (the laws need their geometry).
  bool reachable(double xn) const { return cableGeometryExists(model_.p, xn); }

  bool validEstimate() const {
    const Estimate& x = observer_.estimate();
    return x.allFinite() && reachable(x[NQ - 1]);
  }

  // Undoes an observer update whose estimate the laws cannot use, and holds the command.
  const DriveCommand& undo(const Estimate& before, StepStatus status) {
    observer_.setEstimate(before);
    status.estimate_invalid = true;
    return held(status);
  }

  // The observer over the interval h that ends at t: in pieces of at most Ts (up to
  // kMaxPieces of them), predicting through each and correcting with q (if any) at the end.
  // False if a prediction stage left the cables' reach (the model then throws; only an
  // estimate that has already diverged gets there).
  template <class Traj>
  bool advanceObserver(double t, double h, const Measurement* q, const Traj& traj) {
    const double Ts = settings_.sample_period;
    const int n = h <= Ts ? 1 : static_cast<int>(std::min<double>(kMaxPieces, std::ceil(h / Ts - 1e-9)));
    const double piece = h / n;
    try {
      for (int j = 1; j <= n; ++j) {
        const IntervalInputs<Mode> in = intervalInputs(t - (n - j) * piece, piece, (j - 1) * piece, traj);
        if (j == n && q)
          observer_.step(*q, in, piece);
        else
          observer_.predict(in, piece);
      }
    } catch (const std::domain_error&) {
      return false;
    }
    return true;
  }
  static constexpr int kMaxPieces = 50;

  void start(double t0, const ReferenceOf<double>& r0, const Estimate& est) {
    preload_.reset(model_);
    tcp_.reset(model_);
    observer_.setEstimate(est);
    if constexpr (Mode == DriveMode::position) {
      const DriveMotion<double> rest = observer_.restInput();
      command_.servo = rest;
    }
    output(seenState(est, settings_.sample_period), r0);
    applied_ = command_;
    t_last_ = t0;
  }

  // The state the laws see: torque mode the estimate; position mode the tip estimate with
  // the drives where the commanded ramp has taken them `elapsed` [s] after it began (the
  // servos are ideal; at rest the ramp is flat), which ServoReading::command replaces by
  // the new command.
  PlantState<double> seenState(const Estimate& est, double elapsed) const {
    if constexpr (Mode == DriveMode::torque) {
      (void)elapsed;
      return est.template head<6>();
    } else {
      return positionModeState(rampAt(command_.servo, elapsed), TipState<double>(est.template head<2>()));
    }
  }

  // The inputs over the interval of length h that ends at t and begins `offset` [s] after
  // the last sample (where the servo ramp began).
  template <class Traj>
  IntervalInputs<Mode> intervalInputs(double t, double h, double offset, const Traj& traj) const {
    const double t0 = t - h;
    const Reference r[3] = {traj.evaluate(t0, Side::right), traj.evaluate(t0 + h / 2, Side::right),
                            traj.evaluate(t, Side::left)};
    IntervalInputs<Mode> in;
    for (int i = 0; i < 3; ++i) {
      in.cart[i] = CartInput<double>{r[i].x, r[i].dx, 0.0};
      if constexpr (Mode == DriveMode::torque) {
        (void)offset;
        in.drive[i] = applied_.currents;
      } else {
        in.drive[i] = rampAt(command_.servo, offset + 0.5 * h * i);
      }
    }
    return in;
  }

  template <class Traj>
  const DriveCommand& update(double t, double h, const PlantState<double>& m, const Traj& traj,
                               const StepStatus& status) {
    const ReferenceOf<double> r_left = referenceAs<double>(traj.evaluate(t, Side::left));
    // 2. Filters from t_{k-1} to t_k (trapezoidal rule, exact for f affine in c).
    const PlantForces<double> f = plantForces(model_.p, m, CartInput<double>{r_left.x, r_left.dx, 0.0});
    advanceFilters(h, m, r_left, f);
    // 3. Outputs at t_k from the right limit of the reference: the same cable forces, the
    //    beam's with the cart there (position mode at the command: the drives moved too).
    const ReferenceOf<double> r_right = referenceAs<double>(traj.evaluate(t, Side::right));
    const DriveCommand previous = command_;
    if (servosAtCommand()) {
      emit(evaluateCascade(model_, filters(), m, r_right, Mode, true));
    } else {
      PlantForces<double> f_right = f;
      f_right.beam = beamForce(model_.p, m[idx::xn], m[idx::dxn], r_right.x, r_right.dx);
      emit(evaluateCascade(model_, filters(), m, f_right, r_right, Mode));
    }
    if (settings_.half_sample_compensation) compensate(t, m, traj);
    // 4. Hold: the new command, or with the delay the one computed a sample ago.
    applied_ = settings_.computation_delay ? previous : command_;
    applied_.status = status;
    t_last_ = t;
    return applied_;
  }

  // Step 2: the trapezoidal step of the filters to t_k with the end slope f(c_k, m_k, r_k-),
  // `f_m` the model's forces at m. f is affine in c at fixed drives, so the step is one
  // exact solve. Position mode at the command: the drives at t_k sit at c_k itself, so f
  // depends on c_k through them too; the affine step is repeated from c_{k-1} with the
  // drives at the last iterate until two iterates agree to round-off (on the stand's
  // default moves the second and third agree to 1e-14 at every sample; at most
  // maxFilterIterations, and no exception).
  void advanceFilters(double h, const PlantState<double>& m, const ReferenceOf<double>& r_left,
                      const PlantForces<double>& f_m) {
    const bool hold_integral = settings_.anti_windup && command_.saturated1;
    const auto affineStep = [&](const PlantState<double>& seen, const PlantForces<double>& f) {
      preload_.advance(model_, h, out_.rates[1], f.right);
      tcp_.advance(model_, h, Eigen::Vector2d(out_.rates[0], out_.rates[2]), seen, r_left, f, hold_integral);
    };
    if (!servosAtCommand()) {
      affineStep(m, f_m);
      return;
    }
    const FilterState<double> start = filters();
    FilterState<double> c = start;
    PlantState<double> seen = m;  // first iterate: the drives at the ramp's end
    PlantForces<double> f = f_m;
    for (int i = 0; i < maxFilterIterations; ++i) {
      setFilters(start);
      affineStep(seen, f);
      const FilterState<double> next = filters();
      const bool converged =
          i > 0 && ((next - c).cwiseAbs().array() <= 1e-14 * next.cwiseAbs().array().max(1.0)).all();
      c = next;
      if (converged) break;
      seen = m;
      f = detail::evaluateFilters(model_, c, seen, r_left, true, ActuatorInjection<double>{}).forces;
    }
  }
  static constexpr int maxFilterIterations = 20;

  void setFilters(const FilterState<double>& c) {
    preload_.setPhi2d(c[1]);
    tcp_.setState(Eigen::Vector2d(c[0], c[2]));
  }

  void output(const PlantState<double>& m, const ReferenceOf<double>& r) {
    emit(evaluateCascade(model_, filters(), m, r, Mode, servosAtCommand()));
  }

  // Position mode with ServoReading::command: the laws see the drives at the filter
  // states, their rates from the laws themselves (evaluateCascade's servos_at_filters).
  bool servosAtCommand() const {
    return Mode == DriveMode::position && settings_.servo_reading == ServoReading::command;
  }

  // Keeps the cascade's output and forms the command from it.
  void emit(const CascadeOutput<double>& out) {
    out_ = out;
    if constexpr (Mode == DriveMode::torque) {
      command_.currents = out_.currents;
      limitCurrents();
    } else {
      const FilterState<double> c = filters();
      double slope1 = out_.rates[0], slope2 = out_.rates[1];
      if (settings_.half_sample_compensation) {  // chord slope over the sample
        slope1 += settings_.sample_period / 2 * out_.ddphi1d;
        slope2 += settings_.sample_period / 2 * out_.ddphi2d;
      }
      command_.servo = DriveMotion<double>{c[0], slope1, c[1], slope2};
    }
  }

  // Torque mode: the controller evaluated on the state and filters predicted to
  // t_k + Ts/2 (one RK4 half step of the model under the output just computed).
  template <class Traj>
  void compensate(double t, const PlantState<double>& m, const Traj& traj) {
    if constexpr (Mode == DriveMode::torque) {
      const double h = settings_.sample_period / 2;
      const Reference r[3] = {traj.evaluate(t, Side::right), traj.evaluate(t + h / 2, Side::right),
                              traj.evaluate(t + h, Side::left)};
      using Joint = Eigen::Matrix<double, 9, 1>;
      Joint y;
      y << m, filters();
      const DriveCurrents<double> u = command_.currents;
      const auto f = [&](int stage, const Joint& z) {
        const ReferenceOf<double> rs = referenceAs<double>(r[stage]);
        PlantState<double> ms = z.head<6>();
        Joint d;
        d.head<6>() = torqueModeRhs(model_.p, ms, CartInput<double>{rs.x, rs.dx, 0.0}, u);
        d.tail<3>() = filterRates(model_, FilterState<double>(z.tail<3>()), ms, rs, false);
        return d;
      };
      try {
        const Joint yh = rk4(f, y, h);
        const CascadeOutput<double> o =
            evaluateCascade(model_, FilterState<double>(yh.tail<3>()), PlantState<double>(yh.head<6>()),
                            referenceAs<double>(traj.evaluate(t + h, Side::right)), Mode, false);
        command_.currents = o.currents;
        limitCurrents();
      } catch (const std::domain_error&) {
        // The half step left the cables' reach (a diverged estimate): the command stays
        // the uncompensated one.
      }
    } else {
      (void)t, (void)m, (void)traj;  // position mode compensates by the chord slope in output()
    }
  }

  CascadeSettings settings_;
  CascadeModel<double> model_;
  ObserverType observer_;
  PreloadController preload_;
  TcpTrackingController tcp_;
  DriveCommand command_{};  // computed at the last sample
  DriveCommand applied_{};  // held by the drives until the next sample
  CascadeOutput<double> out_{};
  double t_last_ = 0;         // the last sample's time [s]
};

/// What the sampled loop needs of a controller (docs/control.md, "Your own controller"),
/// checked at compile time with one message per requirement. CascadeController models it.
namespace detail {
template <class C, class = void>
struct hasControllerTypes : std::false_type {};
template <class C>
struct hasControllerTypes<C, std::void_t<typename C::Measurement, std::integral_constant<DriveMode, C::mode>>>
    : std::is_same<typename C::Measurement, Eigen::Matrix<double, C::mode == DriveMode::torque ? 3 : 1, 1>> {};

template <class C, class Traj, class = void>
struct hasControllerStep : std::false_type {};
template <class C, class Traj>
struct hasControllerStep<
    C, Traj,
    std::void_t<decltype(std::declval<C&>().initialise(0.0, std::declval<const typename C::Measurement&>(),
                                                       std::declval<const Traj&>())),
                decltype(std::declval<C&>().step(0.0, std::declval<const typename C::Measurement&>(),
                                                 std::declval<const Traj&>()))>>
    : std::is_same<decltype(std::declval<C&>().step(0.0, std::declval<const typename C::Measurement&>(),
                                                    std::declval<const Traj&>())),
                   const DriveCommand&> {};

template <class C, class = void>
struct hasHeldCommand : std::false_type {};
template <class C>
struct hasHeldCommand<C, std::void_t<decltype(std::declval<const C&>().command()),
                                     decltype(std::declval<const C&>().samplePeriod())>>
    : std::is_same<decltype(std::declval<const C&>().command()), const DriveCommand&> {};
}  // namespace detail

/// Checks at compile time that C is a sampled controller for trajectories of type Traj.
template <class C, class Traj>
struct SampledControllerCheck {
  static_assert(detail::hasControllerTypes<C>::value,
                "cablestiff: a sampled controller needs static constexpr DriveMode mode and Measurement = "
                "Eigen::Matrix<double, 3, 1> (torque mode: phi1, phi2, x_n) or <double, 1, 1> (position mode: x_n)");
  static_assert(detail::hasControllerStep<C, Traj>::value,
                "cablestiff: a sampled controller needs initialise(t0, q0, trajectory) and step(t, q, trajectory) "
                "returning const DriveCommand&");
  static_assert(detail::hasHeldCommand<C>::value,
                "cablestiff: a sampled controller needs command() (const DriveCommand&, what the drives hold) and "
                "samplePeriod() [s]");
  static constexpr bool value = true;
};

}  // namespace cablestiff
