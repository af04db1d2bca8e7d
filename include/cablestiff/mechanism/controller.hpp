#pragma once
/// @file mechanism/controller.hpp
/// The sampled cascade of any mechanism, for a real loop or the simulator
/// (docs/mechanisms.md, "The sampled loop"). Torque mode: the drive angles and the TCP
/// deflections in, currents out; position mode: the TCP deflections in, a ramp for each
/// ideal servo out (its angle phi_id,k and slope phi_id',k). The steps at sample t_k are
/// those of the stand's controller (control/controller.hpp):
///   1. observer (mechanism/observer.hpp): RK4 prediction under the held command over
///      the real interval since t_{k-1} (in pieces of at most Ts), correction with y_k;
///   2. filters c = (phi_1d..phi_Nd, integral e_1..e_d): the trapezoidal rule from
///      t_{k-1}, exact since the rates are affine in c at the estimate (slope -kL_i / bL_i
///      of phi_id', MechanismCascade::integralSlopes in the integrals):
///        dI_j   = h/2 (f_{k-1} + f(c_{k-1}))_{N+j},
///        dphi_i = [h/2 (f_{k-1} + f(c_{k-1}))_i + h/2 sum_j B_ij dI_j] / (1 + h/2 kL_i / bL_i);
///      position mode with the servos read at the command (ServoReading::command), the
///      drives at t_k sit at c_k itself: the exact step is repeated from c_{k-1} with the
///      drives at the last iterate until two iterates agree to 1e-14;
///   3. the cascade (mechanism/cascade.hpp) at c_k, the estimate and the reference r(t_k),
///      the currents cut at each drive's current limit (position mode: the ramps);
///   4. hold them until t_{k+1}.
/// The reference is a tip reference (isTipReference, mechanism/cascade.hpp); where it
/// jumps, the observer's stages take it from inside their interval, step 2's rates at t_k
/// from the left and step 3 from the right (one without sides is called once per
/// instant). Beyond the paper (docs/mechanisms.md, "The
/// sampled loop"): a one-sample computation delay (torque mode), and half-sample
/// compensation, which evaluates step 3 on the state and filters predicted to t_k + Ts/2
/// (position mode: the ramps' slopes are the chord phi_d' + Ts/2 phi_d''). step()
/// allocates nothing and throws nothing: what it could not use is flagged.
/// Step 1's observer may be one of one's own: BasicMechanismController<Observer> takes any
/// type with the members of MechanismObserver that isSampledMechanismObserver lists;
/// MechanismController is the one with the library's observer.

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "cablestiff/compiled.hpp"
#include "cablestiff/control/drive_mode.hpp"
#include "cablestiff/control/step_status.hpp"
#include "cablestiff/mechanism/cascade.hpp"
#include "cablestiff/mechanism/observer.hpp"

