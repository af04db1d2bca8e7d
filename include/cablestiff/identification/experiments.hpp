#pragma once
/// @file identification/experiments.hpp
/// Identification experiments simulated with the library's own plant (cart fixed, 1 kHz
/// sampling), with optional seeded sensor noise: records in the form a user's logger
/// provides them. Needs the cablestiff::sundials target.

#include <cmath>
#include <random>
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

/// Simulates a current sweep on the torque-mode plant and samples it every dt.
/// @throws std::invalid_argument for a drive other than 1 or 2 or bad sweep settings.
inline DriveSweepRecord currentSweep(const Parameters<double>& p, const CurrentSweep& s = {},
                                     const SensorModel& sensors = {}, double dt = 1e-3) {
  validate(p);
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
  DriveSweepRecord r;
  r.t = sampleTimes(s.duration, dt);
  IntegratorOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-13;
  const TorqueModeSystem<FixedCart, decltype(currents)> sys{p, FixedCart{}, currents};
  const auto out = integrate(sys, 0.0, rest.state, r.t, shape.breakpoints(), o);
  Sensors read(sensors);
  for (std::size_t j = 0; j < r.t.size(); ++j) {
    const auto& x = out.x[j];
    const DriveCurrents<double> i = currents(r.t[j]);
    r.x.push_back(0.0);
    r.x_n.push_back(read.position(x[idx::xn]));
    r.phi1.push_back(read.angle(1, x[idx::phi1]));
    r.phi2.push_back(read.angle(2, x[idx::phi2]));
    r.i1.push_back(i.i1);
    r.i2.push_back(i.i2);
  }
  return r;
}

}  // namespace cablestiff
