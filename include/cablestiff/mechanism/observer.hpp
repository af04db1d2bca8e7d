#pragma once
/// @file mechanism/observer.hpp
/// The sampled observer of any mechanism (docs/mechanisms.md, "The sampled loop"): a
/// current estimator of the model's state (MechanismLayout) from what a stand measures.
/// Torque mode: the whole state from each drive's angle and the TCP's deflection along
/// each direction,
///   y = C x = (phi_1..phi_N, w_1..w_d),   w_j = sum_n q_jn   [rad, m];
/// position mode: the structure's coordinates from the deflections alone, y = (w_1..w_d),
/// the drives being the ideal servos' ramps, known from the commands (the state's drive
/// entries are theirs).
/// predict over the interval h: one classical RK4 step of M1-M4 under the held currents
/// (position mode: along the servo ramps),
/// the cart at the reference at the step's start, middle and end, taken in the world
/// frame as the stand's observer does (the first mode of each direction carries the
/// cart's displacement; in the cart's frame the step differs by O(h^5) where the
/// reference moves);
/// correct:  x = x+ + L (y - C x+).
/// With a tip-force estimate (a disturbance observer, as control/observer.hpp's
/// DisturbanceObserver), the state gains a constant force per direction, f' = 0, which the
/// prediction applies to the tip; the laws see the model's state alone.
/// The gain is the caller's or placeMechanismObserverPoles', designed on the one-step
/// map's Jacobian Phi at the model's pre-loaded rest (automatic differentiation):
///   one mode per direction (y is every estimated position): the decoupled construction of
///   control/observer_design.hpp, each coordinate's error at the images exp(s Ts) of
///   s^2 + 2 zeta w s + w^2 (on paperStand() the stand's own design);
///   more modes, or a tip-force estimate: Luenberger's Sylvester equation, each drive's
///   error (torque mode) at its pair and each direction's at the product of the TCP's pair, one pair per
///   higher mode and the force's real pole, solved in scaled states (rates over their
///   pole's w, the force over m w^2 of the direction's TCP pair, m = 1 / sum_n 1/m_n), as
///   control/observer.hpp's disturbance design.
/// The current estimator's gain is Phi^-1 times the predictor's.

#include <Eigen/Core>

#include "cablestiff/compiled.hpp"
#include "cablestiff/control/observer_design.hpp"
#include "cablestiff/mechanism/cascade.hpp"
#include "cablestiff/mechanism/dynamics.hpp"
#include "cablestiff/mechanism/statics.hpp"

namespace cablestiff {

/// The observer's error poles: w [rad/s] of each pair s^2 + 2 zeta w s + w^2.
struct MechanismObserverPoles {
  Eigen::VectorXd drives;      ///< per drive, N entries [rad/s]; not used in position mode
  Eigen::VectorXd directions;  ///< the TCP deflection's, per direction, d entries [rad/s]
  Eigen::VectorXd modes;       ///< modes 2..M, alike in every direction, M - 1 entries [rad/s]
  double zeta = 0.5;           ///< [-], in [0, 1)
  /// w [rad/s] of each direction's tip-force estimate, its error at s = -w; 0: the
  /// observer estimates no tip force.
  double tip_force = 0.0;
};

/// The stand's observer poles carried to `model`: drives 1, 3, ... at w_phi1 and drives
/// 2, 4, ... at w_phi2 (the presets alternate the paper's two drives), every direction
/// at w_xn, and mode n >= 2 at its own undamped frequency sqrt(k_n / m_n) in the first
/// direction; with `tip_force`, a tip-force estimate at w_force.
CABLESTIFF_INLINE MechanismObserverPoles observerPolesFor(const Mechanism<double>& model,
                                                          const ObserverPoles& stand = {}, bool tip_force = false);

/// The inputs over one sample interval: what the drives hold (torque mode the currents,
/// position mode the servo ramp from its angles and rates at the interval's start) and
/// the reference (where the cart is) at the interval's start, middle and end.
struct MechanismIntervalInputs {
  DriveMode drive_mode = DriveMode::torque;
  Eigen::VectorXd currents;  ///< [A], N entries
  Eigen::VectorXd servo_angles, servo_rates;  ///< [rad, rad/s], N entries
  TipReference cart[3];