namespace cablestiff {

struct MechanismControllerSettings {
  MechanismCascadeSettings cascade{};
  double sample_period = 1e-3;  ///< Ts [s]
  /// Torque: the drives take currents. Position: they are ideal servos, each following
  /// the ramp phi_id,k + phi_id',k (t - t_k) until t_{k+1}.
  DriveMode drive_mode = DriveMode::torque;
  /// Position mode: the drives the laws see at t_k.
  ServoReading servo_reading = ServoReading::command;
  /// While a drive whose target follows the tip force is saturated, the integrals of the
  /// TCP errors are held (conditional integration).
  bool anti_windup = true;
  /// Torque mode: the currents computed at t_k reach the drives at t_{k+1} (a real stand's
  /// one-sample computation and bus delay); the observer predicts with what the drives got.
  bool computation_delay = false;
  /// The laws evaluated on the estimate and the filters predicted to t_k + Ts/2 (one RK4
  /// half step of the controller's model and filters under the currents step 3 gave), so
  /// that the held currents are those of the interval's middle; position mode: each
  /// ramp's slope is the chord phi_d' + Ts/2 phi_d''.
  bool half_sample_compensation = false;
  /// A sample whose interval since the last one differs from Ts by more than this fraction
  /// of Ts is flagged (StepStatus::interval_off); it is integrated over its real interval.
  double interval_tolerance = 0.1;
};

/// What the controller gives the drives to hold until the next sample.
struct MechanismCommand {
  DriveMode drive_mode = DriveMode::torque;
  Eigen::VectorXd currents;   ///< torque mode: after the drives' limits [A]; position mode zero
  /// Position mode: each servo's angle at the sample that computed the command
  /// (lastSampleTime(); a held command's is that of the last sample taken) and its ramp's
  /// slope from then on [rad, rad/s].
  Eigen::VectorXd servo_angles, servo_rates;
  Eigen::VectorXi saturated;  ///< per drive: 1 where its limit cut the computed current
  /// No tensions within the bounds gave the tip force the TCP law asked for: the filters
  /// and the currents were held (position mode: the servos stop where their ramps took
  /// them at this sample).
  bool infeasible = false;
  StepStatus status;  ///< what the step that returned this command found
};

namespace detail {
template <class O, class = void>
struct hasSampledMechanismObserverMembers : std::false_type {};
template <class O>
struct hasSampledMechanismObserverMembers<
    O, std::void_t<decltype(std::declval<const O&>().model()), decltype(std::declval<const O&>().samplePeriod()),
                   decltype(std::declval<const O&>().driveMode()), decltype(std::declval<const O&>().measurementSize()),
                   decltype(std::declval<const O&>().estimate()), decltype(std::declval<const O&>().tipForce()),
                   decltype(std::declval<const O&>().restState()),
                   decltype(std::declval<O&>().setEstimate(std::declval<const Eigen::VectorXd&>())),
                   decltype(std::declval<O&>().setTipForce(std::declval<const Eigen::VectorXd&>())),
                   decltype(std::declval<O&>().clearTipForce()),
                   decltype(std::declval<O&>().step(std::declval<const Eigen::Ref<const Eigen::VectorXd>&>(),
                                                    std::declval<const MechanismIntervalInputs&>(), 0.0)),
                   decltype(std::declval<O&>().predict(std::declval<const MechanismIntervalInputs&>(), 0.0))>>
    : std::bool_constant<
          std::is_convertible_v<decltype(std::declval<const O&>().model()), const Mechanism<double>&> &&
          std::is_convertible_v<decltype(std::declval<const O&>().samplePeriod()), double> &&
          std::is_same_v<std::decay_t<decltype(std::declval<const O&>().driveMode())>, DriveMode> &&
          std::is_convertible_v<decltype(std::declval<const O&>().measurementSize()), int> &&
          std::is_same_v<decltype(std::declval<const O&>().estimate()), const Eigen::VectorXd&> &&
          std::is_same_v<decltype(std::declval<const O&>().tipForce()), const Eigen::VectorXd&> &&
          std::is_same_v<decltype(std::declval<const O&>().restState()), const Eigen::VectorXd&> &&
          std::is_same_v<decltype(std::declval<O&>().step(std::declval<const Eigen::Ref<const Eigen::VectorXd>&>(),
                                                          std::declval<const MechanismIntervalInputs&>(), 0.0)),
                         bool> &&
          std::is_same_v<decltype(std::declval<O&>().predict(std::declval<const MechanismIntervalInputs&>(), 0.0)),
                         bool>> {};

/// s, or std::invalid_argument naming the setting that is out of range.
inline const MechanismControllerSettings& checkedControllerSettings(const MechanismControllerSettings& s);
}  // namespace detail

/// Whether O can be a sampled controller's observer: MechanismObserver's members, with
/// its meaning (mechanism/observer.hpp, docs/mechanisms.md "Your own observer"):
///   model() (const Mechanism<double>&: what it estimates; the cascade's layout),
///   samplePeriod() [s], driveMode(), measurementSize() (N + d, or d in position mode);
///   estimate(), restState() (const Eigen::VectorXd&, the model's state as
///   MechanismLayout in the cart's frame), tipForce() (const Eigen::VectorXd&, d entries
///   or none);
///   setEstimate(x), setTipForce(f), clearTipForce();
///   step(y, in, h) and predict(in, h) (y an Eigen::Ref<const Eigen::VectorXd>, in the
///   MechanismIntervalInputs, h [s]) returning bool, false with the estimate unchanged
///   where it could not be used.
/// The controller's step() is allocation- and exception-free if these are; step() must
/// then take y as an Eigen::Ref<const Eigen::VectorXd> (or a template) and `in` by const
/// reference: an Eigen::VectorXd or a copy of `in` would allocate at every sample.
template <class O>
inline constexpr bool isSampledMechanismObserver = detail::hasSampledMechanismObserverMembers<O>::value;

/// @tparam Observer step 1's observer (isSampledMechanismObserver)
template <class Observer = MechanismObserver>
class BasicMechanismController {
  static_assert(isSampledMechanismObserver<Observer>,
                "cablestiff: a mechanism controller's observer needs model(), samplePeriod(), driveMode(), "
                "measurementSize(), estimate(), restState(), tipForce(), setEstimate(x), setTipForce(f), "
                "clearTipForce(), step(y, in, h) and predict(in, h), as MechanismObserver's "
                "(mechanism/observer.hpp)");
  static constexpr bool library_observer = std::is_same_v<Observer, MechanismObserver>;

