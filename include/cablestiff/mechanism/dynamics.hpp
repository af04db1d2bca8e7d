#pragma once
/// @file mechanism/dynamics.hpp
/// Equations of motion of any Mechanism (docs/mechanisms.md, eqs. M1-M4), with the
/// workspace (MechanismData) that makes their evaluation allocation-free:
///   I_i phi_i''       = kt_i i_i - s_i r_i F_i - bM_i phi_i' - tau_C,i tanh(phi_i'/v_C,i)   (M2)
///   m_n q_jn'' + c_n q_jn' + k_n q_jn = F_tip,j + f_ext,j - Gamma_n x_j''                   (M1)
///   F_tip,j = -sum_i F_i g_i . e_j,  g_i = d chi_i / d P                                    (M3)
///   F_i = (kL xi_i + bL xi_i') / L_i, xi_i = chi_i + s_i r_i phi_i (tension-only: >= 0)      (M4)
/// s_i the cable's winding, e_j the direction's axis, P the tip pulley's centre.
/// Units: m, m/s, rad, rad/s, N, A.

#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "cablestiff/control/drive_mode.hpp"
#include "cablestiff/mechanism/cable_geometry.hpp"
#include "cablestiff/mechanism/parameter_table.hpp"

namespace cablestiff {

namespace detail {
template <class T>
struct NonDeducedT {
  using type = T;
};
/// T in a parameter that takes no part in template argument deduction.
template <class T>
using NonDeduced = typename NonDeducedT<T>::type;
}  // namespace detail

/// A state (or its derivative) of any length, fixed-size or dynamic, without a copy:
/// the equations are compiled once per scalar, whatever the caller's vector type.
template <class Scalar>
using StateRef = Eigen::Ref<const DynamicVector<detail::NonDeduced<Scalar>>>;
template <class Scalar>
using StateOut = Eigen::Ref<DynamicVector<detail::NonDeduced<Scalar>>>;

/// The inputs of a mechanism, sized for it: armature currents, the cart's motion along
/// each direction and an external force on the tip. In position mode the drives are
/// ideal servos instead: the state's drive angles and rates are theirs, moving at
/// constant rate (phi_i'' = 0: the sampled servo ramp), and the currents are not used.
template <class Scalar = double>
struct MechanismInput {
  DriveMode drive_mode = DriveMode::torque;
  DynamicVector<Scalar> currents;      ///< i_i [A], N entries
  DynamicVector<Scalar> cart;          ///< x_j [m], d entries
  DynamicVector<Scalar> cart_rate;     ///< x_j' [m/s]
  DynamicVector<Scalar> cart_acceleration;  ///< x_j'' [m/s^2]
  DynamicVector<Scalar> tip_force;     ///< f_ext,j [N]

  MechanismInput() = default;
  /// All zero, sized for `m`.
  template <class S>
  explicit MechanismInput(const Mechanism<S>& m)
      : currents(DynamicVector<Scalar>::Zero(m.cableCount())),
        cart(DynamicVector<Scalar>::Zero(m.directionCount())),
        cart_rate(cart),
        cart_acceleration(cart),
        tip_force(cart) {}

