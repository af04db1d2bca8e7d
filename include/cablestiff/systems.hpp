#pragma once
/// @file systems.hpp
/// The plant variants as time-dependent systems for an integrator: each offers
/// `static constexpr int size` and `rhs(t, x, dxdt)`, templated on the state's scalar so
/// that an integrator can take its Jacobian by automatic differentiation. Inputs come
/// from callables of time (the cart's motion, the drives' motion or currents). The
/// controlled plants also offer a root function, the two cables' elastic forces, whose
/// zeros are where a cable goes slack (or would push) and is taut again.

#include "cablestiff/plant.hpp"

namespace cablestiff {

/// Cart at rest at x = 0, no tip force.
struct FixedCart {
  CartInput<double> operator()(double /*t*/) const { return {}; }
};

namespace detail {
/// The cables' elastic forces (eq. 2 before the cable law) at a full plant state [N].
inline void cableRoots(const Parameters<double>& p, const PlantState<double>& s, double* g) {
  const CableState<double> c1 = cableState(p, Cable::left, s[idx::xn], s[idx::dxn], s[idx::phi1], s[idx::dphi1]);
  const CableState<double> c2 = cableState(p, Cable::right, s[idx::xn], s[idx::dxn], s[idx::phi2], s[idx::dphi2]);
  g[0] = elasticForce(p, c1.L, c1.xi, c1.dxi);
  g[1] = elasticForce(p, c2.L, c2.xi, c2.dxi);
}

template <class S>
CartInput<S> castInput(const CartInput<double>& c) {
  return {S(c.x), S(c.dx), S(c.f_tip)};
}
template <class S>
DriveMotion<S> castInput(const DriveMotion<double>& d) {
  return {S(d.phi1), S(d.dphi1), S(d.phi2), S(d.dphi2)};
}
template <class S>
DriveCurrents<S> castInput(const DriveCurrents<double>& i) {
  return {S(i.i1), S(i.i2)};
}
}  // namespace detail

/// Beam alone; state (x_n, x_n'); `cart(t)` returns a CartInput<double>.
template <class CartFn = FixedCart>
struct BeamAloneSystem {
  static constexpr int size = 2;
  Parameters<double> params{};
  CartFn cart{};

  template <class S>
  void rhs(double t, const TipState<S>& x, TipState<S>& dxdt) const {
    dxdt = beamAloneRhs(params.cast<S>(), x, detail::castInput<S>(cart(t)));
  }
};

/// Beam with cables, drives locked at (phi1, phi2) [rad]; state (x_n, x_n').
template <class CartFn = FixedCart>
struct LockedCablesSystem {
  static constexpr int size = 2;
  Parameters<double> params{};
  double phi1 = 0.0, phi2 = 0.0;
  CartFn cart{};

  template <class S>
  void rhs(double t, const TipState<S>& x, TipState<S>& dxdt) const {
    dxdt = lockedCablesRhs(params.cast<S>(), x, detail::castInput<S>(cart(t)), S(phi1), S(phi2));
  }
};

/// Position-mode plant; state (x_n, x_n'); `drives(t)` returns a DriveMotion<double>.
template <class CartFn, class DriveFn>
struct PositionModeSystem {
  static constexpr int size = 2;
  static constexpr int root_count = 2;
  Parameters<double> params;
  CartFn cart;
  DriveFn drives;

  template <class S>
  void rhs(double t, const TipState<S>& x, TipState<S>& dxdt) const {
    dxdt = positionModeRhs(params.cast<S>(), x, detail::castInput<S>(cart(t)),
                           detail::castInput<S>(drives(t)));
  }
  /// g = (F1, F2) before the cable law [N].
  void roots(double t, const TipState<double>& x, double* g) const {
    detail::cableRoots(params, positionModeState(drives(t), x), g);
  }
};

/// Torque-mode plant; state (phi1, phi2, x_n, phi1', phi2', x_n');
/// `currents(t)` returns a DriveCurrents<double>.
template <class CartFn, class CurrentFn>
struct TorqueModeSystem {
  static constexpr int size = 6;
  static constexpr int root_count = 2;
  Parameters<double> params;
  CartFn cart;
  CurrentFn currents;

  template <class S>
  void rhs(double t, const PlantState<S>& x, PlantState<S>& dxdt) const {
    dxdt = torqueModeRhs(params.cast<S>(), x, detail::castInput<S>(cart(t)),
                         detail::castInput<S>(currents(t)));
  }
  /// g = (F1, F2) before the cable law [N].
  void roots(double /*t*/, const PlantState<double>& x, double* g) const { detail::cableRoots(params, x, g); }
};

}  // namespace cablestiff
