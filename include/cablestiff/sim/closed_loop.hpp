#pragma once
/// @file sim/closed_loop.hpp
/// Closed-loop simulation of the stand: plant + cascade + observer + cart following the
/// reference (docs/control.md), in both drive modes.
///   sampled (default): the stand's loop, the controller and observer at 1 kHz with
///     zero-order hold, the plant continuous; the integrator stops and restarts exactly at
///     every sample and every trajectory breakpoint;
///   continuous: controller, filters and observer integrated with the plant (the exact
///     counterpart of the linearised analysis).

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cablestiff/compiled.hpp"
#include "cablestiff/control/continuous_loop.hpp"
#include "cablestiff/control/controller.hpp"
#include "cablestiff/disturbance.hpp"
#include "cablestiff/io/csv.hpp"
#include "cablestiff/sensors.hpp"
#include "cablestiff/sim/integrator.hpp"
#include "cablestiff/systems.hpp"

namespace cablestiff {

/// Settings of a closed-loop run: the loop (LoopSettings) and how it is run.
struct ClosedLoopOptions : LoopSettings {
  bool continuous = false;          ///< false: the stand's sampled loop (default)
  double record_period = 1e-3;      ///< output rate [s]
  double duration = -1;             ///< [s]; < 0: the trajectory's duration
  bool throw_on_slack = false;      ///< throw SlackCableError at the first slack event
  /// What the sampled controller's sensors read (noise, encoder counts and zeros; exact by
  /// default). The continuous loop measures exactly: it rejects a non-exact model.
  SensorModel sensors{};
  /// Initial loop state in the layout of the continuous loop (torque mode: plant 6, filters
  /// 3, estimate 6; position mode: tip 2, filters 3, tip estimate 2; the disturbance
  /// observer's tip-force estimate last); empty: the pre-loaded rest (initialLoopState()).
  Eigen::VectorXd initial_state;
  IntegratorOptions integrator = defaultIntegrator();
  Progress progress;                ///< told the simulated time after each record (optional)

  /// ARKODE's explicit Runge-Kutta (Cash-Karp 5(4)) at rtol 1e-7: the loops are not
  /// stiff, and unlike a multistep method it keeps its step size across the sampled
  /// loop's 1 ms restarts. Default trajectory, torque mode: within 1.3e-10 m (continuous)
  /// and 5e-12 m (sampled) of an rtol 1e-12 run, the sampled loop 8x faster than CVODE
  /// Adams at rtol 1e-10 (docs/performance.md).
  static IntegratorOptions defaultIntegrator() {
    IntegratorOptions o;
    o.method = IntegratorMethod::rungeKutta;
    o.rtol = 1e-7;
    o.atol = 1e-10;
    return o;
  }
};

/// An interval in which a cable's elastic force (eq. 2) was not positive: a tension-only
/// cable is slack, a bilateral one would push. Its ends are located by the integrator's
/// root finding on F_i, not at the record resolution.
struct SlackInterval {
  double t_begin, t_end;  ///< F_i falls through zero / rises again (the run's end if it does not) [s]
  int cable;              ///< 1 or 2
};

/// An interval in which a drive's current was at its limit (sampled loop, at the record
/// resolution).
struct SaturationInterval {
  double t_begin, t_end;  ///< first and last recorded instant with the command saturated [s]
  int drive;              ///< 1 or 2
};

/// A cable went slack and ClosedLoopOptions::throw_on_slack was set.
class SlackCableError : public std::runtime_error {
 public:
  SlackCableError(double t, int cable, double force)
      : std::runtime_error(message(t, cable, force)), time_(t), cable_(cable) {}
  double time() const { return time_; }
  int cable() const { return cable_; }