  template <class Other>
  MechanismInput<Other> cast() const {
    MechanismInput<Other> o;
    o.drive_mode = drive_mode;
    o.currents = currents.template cast<Other>();
    o.cart = cart.template cast<Other>();
    o.cart_rate = cart_rate.template cast<Other>();
    o.cart_acceleration = cart_acceleration.template cast<Other>();
    o.tip_force = tip_force.template cast<Other>();
    return o;
  }
};

/// Cable i at one instant.
template <class Scalar>
struct MechanismCable {
  CableShape<Scalar> shape;
  Vector3<Scalar> pull;  ///< g_i = d chi_i / d P, along the cable from drive to tip [-]
  Scalar dL;             ///< L_i' [m/s]
  Scalar chi, dchi;      ///< stretch from the tip's motion [m] and its rate [m/s]
  Scalar xi, dxi;        ///< extension [m] and its rate [m/s] (M4)
  Scalar elastic;        ///< (kL xi + bL xi') / L before the cable law [N]
  Scalar force;          ///< F_i after the cable law [N]
};

/// The workspace of one mechanism: constants of the rest geometry and every quantity of
/// the last evaluation (Pinocchio's Model/Data split: the description stays const).
/// Built once per mechanism; evaluations then allocate nothing.
template <class Scalar>
struct MechanismData {
  MechanismLayout layout;
  std::vector<PulleyFrame<Scalar>> frames;  ///< per cable
  std::vector<Scalar> rest_length, rho;          ///< L_i0 [m], r_i - r [m]
  std::vector<Scalar> rest_cos_a, rest_sin_a;    ///< cos a_i0, sin a_i0 of the wrap angle [-]
  std::vector<MechanismCable<Scalar>> cables;
  Vector3<Scalar> tip, tip_rate;       ///< P [m], P' [m/s]
  DynamicVector<Scalar> deflection;    ///< w_j = sum_n q_jn [m]
  DynamicVector<Scalar> cable_pull;    ///< F_tip,j (M3) [N]

