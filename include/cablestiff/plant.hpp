#pragma once
/// @file plant.hpp
/// Equations of motion of the stand (paper eq. 1, docs/model.md) in the variants a user
/// needs, and the pre-loaded rest state. State vectors are fixed-size Eigen vectors:
///   beam-only variants (x_n, x_n');
///   torque mode (phi1, phi2, x_n, phi1', phi2', x_n').
/// Units: m, m/s, rad, rad/s, N, A.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include <Eigen/Core>

#include "cablestiff/cable.hpp"

namespace cablestiff {

template <class Scalar>
using TipState = Eigen::Matrix<Scalar, 2, 1>;  ///< (x_n [m], x_n' [m/s])
template <class Scalar>
using PlantState = Eigen::Matrix<Scalar, 6, 1>;  ///< (phi1, phi2, x_n, phi1', phi2', x_n')

/// Indices into PlantState.
namespace idx {
inline constexpr int phi1 = 0, phi2 = 1, xn = 2, dphi1 = 3, dphi2 = 4, dxn = 5;
}

/// Kinematic input from the cart and the external force on the tip.
template <class Scalar>
struct CartInput {
  Scalar x = Scalar(0);      ///< cart position [m]
  Scalar dx = Scalar(0);     ///< cart velocity [m/s]
  Scalar f_tip = Scalar(0);  ///< external force on the tip along +x [N]
};

/// Drive angles and rates, the input of the position-mode plant.
template <class Scalar>
struct DriveMotion {
  Scalar phi1 = Scalar(0), dphi1 = Scalar(0);  ///< drive 1 [rad], [rad/s]
  Scalar phi2 = Scalar(0), dphi2 = Scalar(0);  ///< drive 2 [rad], [rad/s]
};

/// The full plant state (phi1, phi2, x_n, phi1', phi2', x_n') of the position-mode plant:
/// the drives' motion `d` with the tip state `tip`.
template <class Scalar>
PlantState<Scalar> positionModeState(const DriveMotion<Scalar>& d, const TipState<Scalar>& tip) {
  PlantState<Scalar> s;
  s << d.phi1, d.phi2, tip[0], d.dphi1, d.dphi2, tip[1];
  return s;
}

/// Armature currents, the input of the torque-mode plant.
template <class Scalar>
struct DriveCurrents {
  Scalar i1 = Scalar(0);  ///< drive 1 [A]
  Scalar i2 = Scalar(0);  ///< drive 2 [A]
};

/// All forces at one instant (for recording and for the controllers).
template <class Scalar>
struct PlantForces {
  Scalar beam;               ///< F = k (x_n - x) + b (x_n' - x') [N] (eq. 2)
  CableState<Scalar> left;   ///< cable 1
  CableState<Scalar> right;  ///< cable 2
};

/// Beam and cable forces for tip state (xn, dxn) and drive motion.
template <class Scalar>
PlantForces<Scalar> plantForces(const Parameters<Scalar>& p, const Scalar& xn,
                                const Scalar& dxn, const DriveMotion<Scalar>& drives,
                                const CartInput<Scalar>& cart) {
  return {beamForce(p, xn, dxn, cart.x, cart.dx),
          cableState(p, Cable::left, xn, dxn, drives.phi1, drives.dphi1),
          cableState(p, Cable::right, xn, dxn, drives.phi2, drives.dphi2)};
}

/// Forces in a torque-mode state.
template <class Scalar>
PlantForces<Scalar> plantForces(const Parameters<Scalar>& p, const PlantState<Scalar>& s,
                                const CartInput<Scalar>& cart) {
  return plantForces(p, s[idx::xn], s[idx::dxn],
                     DriveMotion<Scalar>{s[idx::phi1], s[idx::dphi1], s[idx::phi2], s[idx::dphi2]},
                     cart);
}

/// Tip acceleration, third line of eq. 1: m x_n'' = -F + F2 cos a2 - F1 cos a1 (+ f_tip).
template <class Scalar>
Scalar tipAcceleration(const Parameters<Scalar>& p, const PlantForces<Scalar>& f,
                       const CartInput<Scalar>& cart) {
  return (-f.beam + f.right.force * f.right.cos_a - f.left.force * f.left.cos_a +
          cart.f_tip) / p.m;
}

/// Beam alone (no cables), cart as input: m x_n'' = -F + f_tip.
template <class Scalar>
TipState<Scalar> beamAloneRhs(const Parameters<Scalar>& p, const TipState<Scalar>& s,
                              const CartInput<Scalar>& cart) {
  TipState<Scalar> d;
  d << s[1], (cart.f_tip - beamForce(p, s[0], s[1], cart.x, cart.dx)) / p.m;
  return d;
}

/// Position-mode plant (paper 4.1): drives are ideal position servos, their angles and
/// rates are inputs; the state is the tip alone.
template <class Scalar>
TipState<Scalar> positionModeRhs(const Parameters<Scalar>& p, const TipState<Scalar>& s,
                                 const CartInput<Scalar>& cart,
                                 const DriveMotion<Scalar>& drives) {
  TipState<Scalar> d;
  d << s[1], tipAcceleration(p, plantForces(p, s[0], s[1], drives, cart), cart);
  return d;
}

/// Beam with cables, drives locked at the angles phi1, phi2 (position mode at rest).
template <class Scalar>
TipState<Scalar> lockedCablesRhs(const Parameters<Scalar>& p, const TipState<Scalar>& s,
                                 const CartInput<Scalar>& cart, const Scalar& phi1,
                                 const Scalar& phi2) {
  return positionModeRhs(p, s, cart, DriveMotion<Scalar>{phi1, Scalar(0), phi2, Scalar(0)});
}

/// Torque-mode plant (paper 4.2): the full model of eq. 1, currents as inputs, with the
/// forces `f` = plantForces(p, s, cart) already evaluated.
///   I1 phi1'' = kt1 i1 - F1 r1 - bM1 phi1'
///   I2 phi2'' = kt2 i2 + F2 r2 - bM2 phi2'
///   m  x_n''  = -F + F2 cos a2 - F1 cos a1 (+ f_tip)
template <class Scalar>
PlantState<Scalar> torqueModeRhs(const Parameters<Scalar>& p, const PlantState<Scalar>& s,
                                 const PlantForces<Scalar>& f, const CartInput<Scalar>& cart,
                                 const DriveCurrents<Scalar>& u) {
  PlantState<Scalar> d;
  d[idx::phi1] = s[idx::dphi1];
  d[idx::phi2] = s[idx::dphi2];
  d[idx::xn] = s[idx::dxn];
  d[idx::dphi1] = (driveTorque(p, Cable::left, u.i1) - f.left.force * p.r1 -
                   p.bM1 * s[idx::dphi1]) / p.I1;
  d[idx::dphi2] = (driveTorque(p, Cable::right, u.i2) + f.right.force * p.r2 -
                   p.bM2 * s[idx::dphi2]) / p.I2;
  d[idx::dxn] = tipAcceleration(p, f, cart);
  return d;
}

/// Torque-mode plant (paper 4.2, eq. 1).
template <class Scalar>
PlantState<Scalar> torqueModeRhs(const Parameters<Scalar>& p, const PlantState<Scalar>& s,
                                 const CartInput<Scalar>& cart,
                                 const DriveCurrents<Scalar>& u) {
  return torqueModeRhs(p, s, plantForces(p, s, cart), cart, u);
}

/// The pre-loaded rest: tip and cart at x_n, drives at rest and the cables tensioned so
/// that F2 = F2d and the tip is in balance, F1 cos a1 = F2 cos a2 (docs/model.md).
template <class Scalar>
struct PreloadedRest {
  PlantState<Scalar> state;  ///< (phi1, phi2, x_n, 0, 0, 0)
  DriveCurrents<Scalar> holding;  ///< currents that hold it: i1 = F1 r1/kt1, i2 = -F2 r2/kt2 [A]
  Scalar F1, F2;             ///< cable forces [N]
};

/// Solves the pre-loaded rest in closed form. At rest xi_i' = 0, so F_i = kL xi_i / L_i and
/// xi_i = chi_i(x_n) +- r_i phi_i is linear in phi_i:
///   phi2 = (chi2 - F2d L2 / kL) / r2,  F1 = F2d cos a2 / cos a1,  phi1 = (F1 L1 / kL - chi1) / r1.
/// @param F2d desired cable 2 pre-load [N] (the stand's: 30 N)
/// @param xn  tip (and cart) position [m]
/// @throws std::invalid_argument for a non-positive or non-finite pre-load, or invalid parameters.
template <class Scalar>
PreloadedRest<Scalar> preloadedRest(const Parameters<Scalar>& p, const Scalar& F2d = Scalar(30),
                                    const Scalar& xn = Scalar(0)) {
  validate(p);
  if (!isFinite(F2d) || !(value(F2d) > 0.0)) {
    std::ostringstream os;
    os << "cablestiff: cable pre-load F2d must be > 0 N and finite, got " << value(F2d);
    throw std::invalid_argument(os.str());
  }
  const Scalar zero(0);
  const CableState<Scalar> c1 = cableState(p, Cable::left, xn, zero, zero, zero);
  const CableState<Scalar> c2 = cableState(p, Cable::right, xn, zero, zero, zero);
  const Scalar F1 = F2d * c2.cos_a / c1.cos_a;
  PreloadedRest<Scalar> rest;
  rest.state.setZero();
  rest.state[idx::phi2] = (c2.chi - F2d * c2.L / p.kL) / p.r2;
  rest.state[idx::phi1] = (F1 * c1.L / p.kL - c1.chi) / p.r1;
  rest.state[idx::xn] = xn;
  rest.holding.i1 = F1 * p.r1 / p.kt1;
  rest.holding.i2 = -F2d * p.r2 / p.kt2;
  rest.F1 = F1;
  rest.F2 = F2d;
  return rest;
}

}  // namespace cablestiff