 private:
  static std::string message(double t, int cable, double force) {
    std::ostringstream os;
    os << "cablestiff: cable " << cable << " force is not positive (" << force << " N) at t = " << t << " s";
    return os.str();
  }
  double time_;
  int cable_;
};

/// The recorded series of a closed-loop run (SI units), one entry per record instant.
struct ClosedLoopResult {
  DriveMode mode = DriveMode::torque;
  bool continuous = false;
  std::vector<double> t, x, x_nd, x_n, error, phi1, phi2, phi1d, phi2d, F1, F2, i1, i2;
  std::vector<double> f_tip;  ///< the external force on the tip [N]
  std::vector<double> f_tip_estimate;  ///< the disturbance observer's estimate of it [N] (else NaN)
  /// Estimated (phi1, phi2, x_n, phi1', phi2', x_n'); position mode estimates x_n and x_n'
  /// and reports the commanded drive motion for the rest.
  std::array<std::vector<double>, 6> estimate;
  std::vector<SlackInterval> slack;
  std::vector<SaturationInterval> saturation;

  /// Reserves room for n records in every series (one allocation per series).
  void reserve(std::size_t n) {
    for (auto* v : {&t, &x, &x_nd, &x_n, &error, &phi1, &phi2, &phi1d, &phi2d, &F1, &F2, &i1, &i2, &f_tip, &f_tip_estimate})
      v->reserve(n);
    for (auto& v : estimate) v.reserve(n);
  }

