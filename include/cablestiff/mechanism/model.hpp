#pragma once
/// @file mechanism/model.hpp
/// The description of a cable-driven mechanism (docs/mechanisms.md, "Description"): a
/// flexible structure with M modal coordinates per lateral direction on a cart, a tip
/// moving in d lateral directions, N cables from drive pulleys to the tip pulley and N
/// drives. Everything else (state layout, dimensions, names, units) derives from it.
/// World frame: y up; the lateral directions are horizontal. SI units throughout.

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "cablestiff/parameters.hpp"
#include "cablestiff/scalar.hpp"

namespace cablestiff {

template <class Scalar>
using Vector3 = Eigen::Matrix<Scalar, 3, 1>;

/// One modal coordinate q_n of the structure in one direction, its shape normalised to 1
/// at the tip (docs/mechanisms.md, eq. M1):
///   m_n q_n'' + c_n q_n' + k_n q_n = F_tip - Gamma_n x''
template <class Scalar = double>
struct StructureMode {
  Scalar mass;           ///< modal mass at the tip m_n [kg]
  Scalar stiffness;      ///< modal stiffness k_n [N/m]
  Scalar damping;        ///< modal damping c_n [N s/m]
  Scalar participation;  ///< Gamma_n [kg]: how the cart's acceleration x'' drives the mode
};

/// One lateral direction of the tip (and of the cart's motion) with its modes.
template <class Scalar = double>
struct TipDirection {
  std::string name;                         ///< e.g. "x"; names the coordinates q_<name><n>
  Vector3<Scalar> axis;                     ///< unit vector, horizontal
  std::vector<StructureMode<Scalar>> modes;  ///< M >= 1 modes
};

/// One cable from a drive pulley to the tip pulley. Its pulley plane is vertical; the
/// planar wrap geometry of docs/mechanisms.md ("Cable geometry") is taken in it.
template <class Scalar = double>
struct CableSpec {
  Vector3<Scalar> anchor;  ///< centre of the drive pulley [m]
  Scalar radius;           ///< drive pulley radius r_i [m]
  /// Horizontal unit vector in the pulley plane pointing from the drive towards the tip;
  /// zero: the plane through the drive and the tip at rest.
  Vector3<Scalar> plane_axis = Vector3<Scalar>::Zero();
  /// +1: the cable stretches as the drive angle grows (the paper's cable 1), -1: it
  /// shortens (cable 2): xi_i = chi_i + winding r_i phi_i.
  int winding = 1;
  Scalar kL = Scalar(16432);  ///< stiffness, force per unit strain [N] (paper 2.1.2)
  Scalar bL = Scalar(131);    ///< damping [N s] (paper 2.1.2)
  CableLaw law = CableLaw::bilateral;
};

/// One servo drive, winding cable i.
template <class Scalar = double>
struct DriveSpec {
  Scalar inertia;          ///< rotor inertia I_i [kg m^2]
  Scalar torque_constant;  ///< kt_i [N m/A]
  Scalar damping;          ///< viscous damping bM_i [N m s]
  Scalar coulomb = Scalar(0);  ///< Coulomb friction torque tau_C [N m]: tau_C tanh(phi' / v_C)
  Scalar coulomb_velocity = Scalar(0.01);  ///< smoothing velocity v_C [rad/s]
  Scalar current_limit = Scalar(std::numeric_limits<double>::infinity());  ///< |i_i| limit [A]
};

/// A cable-driven mechanism. Generalised coordinates, in this order (MechanismLayout):
/// the drive angles phi_1..phi_N [rad], then per direction its modal coordinates
/// q_<dir>1..q_<dir>M [m]; the state is these and their rates. The tip pulley's centre
/// is at tip_rest + sum_j axis_j (x_j + sum_n q_jn), x_j the cart's displacement.
template <class Scalar = double>
struct Mechanism {
  std::string name;                         ///< names the mechanism in messages
  Vector3<Scalar> tip_rest;                 ///< tip pulley centre at rest [m]
  Scalar tip_radius;                        ///< tip pulley radius r [m]
  std::vector<TipDirection<Scalar>> directions;  ///< d >= 1 lateral directions
  std::vector<CableSpec<Scalar>> cables;    ///< N >= d + 1 cables
  std::vector<DriveSpec<Scalar>> drives;    ///< one per cable, same order

