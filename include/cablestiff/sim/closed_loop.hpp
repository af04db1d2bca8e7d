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
#include <type_traits>
#include <utility>
#include <vector>

#include "cablestiff/compiled.hpp"
#include "cablestiff/control/continuous_law.hpp"
#include "cablestiff/control/continuous_loop.hpp"
#include "cablestiff/control/controller.hpp"
#include "cablestiff/disturbance.hpp"
#include "cablestiff/sensors.hpp"
#include "cablestiff/series.hpp"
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
  static IntegratorOptions defaultIntegrator() { return loopIntegrator(); }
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

/// What the loop hands its recorder at a record instant (SI units).
struct LoopRecord {
  double t = 0;                       ///< [s]
  Reference reference;                ///< the desired TCP motion (x_nd and its derivatives)
  CartInput<double> cart;             ///< the cart (it follows the reference) and the tip force
  /// The plant's state; position mode: the drives at their commanded motion, with the tip.
  PlantState<double> plant;
  PlantForces<double> forces;         ///< the cables' and the beam's forces at `plant`
  DriveCurrents<double> currents;     ///< what the drives get [A]; position mode (ideal servos): NaN
  /// The sampled loop's held command (continuous loop: null); it points into the
  /// controller, valid during the recorder's call only.
  const DriveCommand* command = nullptr;
  FilterState<double> filters;        ///< the cascade's filters; NaN for a controller without them
  /// The observer's estimate in the plant's layout (position mode: the commanded drive
  /// motion with the tip estimate); NaN for a controller without it.
  PlantState<double> estimate;
  double f_tip_estimate = 0;          ///< the disturbance observer's tip-force estimate [N] (else NaN)
};

/// What the sampled loop hands a recorder that asks for every sample: the measurement the
/// controller got at t and the command it returned. It refers to the loop's own data:
/// valid during the call only (copy what is to be kept).
struct SampleRecord {
  double t;  ///< [s]
  /// What the controller got: torque mode (phi1, phi2, x_n), position mode x_n; with
  /// ideal_measurement the true state (torque mode the plant's 6, position mode x_n, x_n').
  Eigen::Ref<const Eigen::VectorXd> measured;
  const DriveCommand& command;
};

namespace detail {
template <class R, class = void>
struct recordsSamples : std::false_type {};
template <class R>
struct recordsSamples<R, std::void_t<decltype(std::declval<R&>().sample(std::declval<const SampleRecord&>()))>>
    : std::true_type {};
}  // namespace detail

/// Checks at compile time that R is a recorder (docs/control.md, "Recording"): called as
/// recorder(record) with a const LoopRecord& at every record instant, in time order; if it
/// also has sample(const SampleRecord&), the sampled loop calls that after every
/// controller step.
template <class R>
struct RecorderCheck {
  static_assert(std::is_invocable_v<R&, const LoopRecord&>,
                "cablestiff: a recorder is called as recorder(record) with a const LoopRecord& at every record "
                "instant");
  static constexpr bool value = true;
};