  double peakError() const {
    double e = 0;
    for (double v : error) e = std::max(e, std::abs(v));
    return e;
  }
  double rmsError() const {
    double s = 0;
    for (double v : error) s += v * v;
    return error.empty() ? 0.0 : std::sqrt(s / error.size());
  }
  static double minOf(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }
  static double maxOf(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

  /// The series as a CSV table (header with units).
  CsvTable table() const {
    CsvTable tab;
    tab.add("t [s]", t).add("x [m]", x).add("x_nd [m]", x_nd).add("x_n [m]", x_n)
        .add("error x_nd-x_n [m]", error).add("phi1 [rad]", phi1).add("phi2 [rad]", phi2)
        .add("phi1d [rad]", phi1d).add("phi2d [rad]", phi2d).add("F1 [N]", F1).add("F2 [N]", F2)
        .add("i1 [A]", i1).add("i2 [A]", i2).add("f_tip [N]", f_tip)
        .add("f_tip_hat [N]", f_tip_estimate);
    const char* names[6] = {"phi1_hat [rad]", "phi2_hat [rad]", "x_n_hat [m]",
                            "dphi1_hat [rad/s]", "dphi2_hat [rad/s]", "dx_n_hat [m/s]"};
    for (int i = 0; i < 6; ++i) tab.add(names[i], estimate[i]);
    return tab;
  }
};

namespace detail {

/// The loop's initial state: the option's, checked, or the pre-loaded rest.
template <template <DriveMode> class ObserverOf>
Eigen::VectorXd startState(const Parameters<double>& plant, const ClosedLoopOptions& o) {
  if (o.initial_state.size() == 0) return initialLoopState<ObserverOf>(plant, o);
  if (o.initial_state.size() != loopSize<ObserverOf>(o.mode)) {
    std::ostringstream os;
    os << "cablestiff: initial_state must have " << loopSize<ObserverOf>(o.mode) << " entries, got "
       << o.initial_state.size();
    throw std::invalid_argument(os.str());
  }
  return o.initial_state;
}

/// The cart follows the reference (eq. 20); the tip force, if any, acts on the tip.
template <class Traj>
struct CartFollowing {
  const Traj* traj;
  const TipForce* tip = nullptr;
  CartInput<double> operator()(double t) const {
    const Reference r = traj->evaluate(t);
    return {r.x, r.dx, tip ? (*tip)(t) : 0.0};
  }
};

/// The instants where the reference or the tip force jump, sorted.
inline std::vector<double> inputBreakpoints(const TrajectoryRef& traj, const ClosedLoopOptions& o) {
  std::vector<double> b = traj.breakpoints();
  const std::vector<double>& f = o.tip_force.breakpoints();
  b.insert(b.end(), f.begin(), f.end());
  std::sort(b.begin(), b.end());
  return b;
}

/// Extends the interval of `id` (member `which`) that ended at the previous record to t,
/// or opens a new one.
template <class Interval>
void extendInterval(std::vector<Interval>& intervals, int Interval::*which, int id, double t,
                    const std::vector<double>& times) {
  auto open = std::find_if(intervals.rbegin(), intervals.rend(), [&](const Interval& s) { return s.*which == id; });
  const std::size_t n = times.size();
  if (open != intervals.rend() && n >= 2 && open->t_end == times[n - 2])
    open->t_end = t;
  else
    intervals.push_back(Interval{t, t, id});
}

/// Appends one record; `plant` is the full plant state (position mode: the drive motion
/// with the tip), `c` the filters, `est` the estimate and `f_hat` the tip-force estimate
/// (NaN: none), `cmd` the sampled loop's command (null for the continuous loop).
inline void record(ClosedLoopResult& res, const Parameters<double>& plant_params, const TrajectoryRef& traj,
            const ClosedLoopOptions& o, double t, const PlantState<double>& plant, const FilterState<double>& c,
            const PlantState<double>& est, double f_hat, const DriveCurrents<double>& u,
            const DriveCommand* cmd = nullptr) {
  const CartInput<double> cart = CartFollowing<TrajectoryRef>{&traj, &o.tip_force}(t);
  const Reference r = traj.evaluate(t);
  const PlantForces<double> f = plantForces(plant_params, plant, cart);
  res.t.push_back(t);
  res.x.push_back(cart.x);
  res.x_nd.push_back(r.x);
  res.x_n.push_back(plant[idx::xn]);
  res.error.push_back(r.x - plant[idx::xn]);
  res.phi1.push_back(plant[idx::phi1]);
  res.phi2.push_back(plant[idx::phi2]);
  res.phi1d.push_back(c[0]);
  res.phi2d.push_back(c[1]);
  res.F1.push_back(f.left.force);
  res.F2.push_back(f.right.force);
  const bool torque = res.mode == DriveMode::torque;
  res.i1.push_back(torque ? u.i1 : std::nan(""));  // position mode: ideal servos, no currents
  res.i2.push_back(torque ? u.i2 : std::nan(""));
  res.f_tip.push_back(cart.f_tip);
  res.f_tip_estimate.push_back(f_hat);
  for (int i = 0; i < 6; ++i) res.estimate[i].push_back(est[i]);
  if (cmd && cmd->saturated1) extendInterval(res.saturation, &SaturationInterval::drive, 1, t, res.t);
  if (cmd && cmd->saturated2) extendInterval(res.saturation, &SaturationInterval::drive, 2, t, res.t);
}

/// The tip-force estimate for the record: NaN for the plain observer.
template <class ObserverType>
double estimatedTipForce(const typename ObserverType::State& est) {
  return ObserverType::NX > ObserverType::NS ? ObserverType::tipForce(est) : std::nan("");
}

/// The slack intervals from the root events of the cables' elastic forces (root index i:
/// cable i + 1), for a run that starts at t0 with the forces g0.
/// @throws SlackCableError at the first slack event if `o.throw_on_slack`.
class SlackTracker {
 public:
  SlackTracker(const ClosedLoopOptions& o, double t0, const double g0[2]) : throw_(o.throw_on_slack) {
    for (int i = 0; i < 2; ++i)
      if (!(g0[i] > 0)) begin(t0, i);
  }
  /// Takes the events not taken yet (the integrator's list only grows).
  void take(const std::vector<RootEvent>& events) {
    for (; taken_ < events.size(); ++taken_) {
      const RootEvent& e = events[taken_];
      if (e.direction < 0 && !open_[e.index]) begin(e.t, e.index);
      if (e.direction > 0 && open_[e.index]) end(e.t, e.index);
    }
  }
  /// Closes the open intervals at the run's end t_end and hands them over, by start time.
  void finish(double t_end, ClosedLoopResult& res) {
    for (int i = 0; i < 2; ++i)
      if (open_[i]) end(t_end, i);
    std::stable_sort(done_.begin(), done_.end(),
                     [](const SlackInterval& a, const SlackInterval& b) { return a.t_begin < b.t_begin; });
    res.slack = std::move(done_);
  }