  /// @throws std::invalid_argument if `m` is not a valid description (validate()).
  explicit MechanismData(const Mechanism<Scalar>& m) : layout(m) {
    validate(m);
    const int N = m.cableCount();
    for (int i = 0; i < N; ++i) {
      frames.push_back(pulleyFrame(m, i));
      const Scalar r = m.cables[static_cast<std::size_t>(i)].radius - m.tip_radius;
      const Vector3<Scalar> D = m.tip_rest - m.cables[static_cast<std::size_t>(i)].anchor;
      const Scalar h = D.dot(frames.back().u), v = D[1], w = D.dot(frames.back().n);
      if (!cableGeometryExists(h, v, r)) throw detail::impossibleCable(m.name, i, h, v, w, r);
      const CableShape<Scalar> s = cableShape(h, v, w, r);
      rho.push_back(r);
      rest_length.push_back(s.L);
      rest_cos_a.push_back(s.cos_a);
      rest_sin_a.push_back(s.sin_a);
    }
    cables.resize(static_cast<std::size_t>(N));
    deflection = DynamicVector<Scalar>::Zero(m.directionCount());
    cable_pull = deflection;
  }
};

namespace detail {
/// Cable i's extension and force (M4) at the drives of `s`, its geometry as `data` has
/// it, its pull added to data.cable_pull (M3). Inlined into the equations' loop over the
/// cables, as it was written there (BM_MechanismRhs: 6-10 % slower as a call).
template <class Scalar>
EIGEN_ALWAYS_INLINE void cableForce(const Mechanism<Scalar>& m, MechanismData<Scalar>& data, const StateRef<Scalar>& s, int i) {
  const MechanismLayout& l = data.layout;
  const CableSpec<Scalar>& spec = m.cables[static_cast<std::size_t>(i)];
  MechanismCable<Scalar>& c = data.cables[static_cast<std::size_t>(i)];
  const Scalar wound = Scalar(spec.winding) * spec.radius;
  c.xi = c.chi + wound * s[l.drive(i)];
  c.dxi = c.dchi + wound * s[l.rate(l.drive(i))];
  c.elastic = (spec.kL * c.xi + spec.bL * c.dxi) * c.shape.inv_L;
  c.force = spec.law == CableLaw::tensionOnly && value(c.elastic) < 0.0 ? Scalar(0) : c.elastic;
  for (int j = 0; j < l.directions; ++j)
    data.cable_pull[j] -= c.force * c.pull.dot(m.directions[static_cast<std::size_t>(j)].axis);
}

/// The tip and every cable (M3, M4) at state `s` into `data`, up to the first cable whose
/// geometry does not exist (cableGeometryExists).
/// @return that cable's index, or -1 where every cable reaches
template <class Scalar>
int evaluateCables(const Mechanism<Scalar>& m, MechanismData<Scalar>& data, const StateRef<Scalar>& s,
                   const MechanismInput<Scalar>& u) {
  const MechanismLayout& l = data.layout;
  data.tip = m.tip_rest;
  data.tip_rate.setZero();
  for (int j = 0; j < l.directions; ++j) {
    const Scalar w = tipDeflection(l, s, j), dw = tipDeflection(l, s, j, true);
    data.deflection[j] = w;
    const Vector3<Scalar>& e = m.directions[static_cast<std::size_t>(j)].axis;
    data.tip += e * (u.cart[j] + w);
    data.tip_rate += e * (u.cart_rate[j] + dw);
  }
  data.cable_pull.setZero();
  for (int i = 0; i < l.cables; ++i) {
    const CableSpec<Scalar>& spec = m.cables[static_cast<std::size_t>(i)];
    const PulleyFrame<Scalar>& f = data.frames[static_cast<std::size_t>(i)];
    const std::size_t k = static_cast<std::size_t>(i);
    MechanismCable<Scalar>& c = data.cables[k];
    const Vector3<Scalar> D = data.tip - spec.anchor;
    const Scalar h = D.dot(f.u), v = D[1];
    if (!cableGeometryExists(h, v, data.rho[k])) return i;
    c.shape = cableShape(h, v, Scalar(D.dot(f.n)), data.rho[k]);
    c.pull = c.shape.g_h * f.u + c.shape.g_w * f.n;
    c.pull[1] += c.shape.g_v;
    c.dL = D.dot(data.tip_rate) * c.shape.inv_L;  // L^2 = |D|^2 - rho^2
    c.chi = c.shape.L - data.rest_length[k] +
            data.rho[k] * wrapAngleChange(c.shape, data.rest_cos_a[k], data.rest_sin_a[k]);
    c.dchi = c.pull.dot(data.tip_rate);
    cableForce(m, data, s, i);
  }
  return -1;
}


/// The error for cable i, whose geometry evaluateCables found missing at data.tip.
template <class Scalar>
std::domain_error impossibleCable(const Mechanism<Scalar>& m, const MechanismData<Scalar>& data, int i) {
  const std::size_t k = static_cast<std::size_t>(i);
  const Vector3<Scalar> D = data.tip - m.cables[k].anchor;
  return impossibleCable(m.name, i, Scalar(D.dot(data.frames[k].u)), Scalar(D[1]), Scalar(D.dot(data.frames[k].n)),
                         data.rho[k]);
}
}  // namespace detail

/// The cables' forces (M3, M4) at the drives of `s`, their geometry (the tip's) as the
/// last evaluation left it in `data`: what changes where only the drives move.
template <class Scalar>
void recomputeCableForces(const Mechanism<Scalar>& m, MechanismData<Scalar>& data, const StateRef<Scalar>& s) {
  data.cable_pull.setZero();
  for (int i = 0; i < data.layout.cables; ++i) detail::cableForce(m, data, s, i);
}

/// Evaluates the tip and every cable (M3, M4) at state `s` (positions then rates, as
/// MechanismLayout) and the cart's motion in `u`; results in `data`.
/// @throws std::domain_error for an impossible cable geometry, naming the cable and D.
template <class Scalar>
void computeCables(const Mechanism<Scalar>& m, MechanismData<Scalar>& data, const StateRef<Scalar>& s,
                   const MechanismInput<Scalar>& u) {
  const int i = detail::evaluateCables(m, data, s, u);
  if (i >= 0) throw detail::impossibleCable(m, data, i);
}

/// Whether every cable's geometry exists at state `s` with the cart at `cart` [m], so that
/// computeCables would not throw. Allocates nothing and throws nothing: the check of a
/// real-time caller (mechanism/controller.hpp).
template <class Scalar>
bool cablesReach(const Mechanism<Scalar>& m, const MechanismData<Scalar>& data, const StateRef<Scalar>& s,
                 const DynamicVector<Scalar>& cart) {
  const MechanismLayout& l = data.layout;
  Vector3<Scalar> tip = m.tip_rest;
  for (int j = 0; j < l.directions; ++j)
    tip += m.directions[static_cast<std::size_t>(j)].axis * (cart[j] + tipDeflection(l, s, j));
  for (int i = 0; i < l.cables; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const Vector3<Scalar> D = tip - m.cables[k].anchor;
    if (!cableGeometryExists(Scalar(D.dot(data.frames[k].u)), Scalar(D[1]), data.rho[k])) return false;
  }
  return true;
}

/// M1 for one mode: q'' = (W - c q' - k q - Gamma x'') / m [m/s^2], with W the tip force
/// along the mode's direction [N] and x'' the cart's acceleration.
template <class Scalar>
Scalar modeAcceleration(const StructureMode<Scalar>& mode, const Scalar& load, const Scalar& q, const Scalar& dq,
                        const Scalar& cart_acceleration) {
  return (load - mode.damping * dq - mode.stiffness * q - mode.participation * cart_acceleration) / mode.mass;
}

/// Drive i's friction torque bM phi' + tau_C tanh(phi'/v_C) [N m] (M2).
template <class Scalar>
Scalar driveFriction(const DriveSpec<Scalar>& d, const Scalar& rate) {
  using std::tanh;
  Scalar t = d.damping * rate;
  if (value(d.coulomb) > 0.0) t += d.coulomb * tanh(rate / d.coulomb_velocity);
  return t;
}

namespace detail {
/// M1, M2 into `ds` from the cables that evaluateCables left in `data` (position mode:
/// the servos' accelerations zero).
template <class Scalar>
void accelerations(const Mechanism<Scalar>& m, const MechanismData<Scalar>& data, const StateRef<Scalar>& s,
                   const MechanismInput<Scalar>& u, StateOut<Scalar> ds) {
  const MechanismLayout& l = data.layout;
  const int P = l.positions();
  for (int k = 0; k < P; ++k) ds[k] = s[P + k];
  for (int i = 0; i < l.cables; ++i) {
    if (u.drive_mode == DriveMode::position) {
      ds[l.rate(l.drive(i))] = Scalar(0);
      continue;
    }
    const DriveSpec<Scalar>& d = m.drives[static_cast<std::size_t>(i)];
    const CableSpec<Scalar>& c = m.cables[static_cast<std::size_t>(i)];
    const Scalar rate = s[l.rate(l.drive(i))];
    ds[l.rate(l.drive(i))] = (d.torque_constant * u.currents[i] -
                              Scalar(c.winding) * c.radius * data.cables[static_cast<std::size_t>(i)].force -
                              driveFriction(d, rate)) / d.inertia;
  }
  for (int j = 0; j < l.directions; ++j) {
    const Scalar load = data.cable_pull[j] + u.tip_force[j];
    for (int n = 0; n < l.modes; ++n) {
      const StructureMode<Scalar>& mode = m.directions[static_cast<std::size_t>(j)].modes[static_cast<std::size_t>(n)];
      const int q = l.mode(j, n);
      ds[l.rate(q)] = modeAcceleration(mode, load, s[q], s[l.rate(q)], u.cart_acceleration[j]);
    }
  }
}
}  // namespace detail

/// The state's time derivative (M1-M4) into `ds`; `data` holds the forces afterwards.
/// @throws std::domain_error for an impossible cable geometry.
template <class Scalar>
void mechanismRhs(const Mechanism<Scalar>& m, MechanismData<Scalar>& data, const StateRef<Scalar>& s,
                  const MechanismInput<Scalar>& u, StateOut<Scalar> ds) {
  computeCables(m, data, s, u);
  detail::accelerations(m, data, s, u, ds);
}

/// mechanismRhs for a real-time caller: allocates nothing and throws nothing.
/// @return false, `ds` untouched, where a cable's geometry does not exist (cablesReach)
template <class Scalar>
bool reachingMechanismRhs(const Mechanism<Scalar>& m, MechanismData<Scalar>& data, const StateRef<Scalar>& s,
                          const MechanismInput<Scalar>& u, StateOut<Scalar> ds) {
  if (detail::evaluateCables(m, data, s, u) >= 0) return false;
  detail::accelerations(m, data, s, u, ds);
  return true;
}

/// Between the cart's frame of MechanismLayout and the world frame, where the first mode
/// of each direction carries the cart's displacement, p_j1 = q_j1 + x_j and
/// p_j1' = q_j1' + x_j' (the frame the stand's models integrate in): adds sign times the
/// cart's motion (`cart` [m], `cart_rate` [m/s]) to v; +1 to the world, -1 back.
template <class Vector, class S>
void shiftCartFrame(const MechanismLayout& l, Vector&& v, const DynamicVector<S>& cart,
                    const DynamicVector<S>& cart_rate, double sign) {
  for (int j = 0; j < l.directions; ++j) {
    v[l.mode(j, 0)] += sign * cart[j];
    v[l.rate(l.mode(j, 0))] += sign * cart_rate[j];
  }
}

/// M1-M4 in the world frame (shiftCartFrame) at state p into d, the cart's motion in u;
/// `cart_frame` holds p in the cart's frame afterwards. Allocates nothing, throws nothing.
/// @return false, d untouched, where a cable's geometry does not exist
template <class S>
bool worldFrameRhs(const Mechanism<S>& m, MechanismData<S>& data, const StateRef<S>& p, const MechanismInput<S>& u,
                   DynamicVector<S>& cart_frame, StateOut<S> d) {
  const MechanismLayout& l = data.layout;
  copyEntries(cart_frame, p);
  shiftCartFrame(l, cart_frame, u.cart, u.cart_rate, -1);
  if (!reachingMechanismRhs(m, data, cart_frame, u, d)) return false;
  for (int j = 0; j < l.directions; ++j) {
    d[l.mode(j, 0)] += u.cart_rate[j];
    d[l.rate(l.mode(j, 0))] += u.cart_acceleration[j];
  }
  return true;
}

/// One classical RK4 step over h [s] of x' = f from x into `out`, the rate given as
/// rate(stage, at, d) -> bool (d = f at state `at`; stage 0, 1, 2 the step's start, middle
/// and end; false where f does not exist there); k is the workspace (four stage rates and
/// a stage state), each sized for the state. The stages combine as control/observer.hpp's
/// rk4 does.
/// @return false, `out` untouched, where a stage's rate does not exist
template <class S, class Rate>
bool rk4Step(const Rate& rate, const DynamicVector<S>& x, double h, DynamicVector<S> (&k)[5], DynamicVector<S>& out) {
  DynamicVector<S>& y = k[4];
  const auto along = [&](const DynamicVector<S>& d, double c) {  // y = x + c d
    for (Eigen::Index i = 0; i < x.size(); ++i) y[i] = x[i] + c * d[i];
  };
  if (!rate(0, x, k[0])) return false;
  along(k[0], h / 2);
  if (!rate(1, y, k[1])) return false;
  along(k[1], h / 2);
  if (!rate(1, y, k[2])) return false;
  along(k[2], h);
  if (!rate(2, y, k[3])) return false;
  for (Eigen::Index i = 0; i < x.size(); ++i)
    out[i] = x[i] + (h / 6) * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
  return true;
}

/// One RK4 step (rk4Step) of M1-M4 with the inputs u[0], u[1], u[2] at the step's start,
/// middle and end.
/// @return false, `out` untouched, where a stage's cables do not reach
template <class S>
bool mechanismRk4Step(const Mechanism<S>& m, MechanismData<S>& data, const MechanismInput<S> (&u)[3],
                      const DynamicVector<S>& x, double h, DynamicVector<S> (&k)[5], DynamicVector<S>& out) {
  const auto rate = [&](int stage, const DynamicVector<S>& at, DynamicVector<S>& d) {
    return reachingMechanismRhs(m, data, at, u[stage], d);
  };
  return rk4Step(rate, x, h, k, out);
}

}  // namespace cablestiff
