#pragma once
/// @file analysis/compliance.hpp
/// The four variants whose responses the paper compares (Figs. 9 and 11): the beam alone,
/// the beam with pre-stressed cables and the drives locked, and the beam with the cables
/// under control in position or torque mode, linearised at their rest: the response
/// x_nd -> x_n, the dynamic compliance x_n / f_tip at the TCP, and the stiffness figures a
/// machine-tool engineer reads from it (static stiffness, the minimum dynamic stiffness
/// and where it occurs). Needs only Eigen; analysis/variants.hpp excites the variants by
/// simulation.

#include <cmath>
#include <stdexcept>

#include "cablestiff/analysis/linear.hpp"

namespace cablestiff {

enum class Variant {
  beam_alone,     ///< no cables; the cart follows x_nd
  prestressed,    ///< cables pre-stressed to F2d, drives locked at their rest angles; the cart follows x_nd
  position_mode,  ///< cables under control, drives in position mode
  torque_mode,    ///< cables under control, drives in torque mode
};

inline const char* variantName(Variant v) {
  switch (v) {
    case Variant::beam_alone: return "beam_alone";
    case Variant::prestressed: return "prestressed";
    case Variant::position_mode: return "position";
    case Variant::torque_mode: return "torque";
  }
  return "?";
}

inline bool isControlled(Variant v) { return v == Variant::position_mode || v == Variant::torque_mode; }

/// The settings' mode for a controlled variant (LoopSettings or ClosedLoopOptions).
template <class Settings>
Settings variantOptions(Variant v, Settings o) {
  if (isControlled(v)) o.mode = v == Variant::torque_mode ? DriveMode::torque : DriveMode::position;
  return o;
}

/// Linearised response x_nd -> x_n of a variant at its rest; controlled variants: the
/// continuous loop (of the variant's mode, with the options' controller) at its equilibrium.
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
LinearModel linearModel(Variant v, const Parameters<double>& plant, const LoopSettings& o = {}) {
  switch (v) {
    case Variant::beam_alone: return beamAloneModel(plant);
    case Variant::prestressed: return lockedCablesModel(plant, o.controller.F2d);
    default: {
      const LoopSettings vo = variantOptions(v, o);
      return closedLoopModel<ObserverOf>(plant, vo, loopEquilibrium<ObserverOf>(plant, vo));
    }
  }
}

/// Linearised dynamic compliance x_n / f_tip [m/N] of a variant at its rest, the
/// reference at rest; controlled variants: the continuous loop at its equilibrium.
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
LinearModel complianceModel(Variant v, const Parameters<double>& plant, const LoopSettings& o = {}) {
  switch (v) {
    case Variant::beam_alone: return beamAloneComplianceModel(plant);
    case Variant::prestressed: return lockedCablesComplianceModel(plant, o.controller.F2d);
    default: {
      const LoopSettings vo = variantOptions(v, o);
      return closedLoopComplianceModel<ObserverOf>(plant, vo, loopEquilibrium<ObserverOf>(plant, vo));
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

}  // namespace cablestiff