  int cableCount() const { return static_cast<int>(cables.size()); }
  int directionCount() const { return static_cast<int>(directions.size()); }
  /// Modal coordinates per direction (every direction has the same number).
  int modeCount() const { return directions.empty() ? 0 : static_cast<int>(directions[0].modes.size()); }

  /// The description with `f` applied to each constant (names, windings and laws kept).
  template <class Other, class F>
  Mechanism<Other> map(F&& f) const {
    auto v3 = [&](const Vector3<Scalar>& v) { return Vector3<Other>(f(v[0]), f(v[1]), f(v[2])); };
    Mechanism<Other> o;
    o.name = name;
    o.tip_rest = v3(tip_rest);
    o.tip_radius = f(tip_radius);
    for (const auto& d : directions) {
      TipDirection<Other> od{d.name, v3(d.axis), {}};
      for (const auto& m : d.modes)
        od.modes.push_back({f(m.mass), f(m.stiffness), f(m.damping), f(m.participation)});
      o.directions.push_back(std::move(od));
    }
    for (const auto& c : cables)
      o.cables.push_back({v3(c.anchor), f(c.radius), v3(c.plane_axis), c.winding, f(c.kL), f(c.bL), c.law});
    for (const auto& d : drives)
      o.drives.push_back({f(d.inertia), f(d.torque_constant), f(d.damping), f(d.coulomb),
                          f(d.coulomb_velocity), f(d.current_limit)});
    return o;
  }

  /// The same values in another scalar type (zero derivatives for an AD type).
  template <class Other>
  Mechanism<Other> cast() const {
    return map<Other>([](const Scalar& v) { return Other(value(v)); });
  }
};

/// Where each coordinate sits in a mechanism's state, and its name and unit.
struct MechanismLayout {
  int cables = 0, directions = 0, modes = 0;

  template <class Scalar>
  explicit MechanismLayout(const Mechanism<Scalar>& m)
      : cables(m.cableCount()), directions(m.directionCount()), modes(m.modeCount()) {}