  MechanismIntervalInputs() = default;
  MechanismIntervalInputs(int cables, int directions)
      : currents(Eigen::VectorXd::Zero(cables)), servo_angles(currents), servo_rates(currents),
        cart{TipReference(directions), TipReference(directions), TipReference(directions)} {}

  /// The equations' inputs at the interval's start, middle and end (no tip force).
  void stages(MechanismInput<double> (&u)[3]) const {
    for (int s = 0; s < 3; ++s) {
      u[s].drive_mode = drive_mode;
      copyEntries(u[s].currents, currents);
      copyEntries(u[s].cart, cart[s].x);
      copyEntries(u[s].cart_rate, cart[s].dx);
      copyEntries(u[s].cart_acceleration, cart[s].ddx);
    }
  }
};

namespace detail {
/// A gain of the right shape for an observer of `model` in drive mode `mode` (the
/// estimated states, and d more rows with a tip-force estimate; a column per measured
/// entry), every entry finite.
/// @throws std::invalid_argument naming the shape wanted or the entry
CABLESTIFF_INLINE void requireObserverGain(const Mechanism<double>& model, const Eigen::MatrixXd& L, DriveMode mode);
}  // namespace detail

/// The sampled observer. step() and predict() allocate nothing and throw nothing.
class MechanismObserver {
 public:
  /// An observer of `model` with the gain L (one column per measured entry, N + d in
  /// torque mode and d in position mode; one row per estimated state, 2 (N + d M) in
  /// torque mode and 2 d M in position mode, in the order of integratedStates(), and d
  /// more for a tip-force estimate), started at the model's rest under `rest_tensions` [N]
  /// with no tip force.
  /// @param sample_period the Ts [s] the gain is designed for (> 0)
  /// @throws std::invalid_argument for an invalid model, rest tensions that leave the tip
  ///         a net force, a bad sample period, or a gain of the wrong size or not finite.
  CABLESTIFF_INLINE MechanismObserver(Mechanism<double> model, const Eigen::VectorXd& rest_tensions,
                                      double sample_period, Eigen::MatrixXd L, DriveMode mode = DriveMode::torque);
  /// With the gain of placeMechanismObserverPoles for `poles`.
  CABLESTIFF_INLINE MechanismObserver(Mechanism<double> model, const Eigen::VectorXd& rest_tensions,
                                      double sample_period, const MechanismObserverPoles& poles,
                                      DriveMode mode = DriveMode::torque);

  const Mechanism<double>& model() const { return model_; }
  const Eigen::MatrixXd& gain() const { return L_; }
  double samplePeriod() const { return Ts_; }
  DriveMode driveMode() const { return mode_; }
  int measurementSize() const {
    return (mode_ == DriveMode::torque ? data_.layout.cables : 0) + data_.layout.directions;
  }
  /// The model's state (MechanismLayout), what the laws see.
  const Eigen::VectorXd& estimate() const { return x_; }
  /// @throws std::invalid_argument for another length than the model's state's.
  CABLESTIFF_INLINE void setEstimate(const Eigen::Ref<const Eigen::VectorXd>& x);
  /// Whether it estimates a tip force, and the estimate along each direction [N] (d
  /// entries; none without).
  bool estimatesTipForce() const { return f_.size() > 0; }
  const Eigen::VectorXd& tipForce() const { return f_; }
  /// @throws std::invalid_argument for another length than tipForce()'s.
  CABLESTIFF_INLINE void setTipForce(const Eigen::Ref<const Eigen::VectorXd>& f);
  void clearTipForce() { f_.setZero(); }
  /// Back to the pre-loaded rest, no tip force.
  void reset() { x_ = rest_.state, f_.setZero(); }
  /// The pre-loaded rest the observer starts at, and the currents that hold it [A].
  const Eigen::VectorXd& restState() const { return rest_.state; }
  const Eigen::VectorXd& restCurrents() const { return rest_.holding; }

  /// y = C x of a state x in the model's layout (torque mode the drive angles, then each
  /// direction's deflection; position mode the deflections).
  CABLESTIFF_INLINE void measure(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y) const;

