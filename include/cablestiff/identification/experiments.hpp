#pragma once
/// @file identification/experiments.hpp
/// Identification experiments simulated with the library's own plant (cart fixed, 1 kHz
/// sampling), with optional seeded sensor noise: records in the form a user's logger
/// provides them. Needs the cablestiff::cvode target.

#include <cmath>
#include <random>
#include <vector>

#include "cablestiff/sim/cvode.hpp"
#include "cablestiff/systems.hpp"

namespace cablestiff {

/// A free-vibration record: tip position and acceleration.
struct FreeVibrationRecord {
  std::vector<double> t;    ///< [s]
  std::vector<double> x_n;  ///< tip position [m]
  std::vector<double> a_n;  ///< tip acceleration [m/s^2] (an accelerometer, paper Fig. 5)
};

/// The beam released from x_n = x0 [m] at rest, cart fixed (paper 2.1.1, spec scenario
/// "Free vibration"), sampled every dt for `duration` seconds. `noise` adds seeded
/// Gaussian noise of that standard deviation [m] to x_n and of (2 pi f)^2 times it to a_n.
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
  const long n = std::lround(duration / dt);
  for (long i = 0; i <= n; ++i) r.t.push_back(i * dt);
  CvodeOptions o;
  o.method = CvodeMethod::adams;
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

}  // namespace cablestiff
