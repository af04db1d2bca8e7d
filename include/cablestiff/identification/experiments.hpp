#pragma once
/// @file identification/experiments.hpp
/// Identification experiments simulated with the library's own plant (cart fixed, 1 kHz
/// sampling), with optional seeded sensor noise and, for the sweeps, a stand that departs
/// from the model (SweepMismatch): records in the form a user's logger provides them.
/// Needs the cablestiff::sundials target. The definitions are in
/// identification/experiments-inl.hpp (compiled.hpp).

#include <array>
#include <cmath>

#include "cablestiff/compiled.hpp"
#include "cablestiff/excitation.hpp"
#include "cablestiff/identification/records.hpp"
#include "cablestiff/parameters.hpp"
#include "cablestiff/sensors.hpp"

namespace cablestiff {

/// The beam released from x_n = x0 [m] at rest, cart fixed (paper 2.1.1, scenario
/// "Free vibration" of docs/model.md), sampled every dt for `duration` seconds. `noise`
/// adds seeded Gaussian noise of that standard deviation [m] to x_n and of (2 pi f)^2
/// times it to a_n.
/// @throws std::invalid_argument for a bad duration, step or noise level.
CABLESTIFF_INLINE FreeVibrationRecord beamRelease(const Parameters<double>& p, double x0 = 1e-3,
                                                  double duration = 10.0, double dt = 1e-3,
                                                  double noise = 0.0, unsigned seed = 1);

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
  /// The beam: 0 keeps the lumped beam of eq. 1 (p.m, p.k, p.b); 1 to 3 put the first
  /// beam_modes modes of the uniform cantilever `beam` in its place (docs/mechanisms.md,
  /// "The M-mode cantilever"), with the tip at x + sum_n q_n.
  int beam_modes = 0;
  CantileverData beam{};

  /// The cart's position [m], rate [m/s] and acceleration [m/s^2] at time t [s].
  std::array<double, 3> cart(double t) const {
    const double w = 2 * detail::kPi * cart_frequency, A = cart_amplitude;
    return {A * (1 - std::cos(w * t)) / 2, A * w * std::sin(w * t) / 2, A * w * w * std::cos(w * t) / 2};
  }
};

/// Simulates a current sweep on the torque-mode plant and samples it every dt; with a
/// mismatch, on that plant (friction, the cart moving, a beam of several modes: then on
/// the stand's mechanism, paperStandModal) and read by those current sensors.
/// @throws std::invalid_argument for a drive other than 1 or 2, bad sweep settings or a
///   bad mismatch setting (named, the cantilever's data included).
CABLESTIFF_INLINE DriveSweepRecord currentSweep(const Parameters<double>& p, const CurrentSweep& s = {},
                                                const SensorModel& sensors = {}, double dt = 1e-3,
                                                const SweepMismatch& mismatch = {});

}  // namespace cablestiff

#ifndef CABLESTIFF_COMPILED
#include "cablestiff/identification/experiments-inl.hpp"
#endif