 public:
  using ObserverType = Observer;

  /// The cascade on `model` (what the controller believes: the lumped beam or the
  /// plant's modes) with the library's observer, its gain placed at `poles` (default:
  /// the stand's, observerPolesFor).
  /// @throws std::invalid_argument for an invalid model, settings or poles.
  template <bool B = library_observer, class = std::enable_if_t<B>>
  explicit BasicMechanismController(Mechanism<double> model, const MechanismControllerSettings& s = {})
      : BasicMechanismController(model, s, observerPolesFor(model)) {}
  template <bool B = library_observer, class = std::enable_if_t<B>>
  BasicMechanismController(Mechanism<double> model, const MechanismControllerSettings& s,
                           const MechanismObserverPoles& poles)
      : BasicMechanismController(std::move(model), s, poles, PlacedObserver{}) {}
  /// With a given observer (the library's with the user's gain, or one's own); its model
  /// must have the cascade's layout, its sample period must be s.sample_period and its
  /// drive mode s.drive_mode.
  /// @throws std::invalid_argument for an invalid model or settings, or an observer that
  ///         does not fit them (naming what differs).
  BasicMechanismController(Mechanism<double> model, const MechanismControllerSettings& s, Observer observer);

  /// Starts at the pre-loaded rest at time t0: filters and estimate there, the command
  /// the cascade computes for the reference at t0.
  template <class ReferenceFn>
  void initialise(double t0, const ReferenceFn& reference) {
    tipReferenceAt(reference, t0, Side::right, r_);
    start(t0, observer_.restState(), rest_filter_);
  }

  /// Starts from a given estimate (the model's state, then the observer's tip-force
  /// estimate if it has one; without it, no force) and filter state at time t0, computing
  /// the command there. Position mode: the servos start at rest at the filter angles (the
  /// estimate's drive entries are replaced).
  template <class ReferenceFn>
  void setState(double t0, const Eigen::Ref<const Eigen::VectorXd>& estimate,
                const Eigen::Ref<const Eigen::VectorXd>& filters, const ReferenceFn& reference) {
    tipReferenceAt(reference, t0, Side::right, r_);
    start(t0, estimate, filters);
  }

  /// One sample at t with measurement y = (phi_1..phi_N [rad], w_1..w_d [m]) (position
  /// mode: w alone), w_j the TCP's deflection from the cart (x_n - x along direction j),
  /// as MechanismObserver::measure. Allocates nothing (but where a reference of another
  /// number of directions resizes what it fills) and throws nothing: a measurement of
  /// another length, not finite or out of the cables' reach is not used (the observer
  /// predicts only), a time that does not advance computes nothing, an estimate the laws
  /// cannot use (or a reference whose right limit at t leaves the cables' reach, or that
  /// has not d entries) undoes the step; the command's status says which.
  template <class ReferenceFn>
  const MechanismCommand& step(double t, const Eigen::Ref<const Eigen::VectorXd>& y, const ReferenceFn& reference) {
    return sample(t, y, false, reference);
  }

  /// One sample with the model's true state x (as MechanismLayout, in the cart's frame)
  /// instead of a measurement, for an analysis with ideal measurement: the estimate is set
  /// to x (a tip-force estimate to zero; position mode: the drives where the ramps took
  /// them). A state that is not finite, of another length or out of the cables' reach is
  /// rejected as a measurement is (the observer predicts).
  template <class ReferenceFn>
  const MechanismCommand& stepIdeal(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const ReferenceFn& reference) {
    return sample(t, x, true, reference);
  }

