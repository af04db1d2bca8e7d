#pragma once
/// @file mechanism/controller-inl.hpp
/// The definitions of mechanism/controller.hpp's class template, included by that header;
/// in the compiled mode the library holds BasicMechanismController<MechanismObserver>'s
/// (compiled.hpp), and a translation unit instantiates them for an observer of its own.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Core>

#include "cablestiff/mechanism/controller.hpp"

namespace cablestiff {

namespace detail {
inline const MechanismControllerSettings& checkedControllerSettings(const MechanismControllerSettings& s) {
  if (!std::isfinite(s.sample_period) || !(s.sample_period > 0)) {
    std::ostringstream os;
    os << "cablestiff: the mechanism controller's sample period must be positive and finite, got "
       << s.sample_period << " s";
    throw std::invalid_argument(os.str());
  }
  if (s.computation_delay && s.drive_mode == DriveMode::position)
    throw std::invalid_argument(
        "cablestiff: the mechanism controller's computation delay is modelled in torque mode (position mode "
        "holds no currents to delay)");
  if (s.computation_delay && s.half_sample_compensation)
    throw std::invalid_argument(
        "cablestiff: the mechanism controller's computation delay and half-sample compensation exclude each other "
        "(the compensation evaluates the laws for the interval the command is held in)");
  if (!std::isfinite(s.interval_tolerance) || !(s.interval_tolerance >= 0)) {
    std::ostringstream os;
    os << "cablestiff: interval tolerance must be >= 0 and finite (a fraction of Ts), got " << s.interval_tolerance;
    throw std::invalid_argument(os.str());
  }
  return s;
}
}  // namespace detail

template <class Observer>
BasicMechanismController<Observer>::BasicMechanismController(Mechanism<double> model,
                                                             const MechanismControllerSettings& s, Observer observer)
    : settings_(detail::checkedControllerSettings(s)),
      cascade_(std::move(model), s.cascade),
      rest_filter_(cascade_.restFilter(&rest_tensions_)),
      observer_(std::move(observer)),
      data_(cascade_.model()) {
  setUp();
}

template <class Observer>
void BasicMechanismController<Observer>::setUp() {
  const MechanismLayout l = data_.layout, o(observer_.model());
  const MechanismControllerSettings& s = settings_;
  if (o.cables != l.cables || o.directions != l.directions || o.modes != l.modes) {
    std::ostringstream os;
    os << "cablestiff: the observer's model '" << observer_.model().name << "' has " << o.cables << " cables, "
       << o.directions << " directions and " << o.modes << " modes, the controller's '" << cascade_.model().name
       << "' " << l.cables << ", " << l.directions << " and " << l.modes;
    throw std::invalid_argument(os.str());
  }
  if (observer_.driveMode() != s.drive_mode)
    throw std::invalid_argument(std::string("cablestiff: the observer is designed for ") +
                                driveModeName(observer_.driveMode()) + " mode, the controller runs in " +
                                driveModeName(s.drive_mode) + " mode");
  if (observer_.samplePeriod() != s.sample_period) {
    std::ostringstream os;
    os << "cablestiff: the observer was designed for a sample period of " << observer_.samplePeriod()
       << " s, the controller samples at " << s.sample_period << " s";
    throw std::invalid_argument(os.str());
  }
  const int N = l.cables, d = l.directions, n = l.states();
  const int ny = (s.drive_mode == DriveMode::torque ? N : 0) + d;
  const Eigen::Index nf = observer_.tipForce().size();
  if (observer_.measurementSize() != ny || observer_.restState().size() != n || observer_.estimate().size() != n ||
      (nf != 0 && nf != d)) {
    std::ostringstream os;
    os << "cablestiff: the observer of '" << observer_.model().name << "' measures " << observer_.measurementSize()
       << " entries and estimates " << observer_.estimate().size() << " states (rest state "
       << observer_.restState().size() << ") and " << nf << " tip forces; the controller of '"
       << cascade_.model().name << "' in " << driveModeName(s.drive_mode) << " mode measures " << ny
       << ", estimates " << n << " states and " << d << " tip forces or none";
    throw std::invalid_argument(os.str());
  }
  measured_ = ny;
  in_ = MechanismIntervalInputs(N, d);
  in_.drive_mode = s.drive_mode;
  r_ = TipReference(d);
  r_right_ = r_;
  out_ = MechanismCascadeOutput(N, d);
  command_.currents = Eigen::VectorXd::Zero(N);
  command_.saturated = Eigen::VectorXi::Zero(N);
  command_.drive_mode = s.drive_mode;
  command_.servo_angles = Eigen::VectorXd::Zero(N);
  command_.servo_rates = command_.servo_angles;
  delayed_ = command_;
  half_ = MechanismIntervalInputs(N, d);
  half_end_ = r_;
  for (MechanismInput<double>& u : half_input_) u = MechanismInput<double>(cascade_.model());
  half_out_ = out_;
  joint_ = Eigen::VectorXd::Zero(n + N + d);
  joint_end_ = joint_;
  for (Eigen::VectorXd& k : joint_k_) k = joint_;
  seen_ = Eigen::VectorXd::Zero(n);
  c_ = rest_filter_;
  c_before_ = c_;
  c_iterate_ = c_;
  rates_ = Eigen::VectorXd::Zero(N + d);
  before_ = observer_.restState();
  force_before_ = observer_.tipForce();
  probe_ = Eigen::VectorXd::Zero(l.states());
  slopes_ = Eigen::MatrixXd::Zero(N, d);
  start(0.0, observer_.restState(), rest_filter_);
}

template <class Observer>
void BasicMechanismController<Observer>::start(double t0, const Eigen::Ref<const Eigen::VectorXd>& estimate,
                                               const Eigen::Ref<const Eigen::VectorXd>& filters) {
  const MechanismLayout& l = data_.layout;
  const Eigen::Index n = l.states(), nf = observer_.tipForce().size();
  if ((estimate.size() != n && estimate.size() != n + nf) || filters.size() != l.cables + l.directions) {
    std::ostringstream os;
    os << "cablestiff: mechanism '" << cascade_.model().name << "': a start needs " << n << " estimated states"
       << (nf > 0 ? " (and " + std::to_string(nf) + " for the tip force)" : std::string()) << " and "
       << l.cables + l.directions << " filter states, got " << estimate.size() << " and " << filters.size();
    throw std::invalid_argument(os.str());
  }
  if (!r_.hasSize(l.directions)) {
    std::ostringstream os;
    os << "cablestiff: mechanism '" << cascade_.model().name << "' moves in " << l.directions
       << " directions, the reference at the start gives " << r_.x.size() << " (x_d), " << r_.dx.size() << ", "
       << r_.ddx.size() << " and " << r_.dddx.size() << " entries";
    throw std::invalid_argument(os.str());
  }
  seen_ = estimate.head(n);
  if (settings_.drive_mode == DriveMode::position)  // the servos at rest at the filter angles
    placeServos(l, filters.head(l.cables), Eigen::VectorXd::Zero(l.cables), seen_);
  observer_.setEstimate(seen_);
  observer_.clearTipForce();
  if (estimate.size() > n) observer_.setTipForce(estimate.tail(nf));
  if (!estimateUsable())
    throw std::invalid_argument("cablestiff: mechanism '" + cascade_.model().name +
                                "': the start's estimate is not finite or out of the cables' reach");
  c_ = filters;
  if (!lawsAt(observer_.estimate(), r_, false))
    throw std::invalid_argument("cablestiff: mechanism '" + cascade_.model().name +
                                "': no cable tensions within the bounds give the tip force at the start");
  rates_ = out_.rates;
  emit(out_);
  applied_ = command_;
  delayed_ = command_;
  applied_.status = StepStatus{};
  t_last_ = t0;
}

template <class Observer>
const MechanismCommand& BasicMechanismController<Observer>::update(double t, double h, const StepStatus& status) {
  if (!estimateUsable()) return undo(status);
  const int N = data_.layout.cables;
  const Eigen::VectorXd& m = observer_.estimate();
  const MechanismCascadeSettings& cs = cascade_.settings();
  bool windup = false;
  for (int i = 0; i < N; ++i)
    windup |= command_.saturated[i] && !(cs.method == TensionMethod::preload && i == cs.bounds.regulated);
  const bool hold = settings_.anti_windup && windup;
  copyEntries(c_before_, c_);  // restored if the tensions fail
  cascade_.prepare(m, r_);
  bool feasible = servosAtCommand() ? servoIteration(h, hold) : trapezoidalStep(h, hold);
  if (feasible) {
    const bool jump = r_right_ != r_;  // the laws from the reference's right limit
    if (jump && !cablesReach(cascade_.model(), data_, m, r_right_.x)) {
      c_ = c_before_;
      return undo(status);
    }
    feasible = lawsAt(m, r_right_, !jump);  // the outputs at t_k
  }
  if (!feasible) {
    c_ = c_before_;
    // Held: the currents; or the servos stop where their ramps have taken them at t_k
    // (bumpless, and bounded over a run of such samples).
    if (settings_.drive_mode == DriveMode::position) {
      command_.servo_angles += h * command_.servo_rates;
      command_.servo_rates.setZero();
    }
    applied_ = command_;
    applied_.infeasible = true;
  } else {
    copyEntries(rates_, out_.rates);
    if (settings_.computation_delay) delayed_ = command_;  // computed a sample ago
    emit(out_);
    if (settings_.half_sample_compensation && settings_.drive_mode == DriveMode::torque) compensate();
    applied_ = settings_.computation_delay ? delayed_ : command_;
  }
  applied_.status = status;
  t_last_ = t;
  return applied_;
}

template <class Observer>
bool BasicMechanismController<Observer>::trapezoidalStep(double h, bool hold_integrals) {
  const int N = data_.layout.cables, d = data_.layout.directions;
  if (!cascade_.filterRates(c_before_, out_)) return false;  // f(c_{k-1}) at the prepared state
  cascade_.integralSlopes(slopes_);
  for (int i = 0; i < N; ++i) {
    const CableSpec<double>& spec = cascade_.model().cables[static_cast<std::size_t>(i)];
    double s = h / 2 * (rates_[i] + out_.rates[i]);
    for (int j = 0; j < d; ++j)
      if (!hold_integrals) s += h / 2 * slopes_(i, j) * (h / 2 * (rates_[N + j] + out_.rates[N + j]));
    c_[i] = c_before_[i] + s / (1 + h / 2 * spec.kL / spec.bL);
  }
  for (int j = 0; j < d; ++j)
    c_[N + j] = c_before_[N + j] + (hold_integrals ? 0.0 : h / 2 * (rates_[N + j] + out_.rates[N + j]));
  return true;
}

template <class Observer>
bool BasicMechanismController<Observer>::servoIteration(double h, bool hold_integrals) {
  // The first iterate sees the drives at the ramps' end (the estimate); on the stand's
  // default moves the second and third agree to 1e-14 at every sample.
  for (int it = 0; it < kMaxServoIterations; ++it) {
    if (!trapezoidalStep(h, hold_integrals)) return false;
    bool converged = it > 0;
    for (Eigen::Index k = 0; converged && k < c_.size(); ++k)
      converged = std::abs(c_[k] - c_iterate_[k]) <= 1e-14 * std::max(std::abs(c_[k]), 1.0);
    c_iterate_ = c_;
    if (converged) break;
    if (!cascade_.seatServos(c_, out_)) return false;
  }
  return true;
}

template <class Observer>
bool BasicMechanismController<Observer>::lawsAt(const Eigen::VectorXd& m, const TipReference& r, bool prepared) {
  if (!prepared) cascade_.prepare(m, r);
  if (servosAtCommand() && !cascade_.seatServos(c_, out_)) return false;
  cascade_.laws(c_, out_, settings_.drive_mode);
  return out_.feasible;
}

template <class Observer>
void BasicMechanismController<Observer>::servosAt(double elapsed, Eigen::VectorXd& x) const {
  placeServos(data_.layout, applied_.servo_angles + elapsed * applied_.servo_rates, applied_.servo_rates, x);
}

template <class Observer>
double BasicMechanismController<Observer>::interval(double t, StepStatus& status) const {
  const double Ts = settings_.sample_period, h = t - t_last_;
  status.sample_repeated = !(h > 0) || !std::isfinite(h);
  if (std::abs(h - Ts) <= 1e-9 * Ts) return Ts;
  status.interval_off = std::abs(h - Ts) > settings_.interval_tolerance * Ts;
  return h;
}

template <class Observer>
const MechanismCommand& BasicMechanismController<Observer>::held(const StepStatus& status) {
  applied_.status = status;
  return applied_;
}

template <class Observer>
const MechanismCommand& BasicMechanismController<Observer>::undo(StepStatus status) {
  observer_.setEstimate(before_);
  observer_.setTipForce(force_before_);
  status.estimate_invalid = true;
  return held(status);
}

template <class Observer>
bool BasicMechanismController<Observer>::measurementUsable(const Eigen::Ref<const Eigen::VectorXd>& y) {
  const MechanismLayout& l = data_.layout;
  const int first = measured_ - l.directions;  // the deflections last
  if (y.size() != measured_ || !y.allFinite()) return false;
  probe_.setZero();
  for (int j = 0; j < l.directions; ++j) probe_[l.mode(j, 0)] = y[first + j];
  return cablesReach(cascade_.model(), data_, probe_, r_.x);
}

template <class Observer>
bool BasicMechanismController<Observer>::estimateUsable() { return stateUsable(observer_.estimate()); }

template <class Observer>
bool BasicMechanismController<Observer>::stateUsable(const Eigen::Ref<const Eigen::VectorXd>& x) {
  return x.size() == data_.layout.states() && x.allFinite() && cablesReach(cascade_.model(), data_, x, r_.x);
}

template <class Observer>
void BasicMechanismController<Observer>::emit(const MechanismCascadeOutput& out) {
  command_.infeasible = false;
  if (settings_.drive_mode == DriveMode::position) {
    const double chord = settings_.half_sample_compensation ? settings_.sample_period / 2 : 0.0;
    for (Eigen::Index i = 0; i < out.currents.size(); ++i) {
      command_.servo_angles[i] = c_[i];
      command_.servo_rates[i] = out.rates[i] + chord * out.accelerations[i];
    }
    return;
  }
  for (Eigen::Index i = 0; i < out.currents.size(); ++i) {
    const double limit = cascade_.model().drives[static_cast<std::size_t>(i)].current_limit;
    command_.saturated[i] = std::abs(out.currents[i]) > limit;
    command_.currents[i] = std::clamp(out.currents[i], -limit, limit);
  }
}

template <class Observer>
void BasicMechanismController<Observer>::compensate() {
  const MechanismLayout& l = data_.layout;
  const Mechanism<double>& model = cascade_.model();
  const int n = l.states(), nc = l.cables + l.directions;
  half_.currents = command_.currents;
  half_.stages(half_input_);
  // The joint state (estimate in the world frame, filters), as the observer predicts but
  // with no tip force, as the stand's compensation (the laws do not use the force).
  const auto rate = [&](int s, const Eigen::VectorXd& z, Eigen::VectorXd& dz) {
    if (!worldFrameRhs(model, data_, z.head(n), half_input_[s], seen_, dz.head(n))) return false;
    cascade_.prepare(seen_, half_.cart[s]);
    if (!cascade_.filterRates(z.tail(nc), half_out_)) return false;
    dz.tail(nc) = half_out_.rates;
    return true;
  };
  joint_.head(n) = observer_.estimate();
  joint_.tail(nc) = c_;
  shiftCartFrame(l, joint_.head(n), half_.cart[0].x, half_.cart[0].dx, +1);
  if (!rk4Step(rate, joint_, settings_.sample_period / 2, joint_k_, joint_end_)) return;
  seen_ = joint_end_.head(n);
  shiftCartFrame(l, seen_, half_end_.x, half_end_.dx, -1);
  if (!cablesReach(model, data_, seen_, half_end_.x)) return;
  cascade_.prepare(seen_, half_end_);
  cascade_.laws(joint_end_.tail(nc), half_out_);
  if (half_out_.feasible) emit(half_out_);
}

}  // namespace cablestiff