/// The recorded series of a closed-loop run (SI units), one entry per record instant: the
/// default recorder.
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

  /// Appends one record.
  void operator()(const LoopRecord& r) {
    t.push_back(r.t);
    x.push_back(r.cart.x);
    x_nd.push_back(r.reference.x);
    x_n.push_back(r.plant[idx::xn]);
    error.push_back(r.reference.x - r.plant[idx::xn]);
    phi1.push_back(r.plant[idx::phi1]);
    phi2.push_back(r.plant[idx::phi2]);
    phi1d.push_back(r.filters[0]);
    phi2d.push_back(r.filters[1]);
    F1.push_back(r.forces.left.force);
    F2.push_back(r.forces.right.force);
    i1.push_back(r.currents.i1);
    i2.push_back(r.currents.i2);
    f_tip.push_back(r.cart.f_tip);
    f_tip_estimate.push_back(r.f_tip_estimate);
    for (int i = 0; i < 6; ++i) estimate[i].push_back(r.estimate[i]);
    if (r.command && r.command->saturated1) extendSaturation(1);
    if (r.command && r.command->saturated2) extendSaturation(2);
  }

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

  /// The series with named columns and units (for io/csv.hpp's writeCsv, say).
  Series series() const {
    Series tab;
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

 private:
  // Extends drive's saturation interval that ended at the previous record to the last
  // record's time, or opens a new one.
  void extendSaturation(int drive) {
    auto open = std::find_if(saturation.rbegin(), saturation.rend(),
                             [&](const SaturationInterval& s) { return s.drive == drive; });
    const std::size_t n = t.size();
    if (open != saturation.rend() && n >= 2 && open->t_end == t[n - 2])
      open->t_end = t.back();
    else
      saturation.push_back(SaturationInterval{t.back(), t.back(), drive});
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
  CartInput<double> operator()(double t) const { return at(t, traj->evaluate(t)); }
  /// The same with the reference at t already evaluated.
  CartInput<double> at(double t, const Reference& r) const { return {r.x, r.dx, tip ? (*tip)(t) : 0.0}; }
};

/// The instants where the reference or the tip force jump, sorted.
inline std::vector<double> inputBreakpoints(const TrajectoryRef& traj, const ClosedLoopOptions& o) {
  std::vector<double> b = traj.breakpoints();
  const std::vector<double>& f = o.tip_force.breakpoints();
  b.insert(b.end(), f.begin(), f.end());
  std::sort(b.begin(), b.end());
  return b;
}

/// The record at t of the plant state `plant` (position mode: the drive motion with the
/// tip), the filters `c`, the estimate `est` and the tip-force estimate `f_hat` (NaN:
/// none), the drives' currents `u`, the sampled loop's command `cmd` (null for the
/// continuous loop).
inline LoopRecord loopRecord(DriveMode mode, const Parameters<double>& plant_params, const TrajectoryRef& traj,
                             const ClosedLoopOptions& o, double t, const PlantState<double>& plant,
                             const FilterState<double>& c, const PlantState<double>& est, double f_hat,
                             const DriveCurrents<double>& u, const DriveCommand* cmd = nullptr) {
  LoopRecord r;
  r.t = t;
  r.reference = traj.evaluate(t);
  r.cart = CartFollowing<TrajectoryRef>{&traj, &o.tip_force}.at(t, r.reference);
  r.plant = plant;
  r.forces = plantForces(plant_params, plant, r.cart);
  const double nan = std::nan("");
  r.currents = mode == DriveMode::torque ? u : DriveCurrents<double>{nan, nan};  // ideal servos: no currents
  r.command = cmd;
  r.filters = c;
  r.estimate = est;
  r.f_tip_estimate = f_hat;
  return r;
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
  std::vector<SlackInterval> finish(double t_end) {
    for (int i = 0; i < 2; ++i)
      if (open_[i]) end(t_end, i);
    std::stable_sort(done_.begin(), done_.end(),
                     [](const SlackInterval& a, const SlackInterval& b) { return a.t_begin < b.t_begin; });
    return std::move(done_);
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

/// Integrates a continuous loop `sys` from x0 over `duration`, calling recordAt(t, x) at
/// every record instant as the integrator reaches it, then o.progress.
/// @return the slack intervals
template <class System, class RecordAt>
std::vector<SlackInterval> integrateLoop(const System& sys, const typename System::State& x0,
                                         const TrajectoryRef& traj, const ClosedLoopOptions& o, double duration,
                                         RecordAt&& recordAt) {
  double g0[2];
  sys.roots(0.0, x0, g0);
  SlackTracker slack(o, 0.0, g0);
  slack.take(integrateObserved(DifferenceQuotientJacobian<System>{sys}, 0.0, x0,
                               sampleTimes(duration, o.record_period), inputBreakpoints(traj, o),
                               o.integrator, [&](double t, const typename System::State& x) {
                                 recordAt(t, x);
                                 if (o.progress) o.progress(t);
                               }));
  return slack.finish(duration);
}

/// The continuous loop, each record handed to `rec` as the integrator reaches it.
/// @return the slack intervals
template <DriveMode Mode, template <DriveMode> class ObserverOf, class Recorder>
std::vector<SlackInterval> simulateContinuous(const Parameters<double>& plant, const TrajectoryRef& traj,
                                              const ClosedLoopOptions& o, double duration, Recorder& rec) {
  using Loop = ContinuousLoop<Mode, TrajectoryRef, ObserverOf<Mode>>;
  const Loop sys = makeContinuousLoop<Mode, ObserverOf>(plant, o, traj);
  const auto recordAt = [&](double t, const typename Loop::State& x) {
    const CascadeOutput<double> e = sys.output(t, x);
    const FilterState<double> c = x.template segment<3>(Loop::filters);
    const Eigen::Matrix<double, Loop::NE, 1> est = x.template tail<Loop::NE>();
    // Position mode: the drives at their commands, with the tip estimate.
    PlantState<double> xe = e.seen;
    if constexpr (Mode == DriveMode::torque) {
      xe = est.template head<6>();
    } else {
      xe[idx::xn] = est[0], xe[idx::dxn] = est[1];
    }
    rec(loopRecord(Mode, plant, traj, o, t, sys.plantState(x, e), c, xe,
                   estimatedTipForce<typename Loop::ObserverType>(est), e.currents));
  };
  return integrateLoop(sys, typename Loop::State(startState<ObserverOf>(plant, o)), traj, o, duration, recordAt);
}

/// A continuous loop measures exactly.
/// @throws std::invalid_argument for a sensor model that is not exact.
inline void requireExactSensors(const ClosedLoopOptions& o) {
  if (!o.sensors.exact())
    throw std::invalid_argument("cablestiff: the continuous loop measures exactly: sensor noise and encoders "
                                "apply to the sampled loop only");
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
/// true state: the cascade only), the records at o.record_period handed to `rec`.
/// @return the slack intervals
template <DriveMode Mode, class Controller, class Recorder>
std::vector<SlackInterval> runSampled(const Parameters<double>& plant, const TrajectoryRef& traj,
                                      const ClosedLoopOptions& o, double duration, Controller& ctl,
                                      const Eigen::Matrix<double, Mode == DriveMode::torque ? 6 : 2, 1>& x0,
                                      Recorder& rec) {
  constexpr bool torque = Mode == DriveMode::torque;
  const double Ts = ctl.samplePeriod();
  Sensors sensors(o.sensors);
  const auto times = sampleTimes(duration, o.record_period);
  const std::vector<double> breaks = inputBreakpoints(traj, o);
  double t_k = 0.0;
  const DriveCommand* cmd = &ctl.command();
  using Drive = std::conditional_t<torque, HeldCurrents, ServoRamp>;
  using Plant = std::conditional_t<torque, TorqueModeSystem<CartFollowing<TrajectoryRef>, Drive>,
                                   PositionModeSystem<CartFollowing<TrajectoryRef>, Drive>>;
  using System = DifferenceQuotientJacobian<Plant>;
  Drive drive;
  if constexpr (torque) {
    drive = HeldCurrents{&cmd};
  } else {
    drive = ServoRamp{&cmd, &t_k};
  }
  Integrator<System> cv(System{Plant{plant, CartFollowing<TrajectoryRef>{&traj, &o.tip_force}, drive}}, 0.0, x0,
                        o.integrator);
  double g0[2];
  cv.system().roots(0.0, x0, g0);
  SlackTracker slack(o, 0.0, g0);

  // The full plant state (position mode: the servo ramp with the tip) and the estimate.
  const auto fullState = [&](double t, const typename Integrator<System>::State& x) {
    if constexpr (torque) {
      return PlantState<double>(x);
    } else {
      return positionModeState(drive(t), TipState<double>(x));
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
    rec(loopRecord(Mode, plant, traj, o, t, fullState(t, x), c, est, f_hat, cmd->currents, cmd));
  };
  // After a step: the checked command, and the recorder told if it asks for every sample.
  const auto stepped = [&](double t, const auto& q) {
    checkStep(t, q, *cmd);
    if constexpr (recordsSamples<Recorder>::value) rec.sample(SampleRecord{t, q, *cmd});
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
        stepped(t_next, x);
        t_k = t_next;
        cv.restart(t_next, x);
        continue;
      }
    }
    if constexpr (torque) {
      const Eigen::Vector3d q = sensors.measure(PlantState<double>(x));
      cmd = &ctl.step(t_next, q, traj);
      stepped(t_next, q);
    } else {
      const Eigen::Matrix<double, 1, 1> q(sensors.position(x[0]));
      cmd = &ctl.step(t_next, q, traj);
      stepped(t_next, q);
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
  return slack.finish(duration);
}

template <DriveMode Mode, template <DriveMode> class ObserverOf, class Recorder>
std::vector<SlackInterval> simulateSampled(const Parameters<double>& plant, const TrajectoryRef& traj,
                                           const ClosedLoopOptions& o, double duration, Recorder& rec) {
  constexpr int NP = Mode == DriveMode::torque ? 6 : 2;
  using Controller = CascadeController<Mode, ObserverOf<Mode>>;
  using ObserverType = typename Controller::ObserverType;
  Controller ctl(controllerModel(plant, o), o.controller);
  const Eigen::VectorXd start = startState<ObserverOf>(plant, o);
  ctl.setState(0.0, typename ObserverType::State(start.template tail<ObserverType::NX>()),
               FilterState<double>(start.template segment<3>(NP)), traj);
  return runSampled<Mode>(plant, traj, o, duration, ctl, Eigen::Matrix<double, NP, 1>(start.template head<NP>()),
                          rec);
}

/// The default recorder for a run of `duration` [s] in `mode`, room reserved for its records.
inline ClosedLoopResult emptyResult(DriveMode mode, bool continuous, double duration, double record_period) {
  ClosedLoopResult res;
  res.mode = mode;
  res.continuous = continuous;
  res.reserve(static_cast<std::size_t>(sampleCount(duration, record_period)));
  return res;
}

/// The plant part of the loop's pre-loaded rest for o.controller.F2d in drive mode M.
template <DriveMode M>
Eigen::Matrix<double, M == DriveMode::torque ? 6 : 2, 1> plantRest(const Parameters<double>& plant,
                                                                   const LoopSettings& o) {
  LoopSettings loop = o;
  loop.mode = M;
  return initialLoopState(plant, loop).template head<M == DriveMode::torque ? 6 : 2>();
}

/// The options a loop of one's own cannot take: ideal measurement, the controller model,
/// the computation delay, half-sample compensation, current limits (the cascade's; its
/// gains, poles and sample period are not used either); a continuous one also no sensor
/// model.
inline void refuseCascadeOptions(const ClosedLoopOptions& o, bool continuous) {
  if (o.ideal_measurement || o.controller_model || o.controller.computation_delay ||
      o.controller.half_sample_compensation || std::isfinite(o.controller.current_limit1) ||
      std::isfinite(o.controller.current_limit2))
    throw std::invalid_argument("cablestiff: ideal_measurement, controller_model, computation_delay, "
                                "half_sample_compensation and current limits are the cascade's options");
  if (continuous) requireExactSensors(o);
}

/// A sampled controller of one's own ready to run: its plant start (the pre-loaded rest
/// for options.controller.F2d in the controller's mode, or the plant part of
/// options.initial_state), the controller initialised with the exact first measurement.
template <class Controller>
Eigen::Matrix<double, Controller::mode == DriveMode::torque ? 6 : 2, 1> startOwn(
    const Parameters<double>& plant, const TrajectoryRef& traj, Controller& controller,
    const ClosedLoopOptions& options) {
  constexpr DriveMode M = Controller::mode;
  constexpr int NP = M == DriveMode::torque ? 6 : 2;
  if (options.continuous)
    throw std::invalid_argument("cablestiff: a sampled controller of one's own runs on the sampled loop: "
                                "options.continuous is for the cascade or a continuous law");
  refuseCascadeOptions(options, false);
  const double Ts = controller.samplePeriod();
  if (!std::isfinite(Ts) || !(Ts > 0)) {
    std::ostringstream os;
    os << "cablestiff: the controller's sample period must be > 0 s and finite, got " << Ts;
    throw std::invalid_argument(os.str());
  }
  Eigen::Matrix<double, NP, 1> x0;
  if (options.initial_state.size() == 0) {
    x0 = plantRest<M>(plant, options);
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
  return x0;
}

}  // namespace detail

/// Runs the closed loop on `plant` (the true stand) following `traj` (a MoveSequence,
/// an excitation of excitation.hpp or any type with evaluate(t, side), breakpoints(),
/// duration()) and hands every record to `recorder` (RecorderCheck) as the loop reaches it;
/// nothing else is kept.
/// @return the intervals in which a cable was slack
/// @throws std::invalid_argument for bad options; SlackCableError if requested;
///         IntegrationError on an integrator failure; what the recorder throws.
template <template <DriveMode> class ObserverOf = LuenbergerObserver, class Recorder>
std::vector<SlackInterval> simulate(const Parameters<double>& plant, const TrajectoryRef& traj,
                                    const ClosedLoopOptions& options, Recorder&& recorder) {
  static_assert(RecorderCheck<std::remove_reference_t<Recorder>>::value);
  const double duration = detail::checkedDuration(plant, traj, options);
  if (options.continuous && (std::isfinite(options.controller.current_limit1) ||
                             std::isfinite(options.controller.current_limit2)))
    throw std::invalid_argument("cablestiff: current limits apply to the sampled loop only");
  if (options.continuous && options.controller.computation_delay)
    throw std::invalid_argument("cablestiff: the computation delay applies to the sampled loop only");
  if (options.continuous) detail::requireExactSensors(options);
  return detail::dispatchMode(options, [&](auto mode) {
    constexpr DriveMode M = decltype(mode)::value;
    return options.continuous ? detail::simulateContinuous<M, ObserverOf>(plant, traj, options, duration, recorder)
                              : detail::simulateSampled<M, ObserverOf>(plant, traj, options, duration, recorder);
  });
}

/// Runs the closed loop as above and records it in a ClosedLoopResult.
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
ClosedLoopResult simulate(const Parameters<double>& plant, const TrajectoryRef& traj,
                          const ClosedLoopOptions& options = {}) {
  ClosedLoopResult res = detail::emptyResult(options.mode, options.continuous,
                                             detail::checkedDuration(plant, traj, options), options.record_period);
  res.slack = simulate<ObserverOf>(plant, traj, options, res);
  return res;
}

namespace detail {
template <class Controller, class Recorder>
std::vector<SlackInterval> simulateOwn(const Parameters<double>& plant, const TrajectoryRef& traj,
                                       Controller& controller, const ClosedLoopOptions& options, Recorder& recorder) {
  static_assert(SampledControllerCheck<Controller, TrajectoryRef>::value);
  const double duration = checkedDuration(plant, traj, options);
  const auto x0 = startOwn(plant, traj, controller, options);
  return runSampled<Controller::mode>(plant, traj, options, duration, controller, x0, recorder);
}

template <class Law, class Recorder>
std::vector<SlackInterval> simulateLaw(const Parameters<double>& plant, const TrajectoryRef& traj, const Law& law,
                                       const ClosedLoopOptions& options, Recorder& recorder) {
  static_assert(ContinuousLawCheck<Law>::value);
  using Loop = LawLoop<Law, TrajectoryRef>;
  const double duration = checkedDuration(plant, traj, options);
  refuseCascadeOptions(options, true);
  typename Loop::State x0;
  if (options.initial_state.size() == 0) {
    if constexpr (Law::size == 0) {
      x0 = plantRest<Law::mode>(plant, options);
    } else {
      const Eigen::VectorXd rest = law.restState();
      if (rest.size() != Law::size) {
        std::ostringstream os;
        os << "cablestiff: the law's restState() has " << rest.size() << " entries, its size is " << Law::size;
        throw std::invalid_argument(os.str());
      }
      x0 << plantRest<Law::mode>(plant, options), rest;
    }
  } else if (options.initial_state.size() == Loop::size) {
    x0 = options.initial_state;
  } else {
    std::ostringstream os;
    os << "cablestiff: initial_state must have the plant's and the law's " << Loop::size << " entries, got "
       << options.initial_state.size();
    throw std::invalid_argument(os.str());
  }
  const Loop loop = makeLawLoop(plant, law, traj, &options.tip_force);
  const double nan = std::nan("");
  const FilterState<double> no_filters = FilterState<double>::Constant(nan);
  const PlantState<double> no_estimate = PlantState<double>::Constant(nan);
  const auto recordAt = [&](double t, const typename Loop::State& x) {
    DriveCurrents<double> u{nan, nan};
    if constexpr (Law::mode == DriveMode::torque) u = loop.command(t, x);
    recorder(loopRecord(Law::mode, plant, traj, options, t, loop.plantState(t, x), no_filters, no_estimate, nan, u));
  };
  return integrateLoop(loop, x0, traj, options, duration, recordAt);
}

/// Which kind of part of one's own P is: a sampled controller has samplePeriod(), a
/// continuous law static mode and size; the checks name what is missing.
template <class P>
constexpr bool checkOwnPart() {
  static_assert(hasSamplePeriod<P>::value || hasLawTypes<P>::value,
                "cablestiff: simulate takes the cascade's options, a sampled controller (with samplePeriod(): "
                "SampledControllerCheck) or a continuous law (with static mode and size: ContinuousLawCheck)");
  return hasSamplePeriod<P>::value;
}
}  // namespace detail

/// Runs the stand's loop with a part of one's own and hands every record to `recorder`:
/// - a sampled controller (SampledControllerCheck: docs/control.md, "Your own
///   controller"): the sampled loop in the controller's drive mode; the plant starts at
///   its pre-loaded rest for options.controller.F2d (or at the plant part of
///   options.initial_state), the loop calls controller.initialise(0, q0, traj) with the
///   exact first measurement, then step() every controller.samplePeriod() with what the
///   sensors read. The record's filters and estimate are NaN unless the controller offers
///   filters() and observer() as the cascade does.
/// - a continuous law (ContinuousLawCheck: docs/control.md, "Your own continuous law"): its
///   loop (LawLoop) in the law's drive mode, from options.initial_state (plant, then the
///   law's states) or the plant's pre-loaded rest with law.restState(); the law measures
///   exactly; the record's filters and estimate are NaN.
/// options.mode and options.continuous are not used (a law is continuous, a controller
/// sampled; options.continuous set with a controller is refused).
/// @return the intervals in which a cable was slack
/// @throws std::invalid_argument for the cascade's options (ideal measurement, the
///         controller model, current limits, computation delay, half-sample compensation;
///         a law also sensors), a bad duration, initial state or sample period; as
///         simulate() otherwise.
template <class Part, class Recorder, std::enable_if_t<!std::is_base_of_v<LoopSettings, std::decay_t<Part>>, int> = 0>
std::vector<SlackInterval> simulate(const Parameters<double>& plant, const TrajectoryRef& traj, Part&& part,
                                    const ClosedLoopOptions& options, Recorder&& recorder) {
  static_assert(RecorderCheck<std::remove_reference_t<Recorder>>::value);
  if constexpr (detail::checkOwnPart<std::decay_t<Part>>()) {
    static_assert(!std::is_const_v<std::remove_reference_t<Part>>,
                  "cablestiff: a sampled controller is stepped by the loop: pass it as a non-const object");
    return detail::simulateOwn(plant, traj, part, options, recorder);
  } else {
    return detail::simulateLaw(plant, traj, std::as_const(part), options, recorder);
  }
}

/// Runs a part of one's own as above and records it in a ClosedLoopResult.
template <class Part, std::enable_if_t<!std::is_base_of_v<LoopSettings, std::decay_t<Part>>, int> = 0>
ClosedLoopResult simulate(const Parameters<double>& plant, const TrajectoryRef& traj, Part&& part,
                          const ClosedLoopOptions& options = {}) {
  using P = std::decay_t<Part>;
  constexpr bool sampled = detail::checkOwnPart<P>();
  if constexpr (sampled) {
    static_assert(SampledControllerCheck<P, TrajectoryRef>::value);
  } else {
    static_assert(ContinuousLawCheck<P>::value);
  }
  ClosedLoopResult res =
      detail::emptyResult(P::mode, !sampled, detail::checkedDuration(plant, traj, options), options.record_period);
  res.slack = simulate(plant, traj, std::forward<Part>(part), options, res);
  return res;
}

/// The closed loops of one drive mode and observer recorded in a ClosedLoopResult
/// (compiled.hpp).
#define CABLESTIFF_CLOSED_LOOP_INSTANCES(EXTERN, MODE, OBSERVER)                                          \
  EXTERN template std::vector<SlackInterval> detail::simulateSampled<MODE, OBSERVER, ClosedLoopResult>(    \
      const Parameters<double>&, const TrajectoryRef&, const ClosedLoopOptions&, double, ClosedLoopResult&); \
  EXTERN template std::vector<SlackInterval> detail::simulateContinuous<MODE, OBSERVER, ClosedLoopResult>( \
      const Parameters<double>&, const TrajectoryRef&, const ClosedLoopOptions&, double, ClosedLoopResult&);
#ifdef CABLESTIFF_COMPILED
CABLESTIFF_FOR_EACH_LOOP(CABLESTIFF_CLOSED_LOOP_INSTANCES, extern)
#endif

}  // namespace cablestiff