  /// What the drives hold until the next sample.
  const MechanismCommand& command() const { return applied_; }
  /// The command computed at the last sample (the same as command() without the delay).
  const MechanismCommand& computed() const { return command_; }
  /// (phi_1d..phi_Nd [rad], integral e_1..e_d [m s]) at the last sample.
  const Eigen::VectorXd& filters() const { return c_; }
  /// The cascade's output at the last sample (wrench, targets, rates), before any
  /// half-sample prediction.
  const MechanismCascadeOutput& output() const { return out_; }
  const Observer& observer() const { return observer_; }
  const MechanismCascade& cascade() const { return cascade_; }
  /// The tensions the cascade's distribution gives a zero wrench, which hold the model at
  /// its pre-loaded rest [N], and the filter state there.
  const Eigen::VectorXd& restTensions() const { return rest_tensions_; }
  const Eigen::VectorXd& restFilters() const { return rest_filter_; }
  const MechanismControllerSettings& settings() const { return settings_; }
  double samplePeriod() const { return settings_.sample_period; }
  double lastSampleTime() const { return t_last_; }

 private:
  static constexpr int kMaxPieces = 50;
  static constexpr int kMaxServoIterations = 20;

  /// The library's observer, its gain placed at `poles` at the cascade's rest (a template,
  /// so that an explicit instantiation for another observer leaves it out).
  struct PlacedObserver {};
  template <bool B = library_observer, class = std::enable_if_t<B>>
  BasicMechanismController(Mechanism<double> model, const MechanismControllerSettings& s,
                           const MechanismObserverPoles& poles, PlacedObserver)
      : settings_(detail::checkedControllerSettings(s)),
        cascade_(std::move(model), s.cascade),
        rest_filter_(cascade_.restFilter(&rest_tensions_)),
        observer_(cascade_.model(), rest_tensions_, s.sample_period, poles, s.drive_mode),
        data_(cascade_.model()) {
    setUp();
  }

  /// step() (v the measurement) or stepIdeal() (v the state).
  template <class ReferenceFn>
  const MechanismCommand& sample(double t, const Eigen::Ref<const Eigen::VectorXd>& v, bool ideal,
                                 const ReferenceFn& reference) {
    StepStatus status;
    const double h = interval(t, status);
    if (status.sample_repeated) return held(status);
    copyEntries(before_, observer_.estimate());
    copyEntries(force_before_, observer_.tipForce());
    tipReferenceAt(reference, t, Side::left, r_);
    if constexpr (tipReferenceHasSides<ReferenceFn>)
      tipReferenceAt(reference, t, Side::right, r_right_);
    else
      r_right_.assign(r_);  // one value at t
    if (!r_.hasSize(data_.layout.directions) || !r_right_.hasSize(data_.layout.directions)) {
      r_ = TipReference(data_.layout.directions);  // resized by that reference (allocating): back for the next
      r_right_ = r_;
      return undo(status);
    }
    status.measurement_rejected = ideal ? !stateUsable(v) : !measurementUsable(v);
    if (ideal && !status.measurement_rejected) {
      seen_ = v;
      if (settings_.drive_mode == DriveMode::position) servosAt(h, seen_);
      observer_.setEstimate(seen_);
      observer_.clearTipForce();
    } else {
      const double Ts = settings_.sample_period;
      const int n = h <= Ts ? 1 : static_cast<int>(std::min<double>(kMaxPieces, std::ceil(h / Ts - 1e-9)));
      const double piece = h / n;
      const bool servos = settings_.drive_mode == DriveMode::position;
      copyEntries(in_.currents, applied_.currents);
      copyEntries(in_.servo_rates, applied_.servo_rates);
      for (int j = 1; j <= n; ++j) {
        const double end = t - (n - j) * piece;
        if (servos) in_.servo_angles = applied_.servo_angles + ((j - 1) * piece) * applied_.servo_rates;
        tipReferenceAt(reference, end - piece, Side::right, in_.cart[0]);
        tipReferenceAt(reference, end - piece / 2, Side::right, in_.cart[1]);
        if (j < n)
          tipReferenceAt(reference, end, Side::left, in_.cart[2]);
        else
          in_.cart[2].assign(r_);  // end == t
        const bool correct = j == n && !status.measurement_rejected;
        if (!(correct ? observer_.step(v, in_, piece) : observer_.predict(in_, piece))) return undo(status);
      }
    }
    if (settings_.half_sample_compensation) {
      const double half = settings_.sample_period / 2;
      half_.cart[0] = r_right_;
      tipReferenceAt(reference, t + half / 2, Side::right, half_.cart[1]);
      tipReferenceAt(reference, t + half, Side::left, half_.cart[2]);
      if constexpr (tipReferenceHasSides<ReferenceFn>)
        tipReferenceAt(reference, t + half, Side::right, half_end_);
      else
        half_end_.assign(half_.cart[2]);
    }
    return update(t, h, status);
  }

