#pragma once
/// @file mechanism/energy.hpp
/// The energy of a mechanism in the cart's frame and its exact balance
/// (docs/mechanisms.md, "Energy"): dE/dt = input - dissipated + length, where
///   E       = sum_i I_i phi_i'^2 / 2 + sum_jn (m_n q_jn'^2 + k_n q_jn^2) / 2
///             + sum_i kL xi_i+^2 / (2 L_i),   xi+ = xi (tension-only: max(xi, 0));
///   input   = sum_i kt_i i_i phi_i' + sum_jn q_jn' (f_ext,j - Gamma_n x_j'')
///             + sum_i F_i g_i . (sum_j e_j x_j')    (the cart's work on the cables);
///             in position mode the servos' work, their torque holding phi_i'' = 0,
///             sum_i (s_i r_i F_i + bM_i phi_i' + tau_C,i tanh(phi_i'/v_C,i)) phi_i', in
///             place of the currents';
///   dissipated = sum_i (bM_i phi_i'^2 + tau_C,i tanh(phi_i'/v_C,i) phi_i')
///             + sum_jn c_n q_jn'^2 + sum_i (F_i - kL xi_i+ / L_i) xi_i';
///   length  = -sum_i kL xi_i+^2 L_i' / (2 L_i^2).
/// The cable law F = kL xi / L has a stiffness that changes with the free length, so it
/// is not a potential force: `length` is the power that change feeds in. With the cart
/// at rest, no current (torque mode) and no damping, E - integral of `length` is constant.

#include "cablestiff/mechanism/dynamics.hpp"

namespace cablestiff {

template <class Scalar>
struct MechanismEnergy {
  Scalar kinetic;    ///< drives and modes [J]
  Scalar structure;  ///< modal springs [J]
  Scalar cables;     ///< cable springs [J]
  Scalar total() const { return kinetic + structure + cables; }
};

template <class Scalar>
struct MechanismPower {
  Scalar input;       ///< [W]
  Scalar dissipated;  ///< >= 0 [W]
  Scalar length;      ///< [W]
  Scalar rate() const { return input - dissipated + length; }  ///< dE/dt [W]
};

namespace detail {
template <class Scalar>
Scalar storedExtension(const CableSpec<Scalar>& c, const Scalar& xi) {
  return c.law == CableLaw::tensionOnly && value(xi) < 0.0 ? Scalar(0) : xi;
}
}  // namespace detail

/// E at the state whose cables computeCables() (or mechanismRhs()) last evaluated into `data`.
template <class Scalar>
MechanismEnergy<Scalar> mechanismEnergy(const Mechanism<Scalar>& m, const MechanismData<Scalar>& data,
                                        const StateRef<Scalar>& s) {
  const MechanismLayout& l = data.layout;
  MechanismEnergy<Scalar> e{Scalar(0), Scalar(0), Scalar(0)};
  for (int i = 0; i < l.cables; ++i) {
    const Scalar w = s[l.rate(l.drive(i))];
    e.kinetic += m.drives[static_cast<std::size_t>(i)].inertia * w * w / 2;
    const auto& c = data.cables[static_cast<std::size_t>(i)];
    const Scalar xi = detail::storedExtension(m.cables[static_cast<std::size_t>(i)], c.xi);
    e.cables += m.cables[static_cast<std::size_t>(i)].kL * xi * xi / (2 * c.shape.L);
  }
  for (int j = 0; j < l.directions; ++j)
    for (int n = 0; n < l.modes; ++n) {
      const auto& mode = m.directions[static_cast<std::size_t>(j)].modes[static_cast<std::size_t>(n)];
      const Scalar q = s[l.mode(j, n)], dq = s[l.rate(l.mode(j, n))];
      e.kinetic += mode.mass * dq * dq / 2;
      e.structure += mode.stiffness * q * q / 2;
    }
  return e;
}

/// The terms of dE/dt at the state and inputs `data` was last evaluated at.
template <class Scalar>
MechanismPower<Scalar> mechanismPower(const Mechanism<Scalar>& m, const MechanismData<Scalar>& data,
                                      const StateRef<Scalar>& s, const MechanismInput<Scalar>& u) {
  const MechanismLayout& l = data.layout;
  MechanismPower<Scalar> p{Scalar(0), Scalar(0), Scalar(0)};
  Vector3<Scalar> cart_rate = Vector3<Scalar>::Zero();
  for (int j = 0; j < l.directions; ++j) cart_rate += m.directions[static_cast<std::size_t>(j)].axis * u.cart_rate[j];
  for (int i = 0; i < l.cables; ++i) {
    const auto& spec = m.cables[static_cast<std::size_t>(i)];
    const auto& drive = m.drives[static_cast<std::size_t>(i)];
    const auto& c = data.cables[static_cast<std::size_t>(i)];
    const Scalar w = s[l.rate(l.drive(i))];
    const Scalar xi = detail::storedExtension(spec, c.xi);
    const Scalar elastic = spec.kL * xi / c.shape.L;
    const Scalar torque = u.drive_mode == DriveMode::position
                              ? Scalar(spec.winding) * spec.radius * c.force + driveFriction(drive, w)
                              : drive.torque_constant * u.currents[i];
    p.input += torque * w + c.force * c.pull.dot(cart_rate);
    p.dissipated += driveFriction(drive, w) * w + (c.force - elastic) * c.dxi;
    p.length -= elastic * xi * c.dL / (2 * c.shape.L);
  }
  for (int j = 0; j < l.directions; ++j)
    for (int n = 0; n < l.modes; ++n) {
      const auto& mode = m.directions[static_cast<std::size_t>(j)].modes[static_cast<std::size_t>(n)];
      const Scalar dq = s[l.rate(l.mode(j, n))];
      p.input += dq * (u.tip_force[j] - mode.participation * u.cart_acceleration[j]);
      p.dissipated += mode.damping * dq * dq;
    }
  return p;
}

}  // namespace cablestiff
