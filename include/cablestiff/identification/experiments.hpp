#pragma once
/// @file identification/experiments.hpp
/// Identification experiments simulated with the library's own plant (cart fixed, 1 kHz
/// sampling), with optional seeded sensor noise: records in the form a user's logger
/// provides them. Needs the cablestiff::sundials target.

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cablestiff/excitation.hpp"
#include "cablestiff/identification/records.hpp"
#include "cablestiff/sensors.hpp"
#include "cablestiff/sim/integrator.hpp"
#include "cablestiff/systems.hpp"

namespace cablestiff {

/// The beam released from x_n = x0 [m] at rest, cart fixed (paper 2.1.1, scenario
/// "Free vibration" of docs/model.md), sampled every dt for `duration` seconds. `noise`
/// adds seeded Gaussian noise of that standard deviation [m] to x_n and of (2 pi f)^2
/// times it to a_n.
/// @throws std::invalid_argument for a bad duration, step or noise level.
inline FreeVibrationRecord beamRelease(const Parameters<double>& p, double x0 = 1e-3, double duration = 10.0,
                                       double dt = 1e-3, double noise = 0.0, unsigned seed = 1) {
  validate(p);
  if (!std::isfinite(duration) || !(duration > 0) || !std::isfinite(dt) || !(dt > 0) || !(dt < duration))
    throw std::invalid_argument("cablestiff: beam release needs 0 < dt < duration, got dt = " + std::to_string(dt) +
                                " s, duration = " + std::to_string(duration) + " s");
  if (!std::isfinite(noise) || noise < 0)
    throw std::invalid_argument("cablestiff: noise level must be >= 0, got " + std::to_string(noise));
  FreeVibrationRecord r;
  r.t = sampleTimes(duration, dt);
  IntegratorOptions o;
  o.method = IntegratorMethod::adams;
  o.rtol = 1e-11;
  o.atol = 1e-15;
  const auto out = integrate(BeamAloneSystem<>{p, {}}, 0.0, Eigen::Vector2d(x0, 0.0), r.t, {}, o);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const double w2 = p.k / p.m;
  for (const auto& x : out.x) {
    r.x_n.push_back(x[0] + noise * g(rng));
    r.a_n.push_back(-(p.k * x[0] + p.b * x[1]) / p.m + w2 * noise * g(rng));
  }
  return r;
}

/// The paper's sweep-cosine experiment: drive `drive` gets its holding current plus a
/// log sweep of `amplitude` from f0 to f1 over `duration` (0.5 s fades), the other drive
/// its constant holding current, cart fixed, from the pre-loaded rest at F2d.
struct CurrentSweep {
  int drive = 1;            ///< 1 or 2
  double amplitude = 0.5;   ///< [A]
  double f0 = 0.5;          ///< [Hz]
  double f1 = 30.0;         ///< [Hz]
  double duration = 30.0;   ///< [s]
  double F2d = 30.0;        ///< pre-load [N]
};

/// What a stand does that the identifier's model (eqs. 9, 10) leaves out, for studying
/// the identifier under model mismatch (docs/identification.md, "Under model mismatch").
/// All zero: the records come from exactly the model the identifier assumes.
struct SweepMismatch {
  /// Coulomb friction torque of drive 1 and 2 [N m], smoothed as tau_C tanh(phi' / v_C).
  double coulomb1 = 0.0, coulomb2 = 0.0;
  double coulomb_velocity = 0.01;  ///< v_C [rad/s]
  double current_noise = 0.0;      ///< the current sensors' white noise, standard deviation [A]
  double current_offset1 = 0.0, current_offset2 = 0.0;  ///< the current sensors' offsets [A]
  /// The cart moves x = A (1 - cos(2 pi f t)) / 2 (at rest at t = 0): amplitude A [m] and
  /// frequency f [Hz]; its position is recorded exactly.
  double cart_amplitude = 0.0, cart_frequency = 0.7;
  unsigned seed = 1;  ///< the current sensors' noise stream
};

namespace detail {

/// @throws std::invalid_argument naming a mismatch setting that is not finite, or not >= 0
///   where it must be (friction, noise, cart amplitude), or a v_C or cart frequency <= 0.
inline void validate(const SweepMismatch& m) {
  const auto require = [](const char* name, double v, bool positive) {
    if (std::isfinite(v) && (positive ? v > 0 : v >= 0)) return;
    std::ostringstream os;
    os << "cablestiff: sweep mismatch " << name << " must be " << (positive ? "> 0" : ">= 0")
       << " and finite, got " << v;
    throw std::invalid_argument(os.str());
  };
  require("coulomb1 [N m]", m.coulomb1, false);
  require("coulomb2 [N m]", m.coulomb2, false);
  require("coulomb_velocity [rad/s]", m.coulomb_velocity, true);
  require("current_noise [A]", m.current_noise, false);
  require("cart_amplitude [m]", m.cart_amplitude, false);
  require("cart_frequency [Hz]", m.cart_frequency, true);
  if (!std::isfinite(m.current_offset1) || !std::isfinite(m.current_offset2)) {
    std::ostringstream os;
    os << "cablestiff: sweep mismatch current offsets must be finite, got " << m.current_offset1 << " A and "
       << m.current_offset2 << " A";
    throw std::invalid_argument(os.str());
  }
}

/// The torque-mode plant (eq. 1) with Coulomb friction on the drives: each drive's
/// acceleration loses tau_C tanh(phi' / v_C) / I. Not differentiated automatically
/// (DifferenceQuotientJacobian): only the records' generation integrates it.
template <class Plant>
struct WithDriveFriction : Plant {
  using State = Eigen::Matrix<double, Plant::size, 1>;
  double coulomb1, coulomb2, velocity;
  void rhs(double t, const State& x, State& dxdt) const {
    Plant::rhs(t, x, dxdt);
    dxdt[idx::dphi1] -= coulomb1 * std::tanh(x[idx::dphi1] / velocity) / this->params.I1;
    dxdt[idx::dphi2] -= coulomb2 * std::tanh(x[idx::dphi2] / velocity) / this->params.I2;
  }
};

}  // namespace detail

/// Simulates a current sweep on the torque-mode plant and samples it every dt; with a
/// mismatch, on that plant (friction, the cart moving) and read by those current sensors.
/// @throws std::invalid_argument for a drive other than 1 or 2, bad sweep settings or a
///   bad mismatch setting (named).
inline DriveSweepRecord currentSweep(const Parameters<double>& p, const CurrentSweep& s = {},
                                     const SensorModel& sensors = {}, double dt = 1e-3,
                                     const SweepMismatch& mismatch = {}) {
  validate(p);
  detail::validate(mismatch);
  if (s.drive != 1 && s.drive != 2)
    throw std::invalid_argument("cablestiff: current sweep drive must be 1 or 2, got " + std::to_string(s.drive));
  LogChirp shape;
  shape.amplitude = s.amplitude, shape.f0 = s.f0, shape.f1 = s.f1, shape.sweep = s.duration, shape.rest = 0;
  shape.validate();
  const auto rest = preloadedRest(p, s.F2d);
  const DriveCurrents<double> hold = rest.holding;
  const auto currents = [shape, hold, drive = s.drive](double t) {
    const double di = shape.evaluate(t).x;
    return DriveCurrents<double>{hold.i1 + (drive == 1 ? di : 0.0), hold.i2 + (drive == 2 ? di : 0.0)};
  };
  const double w = 2 * detail::kPi * mismatch.cart_frequency, A = mismatch.cart_amplitude;
  const auto cart = [A, w](double t) { return CartInput<double>{A * (1 - std::cos(w * t)) / 2, A * w * std::sin(w * t) / 2, 0.0}; };
  DriveSweepRecord r;
  r.t = sampleTimes(s.duration, dt);
  IntegratorOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-13;
  using Plant = TorqueModeSystem<FixedCart, decltype(currents)>;
  using MovingPlant = TorqueModeSystem<decltype(cart), decltype(currents)>;
  const bool exact = mismatch.coulomb1 == 0 && mismatch.coulomb2 == 0 && A == 0;
  const auto out = exact ? integrate(Plant{p, FixedCart{}, currents}, 0.0, rest.state, r.t, shape.breakpoints(), o)
                         : integrate(detail::WithDriveFriction<MovingPlant>{{p, cart, currents}, mismatch.coulomb1,
                                                                            mismatch.coulomb2, mismatch.coulomb_velocity},
                                     0.0, rest.state, r.t, shape.breakpoints(), o);
  Sensors read(sensors);
  std::mt19937 rng(mismatch.seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const auto current = [&](double i, double offset) {
    return mismatch.current_noise > 0 ? i + offset + mismatch.current_noise * g(rng) : i + offset;
  };
  for (std::size_t j = 0; j < r.t.size(); ++j) {
    const auto& x = out.x[j];
    const DriveCurrents<double> i = currents(r.t[j]);
    r.x.push_back(cart(r.t[j]).x);
    r.x_n.push_back(read.position(x[idx::xn]));
    r.phi1.push_back(read.angle(1, x[idx::phi1]));
    r.phi2.push_back(read.angle(2, x[idx::phi2]));
    r.i1.push_back(current(i.i1, mismatch.current_offset1));
    r.i2.push_back(current(i.i2, mismatch.current_offset2));
  }
  return r;
}

}  // namespace cablestiff
