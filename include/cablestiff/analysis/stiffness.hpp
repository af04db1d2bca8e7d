#pragma once
/// @file analysis/stiffness.hpp
/// Dynamic compliance and stiffness at the TCP by simulation: the response of x_n to an
/// external tip force excitation and how far the TCP strays under it. The linearised
/// compliance and the stiffness figures are in analysis/compliance.hpp.

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "cablestiff/analysis/compliance.hpp"
#include "cablestiff/analysis/variants.hpp"
#include "cablestiff/disturbance.hpp"

namespace cablestiff {

/// Excites variant v at rest with the tip force `force` for `duration` seconds and
/// records at o.record_period: excite() with the reference at rest (o.tip_force and
/// o.duration replaced).
/// @return excite()'s series (the tip force in f_tip [N], the TCP's response in x_n [m])
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
Series exciteByForce(Variant v, const Parameters<double>& plant, const TipForce& force, double duration,
                     const ClosedLoopOptions& o = {}) {
  ClosedLoopOptions fo = o;
  fo.tip_force = force;
  fo.duration = duration;
  return excite<ObserverOf>(v, plant, restingReference(), fo);
}

/// How far the TCP strays under a force (the reference at rest), over a record.
struct DisturbanceResponse {
  double rms_deviation = 0;   ///< RMS of x_n [m]
  double peak_deviation = 0;  ///< largest |x_n| [m]
  double rms_force = 0;       ///< RMS of the force [N]
};

/// RMS and peak TCP deviation of a force response (a series with t, x_n and f_tip, as
/// exciteByForce records), over the samples from t_from [s] on (to leave out a start-up
/// transient).
/// @throws std::invalid_argument if no sample is left or a column is missing.
inline DisturbanceResponse disturbanceResponse(const Series& r, double t_from = 0.0) {
  const std::vector<double>&t = r["t"], &x_n = r["x_n"], &f_tip = r["f_tip"];
  DisturbanceResponse d;
  std::size_t n = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < t_from) continue;
    d.rms_deviation += x_n[i] * x_n[i];
    d.rms_force += f_tip[i] * f_tip[i];
    d.peak_deviation = std::max(d.peak_deviation, std::abs(x_n[i]));
    ++n;
  }
  if (n == 0) throw std::invalid_argument("cablestiff: disturbance response: no sample after t_from");
  d.rms_deviation = std::sqrt(d.rms_deviation / static_cast<double>(n));
  d.rms_force = std::sqrt(d.rms_force / static_cast<double>(n));
  return d;
}

}  // namespace cablestiff
