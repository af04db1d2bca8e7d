#pragma once
/// @file analysis/variants.hpp
/// The four variants of analysis/compliance.hpp excited by simulation: any desired TCP
/// motion (docs/frequency-response.md) and any tip force, recorded with what the stand
/// had to deliver.

#include <cmath>
#include <utility>
#include <vector>

#include "cablestiff/analysis/compliance.hpp"
#include "cablestiff/sim/closed_loop.hpp"

namespace cablestiff {

/// The record of an excitation: the TCP's desired and actual position and what the stand
/// had to deliver (SI units). Currents are NaN where the variant has none (no cables,
/// locked drives, ideal position servos).
struct ExcitationRecord {
  std::vector<double> t, x_nd, x_n, F1, F2, i1, i2;
  std::vector<double> f_tip;  ///< the external force on the tip (o.tip_force) [N]
};

namespace detail {
/// Integrates an uncontrolled variant (beam alone, or pre-stressed with the drives locked)
/// under the excitation `u` and records it (see excite).
template <Variant V>
ExcitationRecord exciteUncontrolled(const Parameters<double>& plant, const TrajectoryRef& u,
                                    const ClosedLoopOptions& o) {
  static_assert(V == Variant::beam_alone || V == Variant::prestressed,
                "uncontrolled variants only");
  ExcitationRecord rec;
  const std::vector<double> times = sampleTimes(o.duration < 0 ? u.duration() : o.duration, o.record_period);
  const std::vector<double> breaks = inputBreakpoints(u, o);
  const CartFollowing<TrajectoryRef> cart{&u, &o.tip_force};
  const auto fill = [&](const auto& series, double phi1, double phi2, bool cables) {
    const double nan = std::nan("");
    for (std::size_t j = 0; j < series.t.size(); ++j) {
      const double t = series.t[j];
      rec.t.push_back(t);
      rec.x_nd.push_back(u.evaluate(t).x);
      rec.x_n.push_back(series.x[j][0]);
      rec.f_tip.push_back(cart(t).f_tip);
      if (cables) {
        PlantState<double> s;
        s << phi1, phi2, series.x[j][0], 0.0, 0.0, series.x[j][1];
        const PlantForces<double> f = plantForces(plant, s, cart(t));
        rec.F1.push_back(f.left.force);
        rec.F2.push_back(f.right.force);
      } else {
        rec.F1.push_back(nan);
        rec.F2.push_back(nan);
      }
      rec.i1.push_back(nan);
      rec.i2.push_back(nan);
    }
  };
  if constexpr (V == Variant::beam_alone) {
    const BeamAloneSystem<CartFollowing<TrajectoryRef>> sys{plant, cart};
    fill(integrate(sys, 0.0, Eigen::Vector2d::Zero(), times, breaks, o.integrator, o.progress), 0.0,
         0.0, false);
  } else {
    const auto rest = preloadedRest(plant, o.controller.F2d);
    const double phi1 = rest.state[idx::phi1], phi2 = rest.state[idx::phi2];
    const LockedCablesSystem<CartFollowing<TrajectoryRef>> sys{plant, phi1, phi2, cart};
    fill(integrate(sys, 0.0, Eigen::Vector2d::Zero(), times, breaks, o.integrator, o.progress),
         phi1, phi2, true);
  }
  return rec;
}
}  // namespace detail

/// Excites variant v with the desired TCP motion `u` (any trajectory or excitation) and
/// the tip force o.tip_force, and records at o.record_period over o.duration (< 0:
/// u.duration()). Controlled variants run simulate() with the options (o.continuous
/// picks the loop, the variant the mode); the others integrate the plant with
/// o.integrator and o.progress.
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
ExcitationRecord excite(Variant v, const Parameters<double>& plant, const TrajectoryRef& u,
                               const ClosedLoopOptions& o = {}) {
  if (isControlled(v)) {
    ClosedLoopResult r = simulate<ObserverOf>(plant, u, variantOptions(v, o));
    ExcitationRecord rec;
    rec.t = std::move(r.t), rec.x_nd = std::move(r.x_nd), rec.x_n = std::move(r.x_n);
    rec.F1 = std::move(r.F1), rec.F2 = std::move(r.F2), rec.i1 = std::move(r.i1),
    rec.i2 = std::move(r.i2);
    rec.f_tip = std::move(r.f_tip);
    return rec;
  }
  validate(plant);
  if (v == Variant::beam_alone) return detail::exciteUncontrolled<Variant::beam_alone>(plant, u, o);
  return detail::exciteUncontrolled<Variant::prestressed>(plant, u, o);
}

/// The uncontrolled variants' excitation (compiled.hpp).
#define CABLESTIFF_VARIANT_INSTANCES(EXTERN)                                         \
  EXTERN template ExcitationRecord detail::exciteUncontrolled<Variant::beam_alone>(  \
      const Parameters<double>&, const TrajectoryRef&, const ClosedLoopOptions&);    \
  EXTERN template ExcitationRecord detail::exciteUncontrolled<Variant::prestressed>( \
      const Parameters<double>&, const TrajectoryRef&, const ClosedLoopOptions&);
#ifdef CABLESTIFF_COMPILED
CABLESTIFF_VARIANT_INSTANCES(extern)
#endif

}  // namespace cablestiff