 private:
  void begin(double t, int i) {
    if (throw_) throw SlackCableError(t, i + 1, 0.0);
    start_[i] = t;
    open_[i] = true;
  }
  void end(double t, int i) {
    done_.push_back(SlackInterval{start_[i], t, i + 1});
    open_[i] = false;
  }
  bool throw_;
  std::size_t taken_ = 0;
  bool open_[2] = {false, false};
  double start_[2] = {0, 0};
  std::vector<SlackInterval> done_;
};

template <DriveMode Mode, template <DriveMode> class ObserverOf>
ClosedLoopResult simulateContinuous(const Parameters<double>& plant, const TrajectoryRef& traj,
                                    const ClosedLoopOptions& o, double duration) {
  using Loop = ContinuousLoop<Mode, TrajectoryRef, ObserverOf<Mode>>;
  const auto times = sampleTimes(duration, o.record_period);
  ClosedLoopResult res;
  res.mode = Mode;
  res.continuous = true;
  res.reserve(times.size());
  const Loop sys = makeContinuousLoop<Mode, ObserverOf>(plant, o, traj);
  const typename Loop::State x0(startState<ObserverOf>(plant, o));
  double g0[2];
  sys.roots(0.0, x0, g0);
  SlackTracker slack(o, 0.0, g0);
  const auto out =
      integrate(sys, 0.0, x0, times, inputBreakpoints(traj, o), o.integrator, o.progress);
  slack.take(out.events);
  for (std::size_t j = 0; j < out.t.size(); ++j) {
    const auto& x = out.x[j];
    const CascadeOutput<double> e = sys.output(out.t[j], x);
    const FilterState<double> c = x.template segment<3>(Loop::filters);
    const Eigen::Matrix<double, Loop::NE, 1> est = x.template tail<Loop::NE>();
    const double f_hat = estimatedTipForce<typename Loop::ObserverType>(est);
    // Position mode: the drives at their commands, with the tip estimate.
    PlantState<double> xe = e.seen;
    if constexpr (Mode == DriveMode::torque) {
      xe = est.template head<6>();
    } else {
      xe[idx::xn] = est[0], xe[idx::dxn] = est[1];
    }
    record(res, plant, traj, o, out.t[j], sys.plantState(x, e), c, xe, f_hat,
           Mode == DriveMode::torque ? e.currents : DriveCurrents<double>{});
  }
  slack.finish(duration, res);
  return res;
}

/// The run's duration (options.duration, or the trajectory's), checked with the plant.
inline double checkedDuration(const Parameters<double>& plant, const TrajectoryRef& traj,
                              const ClosedLoopOptions& options) {
  validate(plant);
  const double duration = options.duration < 0 ? traj.duration() : options.duration;
  if (!std::isfinite(duration)) throw std::invalid_argument("cablestiff: duration must be finite");
  return duration;
}

/// A sampled controller's step as the simulator takes it: a measurement it rejected or a
/// command that is not finite ends the run with their time and values.
template <class Measured>
void checkStep(double t, const Measured& q, const DriveCommand& cmd) {
  const DriveCurrents<double>& i = cmd.currents;
  const DriveMotion<double>& s = cmd.servo;
  const bool currents = std::isfinite(i.i1) && std::isfinite(i.i2);
  const bool servo = std::isfinite(s.phi1) && std::isfinite(s.dphi1) && std::isfinite(s.phi2) && std::isfinite(s.dphi2);
  if (!cmd.status.measurement_rejected && currents && servo) return;
  std::ostringstream os;
  os << "cablestiff: at t = " << t << " s ";
  if (cmd.status.measurement_rejected) {
    os << "the controller rejected the measurement (";
    for (Eigen::Index k = 0; k < q.size(); ++k) os << (k ? ", " : "") << q[k];
    os << ")";
  } else if (!currents) {
    os << "the controller's currents are not finite: i1 = " << i.i1 << " A, i2 = " << i.i2 << " A";
  } else {
    os << "the controller's servo command is not finite: phi1d = " << s.phi1 << " rad, phi1d' = " << s.dphi1
       << " rad/s, phi2d = " << s.phi2 << " rad, phi2d' = " << s.dphi2 << " rad/s";
  }
  throw std::runtime_error(os.str());
}

/// Whether a controller offers the cascade's internals for the record: its filters and
/// its observer's estimate (NaN in the record otherwise).
template <class C, class = void>
struct hasCascadeInternals : std::false_type {};
template <class C>
struct hasCascadeInternals<C, std::void_t<decltype(std::declval<const C&>().filters()),
                                          decltype(std::declval<const C&>().observer().estimate())>>
    : std::true_type {};

/// The sampled loop: the plant from x0 under the command `ctl` holds, the controller
/// stepped at every sample with what the sensors read (or, with ideal measurement, the
/// true state: the cascade only), the records at o.record_period.
template <DriveMode Mode, class Controller>
ClosedLoopResult runSampled(const Parameters<double>& plant, const TrajectoryRef& traj, const ClosedLoopOptions& o,
                            double duration, Controller& ctl,
                            const Eigen::Matrix<double, Mode == DriveMode::torque ? 6 : 2, 1>& x0) {
  constexpr bool torque = Mode == DriveMode::torque;
  const double Ts = ctl.samplePeriod();
  Sensors sensors(o.sensors);
  const auto times = sampleTimes(duration, o.record_period);
  const std::vector<double> breaks = inputBreakpoints(traj, o);
  double t_k = 0.0;
  const DriveCommand* cmd = &ctl.command();
  using Drive = std::conditional_t<torque, HeldCurrents, ServoRamp>;
  using System = std::conditional_t<torque, TorqueModeSystem<CartFollowing<TrajectoryRef>, Drive>,
                                    PositionModeSystem<CartFollowing<TrajectoryRef>, Drive>>;
  Drive drive;
  if constexpr (torque) {
    drive = HeldCurrents{&cmd};
  } else {
    drive = ServoRamp{&cmd, &t_k};
  }
  Integrator<System> cv(System{plant, CartFollowing<TrajectoryRef>{&traj, &o.tip_force}, drive}, 0.0, x0,
                        o.integrator);
  double g0[2];
  cv.system().roots(0.0, x0, g0);
  SlackTracker slack(o, 0.0, g0);

  ClosedLoopResult res;
  res.mode = Mode;
  res.continuous = false;
  res.reserve(times.size());
  // The full plant state (position mode: the servo ramp with the tip) and the estimate.
  const auto fullState = [&](double t, const typename Integrator<System>::State& x) {
    if constexpr (torque) {
      return PlantState<double>(x);
    } else {
      const DriveMotion<double> d = drive(t);
      PlantState<double> s;
      s << d.phi1, d.phi2, x[0], d.dphi1, d.dphi2, x[1];
      return s;
    }
  };
  const auto internals = [&](double t, FilterState<double>& c, PlantState<double>& est, double& f_hat) {
    if constexpr (hasCascadeInternals<Controller>::value) {
      using ObserverType = std::decay_t<decltype(ctl.observer())>;
      c = ctl.filters();
      const typename Integrator<System>::State xm = ObserverType::modelState(ctl.observer().estimate());
      est = fullState(t, xm);
      f_hat = estimatedTipForce<ObserverType>(ctl.observer().estimate());
    } else {
      (void)t;
      c.setConstant(std::nan(""));
      est.setConstant(std::nan(""));
      f_hat = std::nan("");
    }
  };
  const auto recordAt = [&](double t, const typename Integrator<System>::State& x) {
    FilterState<double> c;
    PlantState<double> est;
    double f_hat;
    internals(t, c, est, f_hat);
    record(res, plant, traj, o, t, fullState(t, x), c, est, f_hat, cmd->currents, cmd);
  };
  std::size_t j = 0;
  auto next_break = breaks.begin();
  const long n_samples = static_cast<long>(std::ceil(duration / Ts - 1e-9));
  for (long k = 0; k < n_samples; ++k) {
    t_k = k * Ts;
    const double t_next = (k + 1) * Ts;
    // Record inside [t_k, t_next) under the held command; stop and restart at breakpoints.
    while (true) {
      while (next_break != breaks.end() && *next_break <= cv.time()) ++next_break;
      const double stop = next_break != breaks.end() && *next_break < t_next ? *next_break : t_next;
      while (j < times.size() && times[j] < t_next && times[j] <= stop) {
        recordAt(times[j], cv.advanceTo(times[j], stop));
        if (o.progress) o.progress(times[j]);
        ++j;
      }
      const auto x = cv.advanceTo(stop);
      if (stop == t_next) break;
      cv.restart(stop, x);
    }
    // The sample at t_next: measure, update, hold the new command from here.
    slack.take(cv.events());
    const auto x = cv.state();
    if constexpr (hasCascadeInternals<Controller>::value) {
      if (o.ideal_measurement) {
        cmd = &ctl.stepIdeal(t_next, x, traj);
        checkStep(t_next, x, *cmd);
        t_k = t_next;
        cv.restart(t_next, x);
        continue;
      }
    }
    if constexpr (torque) {
      const Eigen::Vector3d q = sensors.measure(PlantState<double>(x));
      cmd = &ctl.step(t_next, q, traj);
      checkStep(t_next, q, *cmd);
    } else {
      const Eigen::Matrix<double, 1, 1> q(sensors.position(x[0]));
      cmd = &ctl.step(t_next, q, traj);
      checkStep(t_next, q, *cmd);
    }
    t_k = t_next;
    cv.restart(t_next, x);
  }
  // A final record exactly at the end.
  while (j < times.size()) {
    recordAt(times[j], cv.advanceTo(times[j]));
    ++j;
  }
  slack.take(cv.events());
  slack.finish(duration, res);
  return res;
}

template <DriveMode Mode, template <DriveMode> class ObserverOf>
ClosedLoopResult simulateSampled(const Parameters<double>& plant, const TrajectoryRef& traj,
                                 const ClosedLoopOptions& o, double duration) {
  constexpr int NP = Mode == DriveMode::torque ? 6 : 2;
  using Controller = CascadeController<Mode, ObserverOf<Mode>>;
  using ObserverType = typename Controller::ObserverType;
  Controller ctl(o.controller);
  const Eigen::VectorXd start = startState<ObserverOf>(plant, o);
  ctl.setState(0.0, typename ObserverType::State(start.template tail<ObserverType::NX>()),
               FilterState<double>(start.template segment<3>(NP)), traj);
  return runSampled<Mode>(plant, traj, o, duration, ctl, Eigen::Matrix<double, NP, 1>(start.template head<NP>()));
}

}  // namespace detail

/// Runs the closed loop on `plant` (the true stand) following `traj` (a MoveSequence,
/// an excitation of excitation.hpp or any type with evaluate(t, side), breakpoints(),
/// duration()).
/// @throws std::invalid_argument for bad options; SlackCableError if requested;
///         IntegrationError on an integrator failure.
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
ClosedLoopResult simulate(const Parameters<double>& plant, const TrajectoryRef& traj,
                          const ClosedLoopOptions& options = {}) {
  const double duration = detail::checkedDuration(plant, traj, options);
  if (options.continuous && (std::isfinite(options.controller.current_limit1) ||
                             std::isfinite(options.controller.current_limit2)))
    throw std::invalid_argument("cablestiff: current limits apply to the sampled loop only");
  if (options.continuous && options.controller.computation_delay)
    throw std::invalid_argument("cablestiff: the computation delay applies to the sampled loop only");
  if (options.continuous && !options.sensors.exact())
    throw std::invalid_argument("cablestiff: the continuous loop measures exactly: sensor noise and encoders "
                                "apply to the sampled loop only");
  return detail::dispatchMode(options, [&](auto mode) {
    constexpr DriveMode M = decltype(mode)::value;
    return options.continuous ? detail::simulateContinuous<M, ObserverOf>(plant, traj, options, duration)
                              : detail::simulateSampled<M, ObserverOf>(plant, traj, options, duration);
  });
}

/// Runs the stand's sampled loop with a controller of one's own (SampledControllerCheck:
/// docs/control.md, "Your own controller"), in its drive mode (options.mode is not used):
/// the plant starts at its pre-loaded rest for options.controller.F2d (or at the plant part
/// of options.initial_state), the loop calls controller.initialise(0, q0, traj) with the
/// exact first measurement, then step() every controller.samplePeriod() with what the
/// sensors read. The record's filter and estimate columns are NaN unless the controller
/// offers filters() and observer() as the cascade does.
/// @throws std::invalid_argument for the continuous loop or ideal measurement (the
///         cascade's only), a bad duration or initial state; as simulate() otherwise.
template <class Controller, std::enable_if_t<!std::is_base_of_v<LoopSettings, Controller>, int> = 0>
ClosedLoopResult simulate(const Parameters<double>& plant, const TrajectoryRef& traj, Controller& controller,
                          const ClosedLoopOptions& options = {}) {
  static_assert(SampledControllerCheck<Controller, TrajectoryRef>::value);
  constexpr DriveMode M = Controller::mode;
  constexpr int NP = M == DriveMode::torque ? 6 : 2;
  const double duration = detail::checkedDuration(plant, traj, options);
  if (options.continuous || options.ideal_measurement)
    throw std::invalid_argument("cablestiff: a controller of one's own runs on the sampled loop with the sensors: "
                                "continuous and ideal_measurement are the cascade's");
  const double Ts = controller.samplePeriod();
  if (!std::isfinite(Ts) || !(Ts > 0)) {
    std::ostringstream os;
    os << "cablestiff: the controller's sample period must be > 0 s and finite, got " << Ts;
    throw std::invalid_argument(os.str());
  }
  Eigen::Matrix<double, NP, 1> x0;
  if (options.initial_state.size() == 0) {
    LoopSettings loop = options;  // the plant part of the loop's pre-loaded rest in the controller's mode
    loop.mode = M;
    x0 = initialLoopState(plant, loop).template head<NP>();
  } else if (options.initial_state.size() >= NP) {
    x0 = options.initial_state.template head<NP>();
  } else {
    std::ostringstream os;
    os << "cablestiff: initial_state must hold at least the plant's " << NP << " states, got "
       << options.initial_state.size();
    throw std::invalid_argument(os.str());
  }
  typename Controller::Measurement q0;
  if constexpr (M == DriveMode::torque) {
    q0 = x0.template head<3>();
  } else {
    q0 << x0[0];
  }
  controller.initialise(0.0, q0, traj);
  return detail::runSampled<M>(plant, traj, options, duration, controller, x0);
}

/// The closed loops of one drive mode and observer (compiled.hpp).
#define CABLESTIFF_CLOSED_LOOP_INSTANCES(EXTERN, MODE, OBSERVER)                              \
  EXTERN template ClosedLoopResult detail::simulateSampled<MODE, OBSERVER>(                   \
      const Parameters<double>&, const TrajectoryRef&, const ClosedLoopOptions&, double); \
  EXTERN template ClosedLoopResult detail::simulateContinuous<MODE, OBSERVER>(                \
      const Parameters<double>&, const TrajectoryRef&, const ClosedLoopOptions&, double);
#ifdef CABLESTIFF_COMPILED
CABLESTIFF_FOR_EACH_LOOP(CABLESTIFF_CLOSED_LOOP_INSTANCES, extern)
#endif

}  // namespace cablestiff
