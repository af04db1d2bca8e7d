#pragma once
/// @file analysis/variants.hpp
/// The four variants of analysis/compliance.hpp excited by simulation: any desired TCP
/// motion (docs/frequency-response.md) and any tip force, recorded with what the stand
/// had to deliver.

#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "cablestiff/analysis/compliance.hpp"
#include "cablestiff/sim/closed_loop.hpp"

namespace cablestiff {

namespace detail {
/// The columns of an excitation's record while it is taken (see excite).
struct ExcitationColumns {
  std::vector<double> t, x_nd, x_n, F1, F2, i1, i2, f_tip;
  void reserve(std::size_t n) {
    for (auto* v : {&t, &x_nd, &x_n, &F1, &F2, &i1, &i2, &f_tip}) v->reserve(n);
  }
  Series series() && {
    Series s;
    s.add("t [s]", std::move(t)).add("x_nd [m]", std::move(x_nd)).add("x_n [m]", std::move(x_n));
    s.add("F1 [N]", std::move(F1)).add("F2 [N]", std::move(F2)).add("i1 [A]", std::move(i1));
    s.add("i2 [A]", std::move(i2)).add("f_tip [N]", std::move(f_tip));
    return s;
  }
};

/// Integrates an uncontrolled variant (beam alone, or pre-stressed with the drives locked)
/// under the excitation `u` and records it (see excite).
template <Variant V>
Series exciteUncontrolled(const Parameters<double>& plant, const TrajectoryRef& u, const ClosedLoopOptions& o) {
  static_assert(V == Variant::beam_alone || V == Variant::prestressed, "uncontrolled variants only");
  const std::vector<double> times = sampleTimes(o.duration < 0 ? u.duration() : o.duration, o.record_period);
  const CartFollowing<TrajectoryRef> cart{&u, &o.tip_force};
  ExcitationColumns rec;
  rec.reserve(times.size());
  const double nan = std::nan("");
  // The drives locked at (phi1, phi2) with cables, or no cables.
  const auto recorder = [&](double phi1, double phi2, bool cables) {
    return [&, phi1, phi2, cables](double t, const Eigen::Vector2d& x) {
      const Reference r = u.evaluate(t);
      const CartInput<double> c = cart.at(t, r);
      rec.t.push_back(t);
      rec.x_nd.push_back(r.x);
      rec.x_n.push_back(x[0]);
      rec.f_tip.push_back(c.f_tip);
      if (cables) {
        const PlantState<double> s = positionModeState(DriveMotion<double>{phi1, 0.0, phi2, 0.0}, TipState<double>(x));
        const PlantForces<double> f = plantForces(plant, s, c);
        rec.F1.push_back(f.left.force);
        rec.F2.push_back(f.right.force);
      } else {
        rec.F1.push_back(nan);
        rec.F2.push_back(nan);
      }
      rec.i1.push_back(nan);
      rec.i2.push_back(nan);
      if (o.progress) o.progress(t);
    };
  };
  if constexpr (V == Variant::beam_alone) {
    const BeamAloneSystem<CartFollowing<TrajectoryRef>> sys{plant, cart};
    integrateObserved(sys, 0.0, Eigen::Vector2d::Zero(), times, inputBreakpoints(u, o), o.integrator,
                      recorder(0.0, 0.0, false));
  } else {
    const auto rest = preloadedRest(plant, o.controller.F2d);
    const double phi1 = rest.state[idx::phi1], phi2 = rest.state[idx::phi2];
    const LockedCablesSystem<CartFollowing<TrajectoryRef>> sys{plant, phi1, phi2, cart};
    integrateObserved(sys, 0.0, Eigen::Vector2d::Zero(), times, inputBreakpoints(u, o), o.integrator,
                      recorder(phi1, phi2, true));
  }
  return std::move(rec).series();
}
}  // namespace detail

/// Excites variant v with the desired TCP motion `u` (any trajectory or excitation) and
/// the tip force o.tip_force, and records at o.record_period over o.duration (< 0:
/// u.duration()). Controlled variants run simulate() with the options (o.continuous
/// picks the loop, the variant the mode); the others integrate the plant with
/// o.integrator and o.progress.
/// @return the series t [s], x_nd [m], x_n [m], F1 [N], F2 [N], i1 [A], i2 [A] and f_tip
///   [N] (the external tip force); the currents are NaN where the variant has none (no
///   cables, locked drives, ideal position servos), the forces where it has no cables.
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
Series excite(Variant v, const Parameters<double>& plant, const TrajectoryRef& u, const ClosedLoopOptions& o = {}) {
  if (isControlled(v)) {
    ClosedLoopResult r = simulate<ObserverOf>(plant, u, variantOptions(v, o));
    detail::ExcitationColumns rec;
    rec.t = std::move(r.t), rec.x_nd = std::move(r.x_nd), rec.x_n = std::move(r.x_n);
    rec.F1 = std::move(r.F1), rec.F2 = std::move(r.F2), rec.i1 = std::move(r.i1), rec.i2 = std::move(r.i2);
    rec.f_tip = std::move(r.f_tip);
    return std::move(rec).series();
  }
  validate(plant);
  if (v == Variant::beam_alone) return detail::exciteUncontrolled<Variant::beam_alone>(plant, u, o);
  return detail::exciteUncontrolled<Variant::prestressed>(plant, u, o);
}

/// The uncontrolled variants' excitation (compiled.hpp).
#define CABLESTIFF_VARIANT_INSTANCES(EXTERN)                                         \
  EXTERN template Series detail::exciteUncontrolled<Variant::beam_alone>(           \
      const Parameters<double>&, const TrajectoryRef&, const ClosedLoopOptions&);    \
  EXTERN template Series detail::exciteUncontrolled<Variant::prestressed>(          \
      const Parameters<double>&, const TrajectoryRef&, const ClosedLoopOptions&);
#ifdef CABLESTIFF_COMPILED
CABLESTIFF_VARIANT_INSTANCES(extern)
#endif

}  // namespace cablestiff
