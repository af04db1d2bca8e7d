#pragma once
/// @file identification/experiments-inl.hpp
/// The definitions of identification/experiments.hpp: included by that header for
/// header-only use, compiled once into cablestiff::compiled otherwise (compiled.hpp).

#include <array>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cablestiff/excitation.hpp"
#include "cablestiff/identification/experiments.hpp"
#include "cablestiff/mechanism/presets.hpp"
#include "cablestiff/mechanism/system.hpp"
#include "cablestiff/sensors.hpp"
#include "cablestiff/sim/integrator.hpp"
#include "cablestiff/systems.hpp"

namespace cablestiff {

CABLESTIFF_INLINE FreeVibrationRecord beamRelease(const Parameters<double>& p, double x0,
                                                  double duration, double dt, double noise,
                                                  unsigned seed) {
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
  if (m.beam_modes < 0 || m.beam_modes > 3)
    throw std::invalid_argument("cablestiff: sweep mismatch beam_modes must be 0 (the lumped beam) or 1 to 3 "
                                "cantilever modes, got " +
                                std::to_string(m.beam_modes));
  if (m.beam_modes > 0) {
    try {
      cantileverModes(m.beam, m.beam_modes);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("cablestiff: sweep mismatch beam: " + withoutPrefix(e));
    }
  }
}

/// The torque-mode plant (eq. 1) with Coulomb friction on the drives: each drive's
/// acceleration loses tau_C tanh(phi' / v_C) / I (tau_C [N m], v_C [rad/s], I [kg m^2]).
/// Its rhs takes double only, so an integrator's Jacobian of it is by difference
/// quotients (as DifferenceQuotientJacobian's).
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

/// Samples of a sweep: the tip x_n [m] and the drive angles phi1, phi2 [rad].
using SweepSamples = std::vector<std::array<double, 3>>;

/// The sweep on the stand of `p` with the first M modes of `m.beam` (paperStandModal) in
/// the cart's frame, its drives with m's Coulomb friction (M2), from the pre-loaded rest
/// (undeflected, so every q_n = 0 there).
template <int M, class Currents>
SweepSamples modalSweep(const Parameters<double>& p, const SweepMismatch& m, const Currents& currents,
                        const PreloadedRest<double>& rest, const std::vector<double>& t,
                        const std::vector<double>& breaks, const IntegratorOptions& o) {
  Mechanism<double> model = paperStandModal(M, m.beam, p);
  model.drives[0].coulomb = m.coulomb1, model.drives[1].coulomb = m.coulomb2;
  model.drives[0].coulomb_velocity = model.drives[1].coulomb_velocity = m.coulomb_velocity;
  const MechanismLayout l(model);
  const auto inputs = [currents, m](double time, MechanismInput<double>& u) {
    const DriveCurrents<double> i = currents(time);
    const std::array<double, 3> c = m.cart(time);
    u.currents[0] = i.i1, u.currents[1] = i.i2;
    u.cart[0] = c[0], u.cart_rate[0] = c[1], u.cart_acceleration[0] = c[2];
  };
  using Stand = MechanismSystem<2 * (2 + M), decltype(inputs)>;
  using System = DifferenceQuotientJacobian<Stand>;
  typename System::State x0 = System::State::Zero();
  x0[l.drive(0)] = rest.state[idx::phi1], x0[l.drive(1)] = rest.state[idx::phi2];
  const auto out = integrate(System{Stand(model, inputs)}, 0.0, x0, t, breaks, o);
  SweepSamples samples;
  for (std::size_t j = 0; j < t.size(); ++j) {
    const auto& x = out.x[j];
    samples.push_back({m.cart(t[j])[0] + tipDeflection(l, x, 0), x[l.drive(0)], x[l.drive(1)]});
  }
  return samples;
}

}  // namespace detail

CABLESTIFF_INLINE DriveSweepRecord currentSweep(const Parameters<double>& p, const CurrentSweep& s,
                                                const SensorModel& sensors, double dt,
                                                const SweepMismatch& mismatch) {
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
  const auto cart = [mismatch](double t) {
    const std::array<double, 3> c = mismatch.cart(t);
    return CartInput<double>{c[0], c[1], 0.0};
  };
  DriveSweepRecord r;
  r.t = sampleTimes(s.duration, dt);
  IntegratorOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-13;
  const std::vector<double> breaks = shape.breakpoints();
  detail::SweepSamples samples;
  if (mismatch.beam_modes > 0) {
    const auto modal = mismatch.beam_modes == 1   ? &detail::modalSweep<1, decltype(currents)>
                       : mismatch.beam_modes == 2 ? &detail::modalSweep<2, decltype(currents)>
                                                  : &detail::modalSweep<3, decltype(currents)>;
    samples = modal(p, mismatch, currents, rest, r.t, breaks, o);
  } else {
    using Plant = TorqueModeSystem<FixedCart, decltype(currents)>;
    using MovingPlant = TorqueModeSystem<decltype(cart), decltype(currents)>;
    const bool exact = mismatch.coulomb1 == 0 && mismatch.coulomb2 == 0 && mismatch.cart_amplitude == 0;
    const auto out = exact ? integrate(Plant{p, FixedCart{}, currents}, 0.0, rest.state, r.t, breaks, o)
                           : integrate(detail::WithDriveFriction<MovingPlant>{{p, cart, currents}, mismatch.coulomb1,
                                                                              mismatch.coulomb2, mismatch.coulomb_velocity},
                                       0.0, rest.state, r.t, breaks, o);
    for (const auto& x : out.x) samples.push_back({x[idx::xn], x[idx::phi1], x[idx::phi2]});
  }
  Sensors read(sensors);
  std::mt19937 rng(mismatch.seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const auto current = [&](double i, double offset) {
    return mismatch.current_noise > 0 ? i + offset + mismatch.current_noise * g(rng) : i + offset;
  };
  for (std::size_t j = 0; j < r.t.size(); ++j) {
    const auto& [x_n, phi1, phi2] = samples[j];
    const DriveCurrents<double> i = currents(r.t[j]);
    r.x.push_back(mismatch.cart(r.t[j])[0]);
    r.x_n.push_back(read.position(x_n));
    r.phi1.push_back(read.angle(1, phi1));
    r.phi2.push_back(read.angle(2, phi2));
    r.i1.push_back(current(i.i1, mismatch.current_offset1));
    r.i2.push_back(current(i.i2, mismatch.current_offset2));
  }
  return r;
}

}  // namespace cablestiff
