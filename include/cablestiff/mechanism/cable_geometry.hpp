#pragma once
/// @file mechanism/cable_geometry.hpp
/// One cable's geometry in 3-D (docs/mechanisms.md, "Cable geometry"): the vector D from
/// the drive pulley's centre to the tip pulley's centre in the pulley plane's frame
/// (h along the plane axis u, v up, w out of the plane), the free length
///   L = sqrt(h^2 + v^2 + w^2 - rho^2),  rho = r_i - r,
/// and the stretch from the tip's motion chi = L - L0 + rho (a - a0), with the planar
/// wrap angle a = atan(v/h) + atan(rho/Lp), Lp = sqrt(h^2 + v^2 - rho^2) (the paper's
/// eq. 4 with the corrected wrap term when w = 0), its gradient and its Hessian. The
/// angle is carried as its cosine and sine, formed without trigonometry, and a - a0 as
/// one half-angle atan (wrapAngleChange), as the stand's cable.hpp does.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "cablestiff/mechanism/model.hpp"

namespace cablestiff {

/// The pulley plane's frame of cable i: u (horizontal, in the plane, towards the tip),
/// up = (0, 1, 0), and the normal n = u x up.
template <class Scalar>
struct PulleyFrame {
  Vector3<Scalar> u, n;
};

template <class Scalar>
PulleyFrame<Scalar> pulleyFrame(const Mechanism<Scalar>& m, int i) {
  const Vector3<Scalar> u = planeAxis(m, i);
  return {u, Vector3<Scalar>(-u[2], Scalar(0), u[0])};
}

/// The geometry at one tip position, in the pulley frame.
template <class Scalar>
struct CableShape {
  Scalar h, v, w;        ///< components of D [m]
  Scalar L, inv_L;       ///< free length [m] and its reciprocal [1/m]
  Scalar Lp;             ///< free length in the plane [m]
  Scalar cos_a, sin_a;   ///< cosine and sine of the wrap angle a [-]
  Scalar g_h, g_v, g_w;  ///< gradient of chi = L + rho a along (u, up, n) [-]
};

/// Whether the planar geometry exists for D = (h, v, w) and rho = r_i - r: h > 0 and
/// h^2 + v^2 - rho^2 > 0 (false for a value that is not a number).
template <class Scalar>
bool cableGeometryExists(const Scalar& h, const Scalar& v, const Scalar& rho) {
  return value(h) > 0.0 && value(h * h + v * v - rho * rho) > 0.0;
}

namespace detail {
/// The error of an impossible geometry, naming the mechanism, the cable (0-based `cable`
/// printed 1-based) and D.
template <class Scalar>
std::domain_error impossibleCable(const std::string& mechanism, int cable, const Scalar& h, const Scalar& v,
                                  const Scalar& w, const Scalar& rho) {
  std::ostringstream os;
  os << "cablestiff: mechanism '" << mechanism << "': impossible cable " << cable + 1 << " geometry: (h, v, w) = ("
     << value(h) << ", " << value(v) << ", " << value(w) << ") m in its pulley frame, h and h^2 + v^2 - rho^2 = "
     << value(h * h + v * v - rho * rho) << " m^2 must be > 0";
  return std::domain_error(os.str());
}
}  // namespace detail

/// The shape for D = (h, v, w) and rho = r_i - r, where cableGeometryExists(h, v, rho).
/// With h, Lp > 0 the two angles of a have (cos, sin) = (h, v)/s and (Lp, rho)/s,
/// s^2 = h^2 + v^2 = Lp^2 + rho^2, so cos a = (h Lp - v rho)/s^2, sin a = (v Lp + h rho)/s^2.
template <class Scalar>
EIGEN_ALWAYS_INLINE CableShape<Scalar> cableShape(const Scalar& h, const Scalar& v, const Scalar& w, const Scalar& rho) {
  using std::sqrt;
  const Scalar s2 = h * h + v * v;
  const Scalar inv_s2 = Scalar(1) / s2;
  CableShape<Scalar> c;
  c.h = h, c.v = v, c.w = w;
  c.Lp = sqrt(s2 - rho * rho);
  c.L = sqrt(s2 - rho * rho + w * w);
  c.cos_a = (h * c.Lp - v * rho) * inv_s2;
  c.sin_a = (v * c.Lp + h * rho) * inv_s2;
  // d a/dh = -v/s2 - rho h/(s2 Lp), d a/dv = h/s2 - rho v/(s2 Lp).
  c.inv_L = Scalar(1) / c.L;
  const Scalar k = rho * inv_s2 / c.Lp;
  c.g_h = h * c.inv_L + rho * (-v * inv_s2 - k * h);
  c.g_v = v * c.inv_L + rho * (h * inv_s2 - k * v);
  c.g_w = w * c.inv_L;
  return c;
}

/// a - a0 [rad] of the shape c from the rest's (cos a0, sin a0): the unit vector of
/// a - a0, in (-pi, pi), gives it as 2 atan(sin / (1 + cos)), one atan.
template <class Scalar>
Scalar wrapAngleChange(const CableShape<Scalar>& c, const Scalar& cos_a0, const Scalar& sin_a0) {
  using std::atan;
  return Scalar(2) * atan((c.sin_a * cos_a0 - c.cos_a * sin_a0) / (1 + c.cos_a * cos_a0 + c.sin_a * sin_a0));
}

/// Hessian of chi = L + rho a with respect to (h, v, w) [1/m]:
///   L part (I - d d^T / L^2) / L, d = (h, v, w);
///   atan(v/h) part [[2hv, v^2 - h^2], [v^2 - h^2, -2hv]] / s^4, s^2 = h^2 + v^2;
///   atan(rho/Lp) = B(s^2) part 2 B' I + 4 B'' x x^T, x = (h, v),
///   B' = -rho / (2 s^2 Lp), B'' = rho (2 Lp^2 + s^2) / (4 s^4 Lp^3).
template <class Scalar>
Eigen::Matrix<Scalar, 3, 3> cableShapeHessian(const CableShape<Scalar>& c, const Scalar& rho) {
  const Vector3<Scalar> d(c.h, c.v, c.w);
  Eigen::Matrix<Scalar, 3, 3> H = (Eigen::Matrix<Scalar, 3, 3>::Identity() - d * d.transpose() / (c.L * c.L)) / c.L;
  const Scalar s2 = c.h * c.h + c.v * c.v, s4 = s2 * s2;
  const Scalar B1 = -rho / (Scalar(2) * s2 * c.Lp);
  const Scalar B2 = rho * (Scalar(2) * c.Lp * c.Lp + s2) / (Scalar(4) * s4 * c.Lp * c.Lp * c.Lp);
  Eigen::Matrix<Scalar, 2, 2> Ha;
  Ha << Scalar(2) * c.h * c.v / s4, (c.v * c.v - c.h * c.h) / s4, (c.v * c.v - c.h * c.h) / s4,
      Scalar(-2) * c.h * c.v / s4;
  const Eigen::Matrix<Scalar, 2, 1> x(c.h, c.v);
  Ha += Scalar(2) * B1 * Eigen::Matrix<Scalar, 2, 2>::Identity() + Scalar(4) * B2 * x * x.transpose();
  H.template topLeftCorner<2, 2>() += rho * Ha;
  return H;
}

/// R = [u, up, n]: pulley-frame components to world components.
template <class Scalar>
Eigen::Matrix<Scalar, 3, 3> pulleyRotation(const PulleyFrame<Scalar>& f) {
  Eigen::Matrix<Scalar, 3, 3> R;
  R.col(0) = f.u;
  R.col(1) = Vector3<Scalar>(Scalar(0), Scalar(1), Scalar(0));
  R.col(2) = f.n;
  return R;
}

/// The same Hessian with respect to the tip's position P in the world frame [1/m]:
/// R H R^T.
template <class Scalar>
Eigen::Matrix<Scalar, 3, 3> cableHessian(const PulleyFrame<Scalar>& f, const CableShape<Scalar>& c, const Scalar& rho) {
  const Eigen::Matrix<Scalar, 3, 3> R = pulleyRotation(f);
  return R * cableShapeHessian(c, rho) * R.transpose();
}

/// cableHessian(f, c, rho) x without forming it: R (H z), z = R^T x, the parts of
/// cableShapeHessian applied to z one by one (two divisions where forming H takes ten;
/// the controller's step needs H times the tip's velocity) [1/m times x's unit].
template <class Scalar>
Vector3<Scalar> cableHessianTimes(const PulleyFrame<Scalar>& f, const CableShape<Scalar>& c, const Scalar& rho,
                                  const Vector3<Scalar>& x) {
  const Scalar z0 = f.u.dot(x), z1 = x[1], z2 = f.n.dot(x);
  // L part: (z - d (d . z) / L^2) / L.
  const Scalar t = (c.h * z0 + c.v * z1 + c.w * z2) * c.inv_L * c.inv_L;
  Scalar y0 = (z0 - c.h * t) * c.inv_L, y1 = (z1 - c.v * t) * c.inv_L;
  const Scalar y2 = (z2 - c.w * t) * c.inv_L;
  // rho times the angle's parts in the plane, x2 = (h, v).
  const Scalar s2 = c.h * c.h + c.v * c.v, inv_s2 = Scalar(1) / s2, inv_s4 = inv_s2 * inv_s2;
  const Scalar inv_Lp = Scalar(1) / c.Lp;
  const Scalar B1 = Scalar(-0.5) * rho * inv_s2 * inv_Lp;
  const Scalar B2 = Scalar(0.25) * rho * (Scalar(2) * c.Lp * c.Lp + s2) * inv_s4 * inv_Lp * inv_Lp * inv_Lp;
  const Scalar a = Scalar(2) * c.h * c.v * inv_s4, b = (c.v * c.v - c.h * c.h) * inv_s4;
  const Scalar xz = Scalar(4) * B2 * (c.h * z0 + c.v * z1);
  y0 += rho * (a * z0 + b * z1 + Scalar(2) * B1 * z0 + c.h * xz);
  y1 += rho * (b * z0 - a * z1 + Scalar(2) * B1 * z1 + c.v * xz);
  Vector3<Scalar> out = f.u * y0 + f.n * y2;
  out[1] += y1;
  return out;
}

}  // namespace cablestiff
