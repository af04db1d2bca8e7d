#pragma once
/// @file analysis/stiffness.hpp
/// Dynamic compliance and stiffness at the TCP by simulation: the response of x_n to an
/// external tip force excitation and how far the TCP strays under it. The linearised
/// compliance and the stiffness figures are in analysis/compliance.hpp.

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "cablestiff/analysis/compliance.hpp"
#include "cablestiff/analysis/variants.hpp"
#include "cablestiff/disturbance.hpp"

namespace cablestiff {

/// The record of a force excitation: the tip force and the TCP's response, with the
/// reference at rest (SI units).
struct ForceResponseRecord {
  std::vector<double> t, f_tip, x_n;
};

/// Excites variant v at rest with the tip force `force` for `duration` seconds and
/// records at o.record_period: excite() with the reference at rest (o.tip_force and
/// o.duration replaced).
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
ForceResponseRecord exciteByForce(Variant v, const Parameters<double>& plant, const TipForce& force,
                                         double duration, const ClosedLoopOptions& o = {}) {
  ClosedLoopOptions fo = o;
  fo.tip_force = force;
  fo.duration = duration;
  ExcitationRecord r = excite<ObserverOf>(v, plant, restingReference(), fo);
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
