#pragma once
/// @file control/cascade.hpp
/// The cascaded computed-torque control laws of paper section 3 with its two typos
/// corrected (docs/control.md, "The cascade"): the pre-load filter and current of drive 2 (eqs. 21-29), the TCP filter
/// and current of drive 1 (eqs. 30-40, with the sign of eq. 34 and the bM1 of eq. 40
/// corrected), and the exact time derivatives phi_d'' along the model's flow.
///
/// The filter state is c = (phi1d, phi2d, integral e2). The controller sees the state
/// m = (phi1, phi2, x_n, phi1', phi2', x_n') (measured or estimated) and the reference
/// (x_nd, x_nd', x_nd'', x_nd'''); the cart follows the reference, x = x_nd (eq. 20).
/// Everything is templated on the scalar; derivatives along the flow use a one-direction
/// dual number over that scalar, so the laws can themselves be differentiated.

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>

#include "cablestiff/control/drive_mode.hpp"
#include "cablestiff/control/gains.hpp"
#include "cablestiff/plant.hpp"
#include "cablestiff/trajectory.hpp"

namespace cablestiff {

template <class Scalar>
using FilterState = Eigen::Matrix<Scalar, 3, 1>;  ///< (phi1d [rad], phi2d [rad], integral e2 [m s])

/// A reference in any scalar type.
template <class Scalar>
struct ReferenceOf {
  Scalar x, dx, ddx, dddx;
};

template <class Scalar>
ReferenceOf<Scalar> referenceAs(const Reference& r) {
  return {Scalar(r.x), Scalar(r.dx), Scalar(r.ddx), Scalar(r.dddx)};
}

/// The model, gains and pre-load a controller works with, in scalar type S and in the
/// dual type over S used for the derivatives along the flow. Build it once; evaluating
/// the laws then allocates nothing.
template <class Scalar = double>
struct CascadeModel {
  using Dual = Jet<Scalar, 1>;
  Parameters<Scalar> p;
  Parameters<Dual> pd;
  ControlGains gains;
  Scalar F2d;

  /// @throws std::invalid_argument for invalid parameters, gains or pre-load.
  CascadeModel(const Parameters<Scalar>& params, const ControlGains& g, const Scalar& preload)
      : p(params), pd(params.template map<Dual>([](const Scalar& v) { return constant(v); })),
        gains(g), F2d(preload) {
    validate(params);
    validate(g);
    if (!isFinite(preload) || !(value(preload) > 0)) {
      std::ostringstream os;
      os << "cablestiff: cable pre-load F2d must be > 0 N and finite, got " << value(preload);
      throw std::invalid_argument(os.str());
    }
  }