  /// The checks of the observer against the cascade and the workspace, for the constructors.
  void setUp();
  void start(double t0, const Eigen::Ref<const Eigen::VectorXd>& estimate,
             const Eigen::Ref<const Eigen::VectorXd>& filters);
  /// Steps 2-4 at t with the estimate updated and the reference r(t) from the left in r_,
  /// from the right in r_right_.
  const MechanismCommand& update(double t, double h, const StepStatus& status);
  /// Step 2's exact trapezoidal step over h from c_before_ into c_, at the prepared state;
  /// false where its distribution is infeasible.
  bool trapezoidalStep(double h, bool hold_integrals);
  /// Step 2 in position mode at the command: trapezoidalStep repeated with the servos at
  /// the last iterate (the file's comment).
  bool servoIteration(double h, bool hold_integrals);
  /// The laws at c_, estimate m and reference r into out_, the drives as the mode and the
  /// servo reading have them (`prepared`: the cascade is prepared at m and r, or at its
  /// tip with other drives).
  bool lawsAt(const Eigen::VectorXd& m, const TipReference& r, bool prepared);
  /// Position mode, the servos read at the command: the laws see the drives at the filters.
  bool servosAtCommand() const {
    return settings_.drive_mode == DriveMode::position && settings_.servo_reading == ServoReading::command;
  }
  /// Position mode: x's drive entries where the held ramps are `elapsed` [s] after t_{k-1}.
  void servosAt(double elapsed, Eigen::VectorXd& x) const;
  /// command_ from the laws at the estimate and the filters one RK4 half step ahead,
  /// the references of that half step in half_ and half_end_; left as it is where the
  /// half step leaves the cables' reach or the tensions' window.
  void compensate();
  double interval(double t, StepStatus& status) const;
  const MechanismCommand& held(const StepStatus& status);
  const MechanismCommand& undo(StepStatus status);
  /// Whether y can be used: the observer's measurement size, finite, the TCP within the
  /// cables' reach.
  bool measurementUsable(const Eigen::Ref<const Eigen::VectorXd>& y);
  bool estimateUsable();
  /// Whether x can be the estimate: the model's length, finite, within the cables' reach.
  bool stateUsable(const Eigen::Ref<const Eigen::VectorXd>& x);
  /// The command of `out` into command_: the currents cut at the limits, or the ramps.
  void emit(const MechanismCascadeOutput& out);

  MechanismControllerSettings settings_;
  MechanismCascade cascade_;
  Eigen::VectorXd rest_tensions_, rest_filter_;
  Observer observer_;
  MechanismData<double> data_;  // the reach checks and the half step's equations
  MechanismIntervalInputs in_;
  TipReference r_, r_right_;
  MechanismCascadeOutput out_;
  MechanismCommand command_, applied_, delayed_;
  Eigen::VectorXd c_, c_before_, c_iterate_, rates_, before_, force_before_, probe_;
  Eigen::MatrixXd slopes_;
  int measured_ = 0;  // the measurement's length: N + d, position mode d
  // The half-sample prediction: its references, inputs, output and RK4 workspace of the
  // joint state (estimate in the world frame, filters).
  MechanismIntervalInputs half_;
  TipReference half_end_;
  MechanismInput<double> half_input_[3];
  MechanismCascadeOutput half_out_;
  Eigen::VectorXd joint_, joint_end_, seen_, joint_k_[5];
  double t_last_ = 0;
};

}  // namespace cablestiff

#include "cablestiff/mechanism/controller-inl.hpp"

namespace cablestiff {
/// The controller with the library's observer.
using MechanismController = BasicMechanismController<>;
#ifdef CABLESTIFF_COMPILED
extern template class BasicMechanismController<MechanismObserver>;
#endif
}  // namespace cablestiff