  /// Predicts over h [s] from the last estimate and corrects with y.
  /// @return false, the estimate unchanged, if y is not measurementSize() long, the
  ///         inputs are not sized for the model and this drive mode, or a prediction
  ///         stage left the cables' reach
  CABLESTIFF_INLINE bool step(const Eigen::Ref<const Eigen::VectorXd>& y, const MechanismIntervalInputs& in,
                              double h);
  /// The prediction alone, for a sample whose measurement is not usable (false as step()).
  CABLESTIFF_INLINE bool predict(const MechanismIntervalInputs& in, double h);

 private:
  CABLESTIFF_INLINE bool propagate(const MechanismIntervalInputs& in, double h);

  Mechanism<double> model_;
  double Ts_;
  DriveMode mode_;
  MechanismData<double> data_;
  MechanismRest<double> rest_;
  Eigen::MatrixXd L_;
  Eigen::VectorXi rows_;  // the entry of (state, tip force) each row of L corrects
  Eigen::VectorXd x_, f_;                       // the model's state, the tip-force estimate
  Eigen::VectorXd pred_, e_, world_, cart_frame_;  // pred_, world_: the model's state, then the force
  MechanismInput<double> stage_[3];
  Eigen::VectorXd k_[5];
};

/// The Jacobian of the observer's model at the rest under `rest_tensions`, in the
/// estimated states (integratedStates), exact by automatic differentiation: of the
/// one-step map (one RK4 step over Ts under the holding currents, or with the servos at
/// rest, the cart at 0) for a sample period Ts > 0, of M1-M4 themselves for Ts = 0 (the
/// continuous observer's); with `tip_force`, with a constant tip force per direction
/// appended (zero at the rest).
CABLESTIFF_INLINE Eigen::MatrixXd observerJacobian(const Mechanism<double>& model, const Eigen::VectorXd& rest_tensions,
                                                   double sample_period, bool tip_force = false,
                                                   DriveMode mode = DriveMode::torque);

/// C of y = C z for the estimate z (the estimated states, integratedStates, then with
/// `tip_force` a force per direction, not measured): what a stand measures (measuredOutputs).
CABLESTIFF_INLINE Eigen::MatrixXd observerMeasurementMatrix(const Mechanism<double>& model, bool tip_force = false,
                                                            DriveMode mode = DriveMode::torque);

/// The observer's error dynamics linearised at the rest under `rest_tensions` for the
/// gain L (with a tip-force estimate where L has its rows): (I - L C) Phi for a sample
/// period Ts > 0 (the current estimator), A - L C for Ts = 0; their eigenvalues are the
/// error poles.
/// @throws std::invalid_argument for a gain of the wrong shape or a bad sample period.
CABLESTIFF_INLINE Eigen::MatrixXd observerErrorDynamics(const Mechanism<double>& model,
                                                        const Eigen::VectorXd& rest_tensions, double sample_period,
                                                        const Eigen::MatrixXd& L, DriveMode mode = DriveMode::torque);

/// The gain that places the observer's error poles at `poles` (the file's comment),
/// designed at the rest under `rest_tensions`: the current estimator's of
/// MechanismObserver for a sample period Ts > 0; for Ts = 0 the continuous observer's
/// (mechanism/continuous_observer.hpp), each pair at s^2 + 2 zeta w s + w^2 itself and the
/// force at s = -w, the Sylvester design then also in time scaled by the first
/// direction's w.
/// @throws std::invalid_argument for pole vectors of the wrong length, a pole frequency
///         that is not positive and finite, zeta outside [0, 1), a sample period that is
///         negative or not finite, or poles the state is not observable with.
CABLESTIFF_INLINE Eigen::MatrixXd placeMechanismObserverPoles(const Mechanism<double>& model,
                                                              const Eigen::VectorXd& rest_tensions,
                                                              double sample_period,
                                                              const MechanismObserverPoles& poles,
                                                              DriveMode mode = DriveMode::torque);

}  // namespace cablestiff

#ifndef CABLESTIFF_COMPILED
#include "cablestiff/mechanism/observer-inl.hpp"
#endif