  /// A dual number with value v and derivative d.
  static Dual dual(const Scalar& v, const Scalar& d) {
    return Dual(v, Eigen::Matrix<Scalar, 1, 1>(d));
  }
  static Dual constant(const Scalar& v) { return dual(v, Scalar(0)); }
};

/// Pre-load filter of drive 2 (eqs. 23-24): r2 (bL phi2d' + kL phi2d) = kL chi2 + bL chi2' - F2d L2,
/// with cable 2's state `c2` at the measured state.
/// @return phi2d' [rad/s]
template <class S>
S preloadFilterRate(const Parameters<S>& p, const S& F2d, const S& phi2d, const CableState<S>& c2) {
  return ((p.kL * c2.chi + p.bL * c2.dchi - F2d * c2.L) / p.r2 - p.kL * phi2d) / p.bL;
}

/// The same at the measured state m.
template <class S>
S preloadFilterRate(const Parameters<S>& p, const S& F2d, const S& phi2d, const PlantState<S>& m) {
  return preloadFilterRate(
      p, F2d, phi2d, cableState(p, Cable::right, m[idx::xn], m[idx::dxn], m[idx::phi2], m[idx::dphi2]));
}

/// d phi2d' / d phi2d = -kL / bL [1/s]: the pre-load filter is affine in its state.
template <class S>
S preloadFilterSlope(const Parameters<S>& p) {
  return -p.kL / p.bL;
}

/// TCP filter of drive 1 (eqs. 30-35, sign of eq. 34 corrected) and the integral of e2:
///   A = x_nd'' + Kp2 e2 + Kd2 e2' + KI integral(e2),  e2 = x_nd - x_n,
///   r1 (bL phi1d' + kL phi1d) = L1 (F2 cos a2 - F - m A) / cos a1 - (kL chi1 + bL chi1'),
/// with the forces `f` at the measured state m and the cart at the reference (eq. 20).
/// @return (phi1d' [rad/s], e2 [m])
template <class S>
Eigen::Matrix<S, 2, 1> tcpFilterRates(const Parameters<S>& p, const ControlGains& g,
                                      const S& phi1d, const S& z, const PlantState<S>& m,
                                      const ReferenceOf<S>& r, const PlantForces<S>& f) {
  const S e2 = r.x - m[idx::xn];
  const S de2 = r.dx - m[idx::dxn];
  const S A = r.ddx + g.tcp.kp() * e2 + g.tcp.kd() * de2 + g.ki * z;
  const S demand = f.left.L * (f.right.force * f.right.cos_a - f.beam - p.m * A) / f.left.cos_a;
  Eigen::Matrix<S, 2, 1> out;
  out << ((demand - p.kL * f.left.chi - p.bL * f.left.dchi) / p.r1 - p.kL * phi1d) / p.bL, e2;
  return out;
}

/// The same, the forces computed at m.
template <class S>
Eigen::Matrix<S, 2, 1> tcpFilterRates(const Parameters<S>& p, const ControlGains& g,
                                      const S& phi1d, const S& z, const PlantState<S>& m,
                                      const ReferenceOf<S>& r) {
  return tcpFilterRates(p, g, phi1d, z, m, r, plantForces(p, m, CartInput<S>{r.x, r.dx, S(0)}));
}

/// d(phi1d', e2) / d(phi1d, integral e2) with cable 1's state `c1` at the measured state:
/// the TCP filter is affine in its state, with slopes -kL/bL and -m KI L1 / (cos a1 r1 bL).
template <class S>
Eigen::Matrix<S, 2, 2> tcpFilterJacobian(const Parameters<S>& p, const ControlGains& g,
                                         const CableState<S>& c1) {
  Eigen::Matrix<S, 2, 2> G;
  G << -p.kL / p.bL, -p.m * g.ki * c1.L / (c1.cos_a * p.r1 * p.bL), S(0), S(0);
  return G;
}

/// Current of drive 2 (eq. 29): i2 = [I2 (phi2d'' + Kp1 e1 + Kd1 e1') + bM2 phi2' - F2 r2] / kt2.
template <class S>
S preloadCurrent(const Parameters<S>& p, const ControlGains& g, const S& phi2d, const S& dphi2d,
                 const S& ddphi2d, const PlantState<S>& m, const S& F2) {
  const S e1 = phi2d - m[idx::phi2], de1 = dphi2d - m[idx::dphi2];
  return (p.I2 * (ddphi2d + g.preload.kp() * e1 + g.preload.kd() * de1) + p.bM2 * m[idx::dphi2] -
          F2 * p.r2) / p.kt2;
}

/// Current of drive 1 (eq. 40, bM1 corrected): i1 = [I1 (phi1d'' + Kp3 e3 + Kd3 e3') + bM1 phi1' + F1 r1] / kt1.
template <class S>
S tcpCurrent(const Parameters<S>& p, const ControlGains& g, const S& phi1d, const S& dphi1d,
             const S& ddphi1d, const PlantState<S>& m, const S& F1) {
  const S e3 = phi1d - m[idx::phi1], de3 = dphi1d - m[idx::dphi1];
  return (p.I1 * (ddphi1d + g.drive1.kp() * e3 + g.drive1.kd() * de3) + p.bM1 * m[idx::dphi1] +
          F1 * p.r1) / p.kt1;
}

/// Signals added to the cascade's actuator signals (all zero in normal operation): the
/// entry points for breaking a loop at its actuator in a linear analysis (margins) and
/// for injecting a test signal. Torque mode: the currents, and the desired angle phi1d
/// (with its derivatives) where loop 2 hands it to loop 3; position mode: the servo
/// commands (angle, rate and acceleration).
template <class S>
struct ActuatorInjection {
  S i1 = S(0), i2 = S(0);                           ///< [A]
  S phi1d = S(0), dphi1d = S(0), ddphi1d = S(0);    ///< [rad, rad/s, rad/s^2]
  S phi2d = S(0), dphi2d = S(0), ddphi2d = S(0);    ///< position mode only
};

/// Everything the cascade computes at one instant.
template <class S>
struct CascadeOutput {
  FilterState<S> rates;      ///< f(c, m, r) = (phi1d', phi2d', e2)
  S ddphi1d = S(0), ddphi2d = S(0);  ///< phi_d'' along the model's flow [rad/s^2]
  DriveCurrents<S> currents; ///< torque mode: applied (i1, i2) [A]; position mode: zero
  DriveCurrents<S> computed; ///< the currents the laws computed, before any injection
  PlantState<S> seen;        ///< the state the laws used (drives replaced in servo mode)
  PlantForces<S> forces;     ///< the model's forces at `seen` with the cart at the reference
};

namespace detail {
/// The filter rates and the forces at the state the laws saw (see filterRates).
template <class S>
struct FilterEvaluation {
  FilterState<S> rates;
  PlantForces<S> forces;
};

/// The filter rates at m with the model's forces `f` there (the drives not replaced).
template <class S>
FilterState<S> filterRatesAt(const CascadeModel<S>& model, const FilterState<S>& c, const PlantState<S>& m,
                             const ReferenceOf<S>& r, const PlantForces<S>& f) {
  const Eigen::Matrix<S, 2, 1> t = tcpFilterRates(model.p, model.gains, c[0], c[2], m, r, f);
  return {t[0], preloadFilterRate(model.p, model.F2d, c[1], f.right), t[1]};
}

template <class S>
FilterEvaluation<S> evaluateFilters(const CascadeModel<S>& model, const FilterState<S>& c,
                                    PlantState<S>& m, const ReferenceOf<S>& r, bool servos_at_filters,
                                    const ActuatorInjection<S>& inj) {
  const CartInput<S> cart{r.x, r.dx, S(0)};
  FilterEvaluation<S> e;
  if (!servos_at_filters) {
    e.forces = plantForces(model.p, m, cart);
    e.rates = filterRatesAt(model, c, m, r, e.forces);
    return e;
  }
  e.rates[1] = preloadFilterRate(model.p, model.F2d, c[1], m);
  m[idx::phi1] = c[0] + inj.phi1d;
  m[idx::phi2] = c[1] + inj.phi2d;
  m[idx::dphi2] = e.rates[1] + inj.dphi2d;
  e.forces = plantForces(model.p, m, cart);
  const Eigen::Matrix<S, 2, 1> t = tcpFilterRates(model.p, model.gains, c[0], c[2], m, r, e.forces);
  e.rates[0] = t[0];
  e.rates[2] = t[1];
  m[idx::dphi1] = e.rates[0] + inj.dphi1d;
  e.forces = plantForces(model.p, m, cart);
  return e;
}
}  // namespace detail

/// Filter right-hand side f(c, m, r) = (phi1d', phi2d', e2). With `servos_at_filters`
/// (the continuous position-mode loop) the drives are taken to sit exactly at the
/// filter states, phi_i = phi_id, phi_i' = phi_id', and `m`'s drive entries are replaced.
template <class S>
FilterState<S> filterRates(const CascadeModel<S>& model, const FilterState<S>& c,
                           PlantState<S>& m, const ReferenceOf<S>& r, bool servos_at_filters,
                           const ActuatorInjection<S>& inj = {}) {
  return detail::evaluateFilters(model, c, m, r, servos_at_filters, inj).rates;
}

namespace detail {
/// The rest of the cascade once out.seen, out.rates and out.forces are known.
template <class S>
CascadeOutput<S> completeCascade(const CascadeModel<S>& model, const FilterState<S>& c,
                                 const ReferenceOf<S>& r, DriveMode mode, const ActuatorInjection<S>& inj,
                                 CascadeOutput<S> out) {
  using Dual = typename CascadeModel<S>::Dual;
  const auto D = &CascadeModel<S>::dual;
  const Parameters<S>& p = model.p;
  const PlantState<S>& m = out.seen;
  const PlantForces<S>& f = out.forces;
  const S xdd = tipAcceleration(p, f, CartInput<S>{r.x, r.dx, S(0)});

  // State and reference as dual numbers along the flow; the drive accelerations are
  // filled in as they become known (f2 depends on neither, f1 on phi2'' only).
  PlantState<Dual> md;
  md[idx::phi1] = D(m[idx::phi1], m[idx::dphi1]);
  md[idx::phi2] = D(m[idx::phi2], m[idx::dphi2]);
  md[idx::xn] = D(m[idx::xn], m[idx::dxn]);
  md[idx::dphi1] = D(m[idx::dphi1], S(0));
  md[idx::dphi2] = D(m[idx::dphi2], S(0));
  md[idx::dxn] = D(m[idx::dxn], xdd);
  const ReferenceOf<Dual> rd{D(r.x, r.dx), D(r.dx, r.ddx), D(r.ddx, r.dddx), D(r.dddx, S(0))};

  out.ddphi2d = preloadFilterRate(model.pd, CascadeModel<S>::constant(model.F2d), D(c[1], out.rates[1]), md)
                    .derivatives()[0];
  S ddphi2;  // drive 2's acceleration
  if (mode == DriveMode::torque) {
    out.computed.i2 = preloadCurrent(p, model.gains, c[1], out.rates[1], out.ddphi2d, m, f.right.force);
    out.currents.i2 = out.computed.i2 + inj.i2;
    ddphi2 = (p.kt2 * out.currents.i2 + f.right.force * p.r2 - p.bM2 * m[idx::dphi2]) / p.I2;
  } else {
    ddphi2 = out.ddphi2d + inj.ddphi2d;  // the servo follows its command exactly
  }
  md[idx::dphi2] = D(m[idx::dphi2], ddphi2);
  out.ddphi1d = tcpFilterRates(model.pd, model.gains, D(c[0], out.rates[0]), D(c[2], out.rates[2]),
                               md, rd)[0].derivatives()[0];
  if (mode == DriveMode::torque) {
    out.computed.i1 = tcpCurrent(p, model.gains, S(c[0] + inj.phi1d), S(out.rates[0] + inj.dphi1d),
                                 S(out.ddphi1d + inj.ddphi1d), m, f.left.force);
    out.currents.i1 = out.computed.i1 + inj.i1;
  }
  return out;
}
}  // namespace detail

/// Evaluates the cascade at one instant (docs/control.md, "The derivative chain"): the filter rates, phi2d'' along
/// the flow (it needs x_n'' from the model), i2, then phi2'' from the model with i2 and
/// phi1d'' (it needs F2', hence phi2''), then i1. No algebraic loop.
/// @param mode torque: currents out; position: rates and phi_d'' only (phi2'' = phi2d'')
/// @param inj  signals added at the actuators (zero: normal operation)
template <class S>
CascadeOutput<S> evaluateCascade(const CascadeModel<S>& model, const FilterState<S>& c,
                                 const PlantState<S>& measured, const ReferenceOf<S>& r,
                                 DriveMode mode, bool servos_at_filters,
                                 const ActuatorInjection<S>& inj = {}) {
  CascadeOutput<S> out;
  out.seen = measured;
  const detail::FilterEvaluation<S> fe = detail::evaluateFilters(model, c, out.seen, r, servos_at_filters, inj);
  out.rates = fe.rates;
  out.forces = fe.forces;
  return detail::completeCascade(model, c, r, mode, inj, out);
}

/// The same for a caller that has the model's forces `f` at `measured` with the cart at
/// the reference, plantForces(model.p, measured, {r.x, r.dx}) (the drives not replaced):
/// a sampled controller evaluating the laws twice at one measurement.
template <class S>
CascadeOutput<S> evaluateCascade(const CascadeModel<S>& model, const FilterState<S>& c,
                                 const PlantState<S>& measured, const PlantForces<S>& f,
                                 const ReferenceOf<S>& r, DriveMode mode, const ActuatorInjection<S>& inj = {}) {
  CascadeOutput<S> out;
  out.seen = measured;
  out.forces = f;
  out.rates = detail::filterRatesAt(model, c, measured, r, f);
  return detail::completeCascade(model, c, r, mode, inj, out);
}

}  // namespace cablestiff