  int positions() const { return cables + directions * modes; }  ///< N + d M
  int states() const { return 2 * positions(); }
  int drive(int i) const { return i; }  ///< phi_i, i in [0, N)
  int mode(int j, int n) const { return cables + j * modes + n; }  ///< q_jn
  int rate(int position) const { return positions() + position; }  ///< its time derivative
};

/// The tip's deflection in direction j of state `s`, w_j = sum_n q_jn [m] (M1), or with
/// `rate` its rate w_j' [m/s]; the tip is at the cart's position plus it.
template <class State>
auto tipDeflection(const MechanismLayout& l, const State& s, int j, bool rate = false) {
  std::decay_t<decltype(s[0])> w(0);
  for (int n = 0; n < l.modes; ++n) w += s[rate ? l.rate(l.mode(j, n)) : l.mode(j, n)];
  return w;
}

/// Name and unit of state entry `k` (e.g. "phi1" [rad], "q_x1" [m], "dq_z2" [m/s]).
template <class Scalar>
std::string stateName(const Mechanism<Scalar>& m, int k) {
  const MechanismLayout l(m);
  const bool rate = k >= l.positions();
  const int p = rate ? k - l.positions() : k;
  std::ostringstream os;
  if (rate) os << 'd';
  if (p < l.cables)
    os << "phi" << p + 1;
  else
    os << "q_" << m.directions[(p - l.cables) / l.modes].name << (p - l.cables) % l.modes + 1;
  return os.str();
}

template <class Scalar>
std::string stateUnit(const Mechanism<Scalar>& m, int k) {
  const MechanismLayout l(m);
  const bool rate = k >= l.positions();
  const bool angle = (rate ? k - l.positions() : k) < l.cables;
  return angle ? (rate ? "rad/s" : "rad") : (rate ? "m/s" : "m");
}

namespace detail {

/// Throws std::invalid_argument "mechanism '<name>': <part> <what> must be <rule>, got <v>".
[[noreturn]] inline void throwInvalidPart(const std::string& mechanism, const std::string& part,
                                          const char* what, const char* rule, double got) {
  std::ostringstream os;
  os << "cablestiff: mechanism '" << mechanism << "': " << part << " " << what << " must be "
     << rule << ", got " << got;
  throw std::invalid_argument(os.str());
}

inline std::string partName(const char* kind, int index) {
  return std::string(kind) + " " + std::to_string(index + 1);
}

inline void requirePartFinite(const std::string& m, const std::string& part, const char* what, double v) {
  if (!std::isfinite(v)) throwInvalidPart(m, part, what, "finite", v);
}
inline void requirePartPositive(const std::string& m, const std::string& part, const char* what, double v) {
  requirePartFinite(m, part, what, v);
  if (!(v > 0.0)) throwInvalidPart(m, part, what, "> 0", v);
}
inline void requirePartNonNegative(const std::string& m, const std::string& part, const char* what, double v) {
  requirePartFinite(m, part, what, v);
  if (!(v >= 0.0)) throwInvalidPart(m, part, what, ">= 0", v);
}

template <class Scalar>
Eigen::Vector3d values(const Vector3<Scalar>& v) {
  return {value(v[0]), value(v[1]), value(v[2])};
}

inline std::string formatPoint(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << "(" << v[0] << ", " << v[1] << ", " << v[2] << ") m";
  return os.str();
}

}  // namespace detail

/// The pulley plane's horizontal axis u_i of cable i [unit vector]: its own, or the
/// horizontal direction from the drive towards the tip at rest.
template <class Scalar>
Vector3<Scalar> planeAxis(const Mechanism<Scalar>& m, int i) {
  using std::sqrt;
  const CableSpec<Scalar>& c = m.cables[static_cast<std::size_t>(i)];
  if (value(c.plane_axis.squaredNorm()) > 0.0) return c.plane_axis;
  Vector3<Scalar> u = m.tip_rest - c.anchor;
  u[1] = Scalar(0);
  return u / sqrt(u.squaredNorm());
}

/// Checks that a description is a mechanism the equations can take.
/// @throws std::invalid_argument naming the part (direction, mode, cable, drive) and the
///   offending value: d < 1; M < 1 or unequal across directions; an axis that is not a
///   horizontal unit vector or not orthogonal to the others; a non-positive modal mass or
///   stiffness, negative damping; fewer than d + 1 cables or a drive count other than N;
///   coincident anchors; a pulley radius, kL or inertia <= 0; a winding other than +-1;
///   a cable whose free length at rest is not positive or whose drive is not behind it
///   along its plane axis.
template <class Scalar>
void validate(const Mechanism<Scalar>& m) {
  using namespace detail;
  const std::string& n = m.name;
  for (int k = 0; k < 3; ++k) requirePartFinite(n, "tip", "rest position [m]", value(m.tip_rest[k]));
  requirePartPositive(n, "tip", "pulley radius r [m]", value(m.tip_radius));
  const int d = m.directionCount();
  if (d < 1) throwInvalidPart(n, "tip", "direction count d", ">= 1", d);
  for (int j = 0; j < d; ++j) {
    const auto& dir = m.directions[static_cast<std::size_t>(j)];
    const std::string part = "direction '" + dir.name + "'";
    const Eigen::Vector3d a = values(dir.axis);
    if (!a.allFinite() || std::abs(a.norm() - 1.0) > 1e-12)
      throwInvalidPart(n, part, "axis length", "1 (a unit vector)", a.norm());
    if (std::abs(a[1]) > 1e-12) throwInvalidPart(n, part, "axis y component (the axis is horizontal)", "0", a[1]);
    for (int o = 0; o < j; ++o) {
      const double c = a.dot(values(m.directions[static_cast<std::size_t>(o)].axis));
      if (std::abs(c) > 1e-12)
        throwInvalidPart(n, part, ("axis . axis of direction '" + m.directions[static_cast<std::size_t>(o)].name + "'").c_str(), "0", c);
    }
    const int M = static_cast<int>(dir.modes.size());
    if (M < 1) throwInvalidPart(n, part, "mode count M", ">= 1", M);
    if (M != m.modeCount()) throwInvalidPart(n, part, "mode count M (as the first direction's)", "equal", M);
    for (int k = 0; k < M; ++k) {
      const auto& mode = dir.modes[static_cast<std::size_t>(k)];
      const std::string mp = "mode q_" + dir.name + std::to_string(k + 1);
      requirePartPositive(n, mp, "modal mass [kg]", value(mode.mass));
      requirePartPositive(n, mp, "modal stiffness [N/m]", value(mode.stiffness));
      requirePartNonNegative(n, mp, "modal damping [N s/m]", value(mode.damping));
      requirePartFinite(n, mp, "participation Gamma [kg]", value(mode.participation));
    }
  }
  const int N = m.cableCount();
  if (N < d + 1) {
    std::ostringstream os;
    os << "cablestiff: mechanism '" << n << "': " << N << " cables cannot hold a tip in " << d
       << " direction(s): at least d + 1 = " << d + 1 << " are needed";
    throw std::invalid_argument(os.str());
  }
  if (static_cast<int>(m.drives.size()) != N)
    throwInvalidPart(n, "drives", "count (one per cable)", ("= " + std::to_string(N)).c_str(),
                     static_cast<double>(m.drives.size()));
  for (int i = 0; i < N; ++i) {
    const auto& c = m.cables[static_cast<std::size_t>(i)];
    const std::string part = partName("cable", i);
    for (int k = 0; k < 3; ++k) requirePartFinite(n, part, "anchor [m]", value(c.anchor[k]));
    for (int o = 0; o < i; ++o)
      if ((values(c.anchor) - values(m.cables[static_cast<std::size_t>(o)].anchor)).norm() < 1e-9) {
        std::ostringstream os;
        os << "cablestiff: mechanism '" << n << "': cables " << o + 1 << " and " << i + 1
           << " have coincident anchors at " << formatPoint(values(c.anchor));
        throw std::invalid_argument(os.str());
      }
    requirePartPositive(n, part, "pulley radius [m]", value(c.radius));
    requirePartPositive(n, part, "stiffness kL [N]", value(c.kL));
    requirePartNonNegative(n, part, "damping bL [N s]", value(c.bL));
    if (c.winding != 1 && c.winding != -1) throwInvalidPart(n, part, "winding", "+1 or -1", c.winding);
    const Eigen::Vector3d u0 = values(c.plane_axis);
    if (!u0.allFinite()) throwInvalidPart(n, part, "plane axis", "finite", u0.norm());
    if (u0.squaredNorm() > 0.0 && (std::abs(u0.norm() - 1.0) > 1e-12 || std::abs(u0[1]) > 1e-12))
      throwInvalidPart(n, part, "plane axis length (a horizontal unit vector)", "1", u0.norm());
    Eigen::Vector3d D = values(m.tip_rest) - values(c.anchor);
    Eigen::Vector3d flat(D[0], 0.0, D[2]);
    if (u0.squaredNorm() == 0.0 && !(flat.norm() > 1e-9))
      throwInvalidPart(n, part, "horizontal distance from drive to tip at rest [m]", "> 0", flat.norm());
    const Eigen::Vector3d u = values(planeAxis(m, i));
    const double h = D.dot(u), v = D[1], rho = value(c.radius) - value(m.tip_radius);
    if (!(h > 0.0)) throwInvalidPart(n, part, "distance from drive to tip along its plane axis [m]", "> 0", h);
    const double L2 = h * h + v * v - rho * rho;
    if (!(L2 > 0.0)) throwInvalidPart(n, part, "free length squared at rest L^2 [m^2]", "> 0", L2);
  }
  for (int i = 0; i < N; ++i) {
    const auto& dr = m.drives[static_cast<std::size_t>(i)];
    const std::string part = partName("drive", i);
    requirePartPositive(n, part, "rotor inertia [kg m^2]", value(dr.inertia));
    requirePartPositive(n, part, "torque constant [N m/A]", value(dr.torque_constant));
    requirePartNonNegative(n, part, "viscous damping [N m s]", value(dr.damping));
    requirePartNonNegative(n, part, "Coulomb torque [N m]", value(dr.coulomb));
    requirePartPositive(n, part, "Coulomb smoothing velocity [rad/s]", value(dr.coulomb_velocity));
    if (!(value(dr.current_limit) > 0.0)) throwInvalidPart(n, part, "current limit [A]", "> 0", value(dr.current_limit));
  }
}

}  // namespace cablestiff
