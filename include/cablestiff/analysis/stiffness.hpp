#pragma once
/// @file analysis/stiffness.hpp
/// Dynamic compliance and stiffness at the TCP: the response of x_n to an external tip
/// force, linearised at each variant's rest and by simulation with a force excitation,
/// and the figures a machine-tool engineer reads from it (static stiffness, the minimum
/// dynamic stiffness and where it occurs).

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "cablestiff/analysis/variants.hpp"
#include "cablestiff/disturbance.hpp"

namespace cablestiff {

/// Linearised dynamic compliance x_n / f_tip [m/N] of a variant at its rest, the
/// reference at rest; controlled variants: the continuous loop at its equilibrium.
inline LinearModel complianceModel(Variant v, const Parameters<double>& plant, const ClosedLoopOptions& o = {}) {
  switch (v) {
    case Variant::beam_alone: return beamAloneComplianceModel(plant);
    case Variant::prestressed: return lockedCablesComplianceModel(plant, o.controller.F2d);
    default: {
      const ClosedLoopOptions vo = variantOptions(v, o);
      return closedLoopComplianceModel(plant, vo, loopEquilibrium(plant, vo));
    }
  }
}

/// What a compliance curve says about the TCP.
struct StiffnessFigures {
  double static_stiffness = 0;         ///< |f_tip / x_n| at 0 Hz [N/m] (infinite with integral action on the true tip)
  double quasi_static_hz = 0.01;       ///< where the quasi-static stiffness is read [Hz]
  double quasi_static_stiffness = 0;   ///< |f_tip / x_n| there [N/m]
  double min_dynamic_stiffness = 0;    ///< the smallest |f_tip / x_n| on the grid [N/m]
  double min_at_hz = 0;                ///< where it occurs [Hz]
};

/// The quasi-static and minimum dynamic stiffness of a compliance response on a
/// frequency grid (its first point is the quasi-static one); static_stiffness is left 0
/// (unknown from a measured response).
/// @throws std::invalid_argument for an empty response.
inline StiffnessFigures stiffnessFigures(const FrequencyResponse& compliance) {
  if (compliance.f.empty()) throw std::invalid_argument("cablestiff: stiffness of an empty compliance response");
  StiffnessFigures s;
  s.quasi_static_hz = compliance.f.front();
  s.quasi_static_stiffness = 1 / std::abs(compliance.H.front());
  s.min_dynamic_stiffness = s.quasi_static_stiffness;
  s.min_at_hz = s.quasi_static_hz;
  for (std::size_t i = 0; i < compliance.f.size(); ++i) {
    const double k = 1 / std::abs(compliance.H[i]);
    if (k < s.min_dynamic_stiffness) s.min_dynamic_stiffness = k, s.min_at_hz = compliance.f[i];
  }
  return s;
}

/// The figures of a linearised compliance: the exact static stiffness 1/|H(0)|, and the
/// others on a logarithmic grid from 0.01 Hz (the quasi-static point) to f_max [Hz].
inline StiffnessFigures stiffnessFigures(const LinearModel& compliance, double f_max = 200.0, int n = 4000) {
  StiffnessFigures s = stiffnessFigures(compliance.on(logGrid(0.01, f_max, n)));
  s.static_stiffness = 1 / std::abs(compliance.dcGain());
  return s;
}

/// The record of a force excitation: the tip force and the TCP's response, with the
/// reference at rest (SI units).
struct ForceResponseRecord {
  std::vector<double> t, f_tip, x_n;
};

/// Excites variant v at rest with the tip force `force` for `duration` seconds and
/// records at o.record_period: excite() with the reference at rest (o.tip_force and
/// o.duration replaced).
inline ForceResponseRecord exciteByForce(Variant v, const Parameters<double>& plant, const TipForce& force,
                                         double duration, const ClosedLoopOptions& o = {}) {
  ClosedLoopOptions fo = o;
  fo.tip_force = force;
  fo.duration = duration;
  ExcitationRecord r = excite(v, plant, restingReference(), fo);
  return {std::move(r.t), std::move(r.f_tip), std::move(r.x_n)};
}

/// How far the TCP strays under a force (the reference at rest), over a record.
struct DisturbanceResponse {
  double rms_deviation = 0;   ///< RMS of x_n [m]
  double peak_deviation = 0;  ///< largest |x_n| [m]
  double rms_force = 0;       ///< RMS of the force [N]
};

/// RMS and peak TCP deviation of a force response, over the samples from t_from [s] on
/// (to leave out a start-up transient).
/// @throws std::invalid_argument if no sample is left.
inline DisturbanceResponse disturbanceResponse(const ForceResponseRecord& r, double t_from = 0.0) {
  DisturbanceResponse d;
  std::size_t n = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    if (r.t[i] < t_from) continue;
    d.rms_deviation += r.x_n[i] * r.x_n[i];
    d.rms_force += r.f_tip[i] * r.f_tip[i];
    d.peak_deviation = std::max(d.peak_deviation, std::abs(r.x_n[i]));
    ++n;
  }
  if (n == 0) throw std::invalid_argument("cablestiff: disturbance response: no sample after t_from");
  d.rms_deviation = std::sqrt(d.rms_deviation / static_cast<double>(n));
  d.rms_force = std::sqrt(d.rms_force / static_cast<double>(n));
  return d;
}

}  // namespace cablestiff
