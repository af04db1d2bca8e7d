#pragma once
/// @file cable.hpp
/// Cable kinematics and forces (paper eqs. 2-5 with the corrected wrap term of
/// docs/model.md), the beam spring-damper and the drive torques (paper eq. 6).

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "cablestiff/parameters.hpp"

namespace cablestiff {

/// The two cables; cable i runs from the tip pulley to drive i.
enum class Cable {
  left = 1,   ///< cable 1, drive 1 at (-dx1, y1): pulls the tip towards -x
  right = 2,  ///< cable 2, drive 2 at (dx2, y2): pulls the tip towards +x
};

/// Free length and angle of a cable at one tip position (eq. 4).
template <class Scalar>
struct CableGeometry {
  Scalar L;      ///< free cable length L_i [m]
  Scalar a;      ///< cable angle alpha_i, measured from the x axis [rad]
  Scalar cos_a;  ///< cos alpha_i (algebraic, see cableGeometry)
  Scalar sin_a;  ///< sin alpha_i
};

/// Everything about one cable at one instant.
template <class Scalar>
struct CableState {
  Scalar L;             ///< free length [m] (eq. 4)
  Scalar cos_a, sin_a;  ///< direction of the cable, alpha_i from the x axis (the angle itself: cableGeometry)
  Scalar dL, da;        ///< time derivatives of L_i and alpha_i [m/s], [rad/s]
  Scalar chi, dchi; ///< stretch from the tip motion alone, chi_i = L_i - L_i0 + (r_i - r)(a_i - a_i0) [m], and its rate
  Scalar xi, dxi;   ///< extension xi_i = chi_i +- r_i phi_i (eq. 3 corrected) [m] and its rate (eq. 5) [m/s]
  Scalar force;     ///< cable force F_i after the cable law (eq. 2) [N]
};

namespace detail {

/// Per-cable constants in one form: horizontal distance h = dx_i + s x_n, vertical offset
/// v = yn - y_i, radius difference c = r_i - r, drive sign s (+1 cable 1, -1 cable 2:
/// cable 1 lengthens as the tip moves to +x and as phi1 grows; cable 2 shortens).
template <class Scalar>
struct CableConstants {
  Scalar dx, v, c, ri;
  double s;
};

template <class Scalar>
CableConstants<Scalar> cableConstants(const Parameters<Scalar>& p, Cable cable) {
  if (cable == Cable::left) return {p.dx1, p.yn - p.y1, p.r1 - p.r, p.r1, 1.0};
  return {p.dx2, p.yn - p.y2, p.r2 - p.r, p.r2, -1.0};
}

/// cos and sin of a = atan(v/h) + atan(c/L) without trigonometry: with h, L > 0 the two
/// angles have (cos, sin) = (h, v)/R and (L, c)/R, R^2 = h^2 + v^2 = L^2 + c^2, so
/// cos a = (h L - v c)/R^2 and sin a = (v L + h c)/R^2.
template <class Scalar>
std::pair<Scalar, Scalar> cableDirection(const Scalar& h, const Scalar& v, const Scalar& c, const Scalar& L) {
  const Scalar inv_R2 = Scalar(1) / (h * h + v * v);
  return {(h * L - v * c) * inv_R2, (v * L + h * c) * inv_R2};
}

/// Free length and direction of a cable (eq. 4), without the angle itself.
template <class Scalar>
struct CableFrame {
  Scalar h;            ///< horizontal distance from the tip pulley to drive i [m]
  Scalar L;            ///< free length [m]
  Scalar cos_a, sin_a;
};

/// The horizontal distance h to the drive and L^2 = h^2 + v^2 - c^2 at tip position xn,
/// from the cable's constants q; the cable's geometry exists where both are positive.
template <class Constants, class Scalar>
std::pair<Scalar, Scalar> cableSquares(const Constants& q, const Scalar& xn) {
  const Scalar h = q.dx + q.s * xn;
  return {h, h * h + q.v * q.v - q.c * q.c};
}

/// L_i = sqrt(h^2 + v^2 - c^2), the direction by cableDirection.
/// @throws std::domain_error when the tip is at or beyond drive i (h <= 0) or L_i^2 <= 0.
template <class Scalar>
CableFrame<Scalar> cableFrame(const Parameters<Scalar>& p, Cable cable, const Scalar& xn) {
  using std::sqrt;
  const auto q = cableConstants(p, cable);
  const auto [h, L2] = cableSquares(q, xn);
  if (!(value(h) > 0.0) || !(value(L2) > 0.0)) {
    std::ostringstream os;
    os << "cablestiff: impossible cable " << static_cast<int>(cable)
       << " geometry at tip position x_n = " << value(xn) << " m (horizontal distance "
       << value(h) << " m, L^2 = " << value(L2) << " m^2)";
    throw std::domain_error(os.str());
  }
  const Scalar L = sqrt(L2);
  const auto [ca, sa] = cableDirection(h, q.v, q.c, L);
  return {h, L, ca, sa};
}
}  // namespace detail

/// Whether both cables' geometry exists with the tip at x_n [m] (between the drives,
/// L_i^2 > 0): where the model's laws can be evaluated without a domain_error.
inline bool cableGeometryExists(const Parameters<double>& p, double xn) {
  for (Cable c : {Cable::left, Cable::right}) {
    const auto [h, L2] = detail::cableSquares(detail::cableConstants(p, c), xn);
    if (!(h > 0.0) || !(L2 > 0.0)) return false;
  }
  return true;
}

/// Eq. 4: L_i = sqrt(h^2 + v^2 - c^2), a_i = atan(v/h) + atan(c/L_i), with
/// h = x_n + dx1 (cable 1) or dx2 - x_n (cable 2), v = yn - y_i, c = r_i - r.
/// @param xn tip position x_n [m]
/// @throws std::domain_error when the tip is at or beyond drive i (h <= 0) or L_i^2 <= 0.
template <class Scalar>
CableGeometry<Scalar> cableGeometry(const Parameters<Scalar>& p, Cable cable, const Scalar& xn) {
  using std::atan2;
  const detail::CableFrame<Scalar> g = detail::cableFrame(p, cable, xn);
  // a in (-pi, pi): both angles lie in (-pi/2, pi/2) for h, L > 0.
  return {g.L, Scalar(atan2(g.sin_a, g.cos_a)), g.cos_a, g.sin_a};
}

/// The elastic force of eq. 2, F_i = (kL/L_i) xi_i + (bL/L_i) xi_i' [N], whatever the
/// cable law: negative where a tension-only cable is slack (the root function of the
/// slack events).
template <class Scalar>
Scalar elasticForce(const Parameters<Scalar>& p, const Scalar& L, const Scalar& xi, const Scalar& dxi) {
  return (p.kL * xi + p.bL * dxi) / L;
}

/// Cable force of eq. 2 under the cable law (tension-only: max(0, F_i)).
template <class Scalar>
Scalar cableForce(const Parameters<Scalar>& p, const Scalar& L, const Scalar& xi,
                  const Scalar& dxi) {
  const Scalar F = elasticForce(p, L, xi, dxi);
  if (p.cable_law == CableLaw::tensionOnly && value(F) < 0.0) return Scalar(0);
  return F;
}

/// Kinematics and force of one cable (eqs. 2-5, corrected wrap term (r_i - r): docs/model.md).
/// @param xn, dxn   tip position [m] and velocity [m/s]
/// @param phi, dphi drive i's angle [rad] and rate [rad/s]
/// @throws std::domain_error for an impossible geometry (see cableGeometry).
template <class Scalar>
CableState<Scalar> cableState(const Parameters<Scalar>& p, Cable cable, const Scalar& xn,
                              const Scalar& dxn, const Scalar& phi, const Scalar& dphi) {
  using std::atan;
  using std::sqrt;
  const auto q = detail::cableConstants(p, cable);
  const detail::CableFrame<Scalar> g = detail::cableFrame(p, cable, xn);
  // The rest geometry (x_n = 0; validate() guarantees L_i0^2 > 0), without its angle.
  // The one trigonometric call: for the unit vector (cos, sin) of a - a0 in (-pi, pi),
  // a - a0 = 2 atan(sin / (1 + cos)) (the half-angle form: one atan costs less than
  // atan2; docs/performance.md).
  const Scalar L0 = sqrt(q.dx * q.dx + q.v * q.v - q.c * q.c);
  const auto [ca0, sa0] = detail::cableDirection(q.dx, q.v, q.c, L0);
  const Scalar da0 = Scalar(2) * atan((g.sin_a * ca0 - g.cos_a * sa0) / (1 + g.cos_a * ca0 + g.sin_a * sa0));
  const Scalar dh = q.s * dxn;
  CableState<Scalar> c;
  c.L = g.L;
  c.cos_a = g.cos_a;
  c.sin_a = g.sin_a;
  c.dL = g.h * dh / g.L;
  // d/dt atan(v/h) = -v h' / (h^2 + v^2); d/dt atan(c/L) = -c L' / (L^2 + c^2);
  // both denominators equal h^2 + v^2.
  const Scalar D = g.h * g.h + q.v * q.v;
  c.da = -(q.v * dh + q.c * c.dL) / D;
  c.chi = g.L - L0 + q.c * da0;
  c.dchi = c.dL + q.c * c.da;
  c.xi = c.chi + q.s * q.ri * phi;
  c.dxi = c.dchi + q.s * q.ri * dphi;
  c.force = cableForce(p, c.L, c.xi, c.dxi);
  return c;
}

/// Beam spring-damper force of eq. 2, F = k (x_n - x) + b (x_n' - x') [N].
template <class Scalar>
Scalar beamForce(const Parameters<Scalar>& p, const Scalar& xn, const Scalar& dxn,
                 const Scalar& x, const Scalar& dx) {
  return p.k * (xn - x) + p.b * (dxn - dx);
}

/// Drive torque of eq. 6, M_i = kt_i i_i [N m] from the armature current [A].
template <class Scalar>
Scalar driveTorque(const Parameters<Scalar>& p, Cable drive, const Scalar& current) {
  return (drive == Cable::left ? p.kt1 : p.kt2) * current;
}

}  // namespace cablestiff
