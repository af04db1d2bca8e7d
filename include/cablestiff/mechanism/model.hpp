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

#include "cablestiff/control/drive_mode.hpp"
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

/// Where each coordinate sits in a mechanism's state, and the sizes of its loops. Known at
/// compile time where the counts are (a preset's layout, e.g. paperStandLayout), it gives
/// the fixed-size loops' template arguments: MechanismLoop<l.plantStates(mode),
/// l.filters(), ...>.
struct MechanismLayout {
  int cables = 0, directions = 0, modes = 0;

  /// N cables, d directions, M modes per direction.
  constexpr MechanismLayout(int N, int d, int M) : cables(N), directions(d), modes(M) {}
  template <class Scalar>
  explicit MechanismLayout(const Mechanism<Scalar>& m)
      : cables(m.cableCount()), directions(m.directionCount()), modes(m.modeCount()) {}

  constexpr int positions() const { return cables + directions * modes; }  ///< N + d M
  constexpr int states() const { return 2 * positions(); }
  constexpr int drive(int i) const { return i; }  ///< phi_i, i in [0, N)
  constexpr int mode(int j, int n) const { return cables + j * modes + n; }  ///< q_jn
  constexpr int rate(int position) const { return positions() + position; }  ///< its time derivative

  /// The states a drive mode's plant integrates (integratedStates): all 2 (N + d M) in
  /// torque mode, the structure's 2 d M in position mode.
  constexpr int plantStates(DriveMode m) const { return m == DriveMode::torque ? states() : 2 * directions * modes; }
  /// The cascade's filters: N drive angles and d integrals.
  constexpr int filters() const { return cables + directions; }
  /// A continuous observer's estimate: the plant's states, and d tip forces where it
  /// estimates them.
  constexpr int estimate(DriveMode m, bool tip_force) const {
    return plantStates(m) + (tip_force ? directions : 0);
  }
  constexpr bool operator==(const MechanismLayout& o) const {
    return cables == o.cables && directions == o.directions && modes == o.modes;
  }
  constexpr bool operator!=(const MechanismLayout& o) const { return !(*this == o); }
};

/// The entries of MechanismLayout that a drive mode's equations integrate: torque mode all
/// of them; position mode the structure's positions, then their rates (the servos' are
/// their commands). What a sampled observer estimates and a continuous loop integrates.
inline Eigen::VectorXi integratedStates(const MechanismLayout& l, DriveMode mode) {
  const int first = mode == DriveMode::torque ? 0 : l.cables, count = l.plantStates(mode) / 2;
  Eigen::VectorXi k(2 * count);
  for (int p = 0; p < count; ++p) {
    k[p] = first + p;
    k[count + p] = l.rate(first + p);
  }
  return k;
}

/// Position mode: the drive entries of state x at the servos' angles [rad] and rates
/// [rad/s] (N entries each, vectors or expressions).
template <class Angles, class Rates, class State>
void placeServos(const MechanismLayout& l, const Angles& angles, const Rates& rates, State&& x) {
  for (int i = 0; i < l.cables; ++i) {
    x[l.drive(i)] = angles[i];
    x[l.rate(l.drive(i))] = rates[i];
  }
}

/// The tip's deflection in direction j of state `s`, w_j = sum_n q_jn [m] (M1), or with
/// `rate` its rate w_j' [m/s]; the tip is at the cart's position plus it.
template <class State>
auto tipDeflection(const MechanismLayout& l, const State& s, int j, bool rate = false) {
  std::decay_t<decltype(s[0])> w(0);
  for (int n = 0; n < l.modes; ++n) w += s[rate ? l.rate(l.mode(j, n)) : l.mode(j, n)];
  return w;
}

/// What a stand measures of state `s`: the drive angles, then the TCP's deflection along
/// each direction, into y (N + d entries) [rad, m]; in position mode the deflections
/// alone (d entries: the drives are the commanded servos').
template <class State, class Out>
void measuredOutputs(const MechanismLayout& l, const State& s, Out&& y, DriveMode mode) {
  const int first = mode == DriveMode::torque ? l.cables : 0;
  for (int i = 0; i < first; ++i) y[i] = s[l.drive(i)];
  for (int j = 0; j < l.directions; ++j) y[first + j] = tipDeflection(l, s, j);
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

}  // namespace cablestiff
