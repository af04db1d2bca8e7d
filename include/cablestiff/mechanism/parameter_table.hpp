#pragma once
/// @file mechanism/parameter_table.hpp
/// The constants of a mechanism description, one table for any N cables, d directions
/// and M modes (docs/mechanisms.md, "Parameter table"): each entry's key, the part and
/// quantity it is, its unit and the rule it must satisfy, visited with a reference to its
/// member. validate() (here) checks the rules through it with the description's structure
/// and geometry, the mechanism file (io/mechanism_json.hpp) reads and writes through it,
/// and a study varies a constant by its key (setParameter, perturbedMechanism;
/// analysis/mechanism_study.hpp).
/// Keys: "tip.rest.y", "tip.radius"; "<dir>.axis.x"; "<dir>.mode<n>.mass" (stiffness,
/// damping, participation); "cable<i>.anchor.z", "cable<i>.radius",
/// "cable<i>.plane_axis.x", "cable<i>.kL", "cable<i>.bL"; "drive<i>.inertia"
/// (torque_constant, damping, coulomb, coulomb_velocity, current_limit); n and i from 1.

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "cablestiff/mechanism/model.hpp"

namespace cablestiff {

/// What a constant must be.
enum class ParameterRule {
  finite,       ///< any finite value
  positive,     ///< finite and > 0
  nonNegative,  ///< finite and >= 0
  positiveOrInfinite,  ///< > 0, infinity allowed (a limit that may be absent)
};

/// One entry of the table.
struct ParameterEntry {
  std::string key;      ///< e.g. "cable2.kL"
  std::string pointer;  ///< its place in the mechanism file, a JSON pointer: "/cables/1/kL"
  std::string part;     ///< the part, as validate() names it: "cable 2"
  std::string what;     ///< the quantity with its unit: "stiffness kL [N]"
  const char* unit;     ///< "N"
  ParameterRule rule;
};

/// Calls f(entry, value) for every constant of `m` (a Mechanism<S> or a const one), in the
/// order of the description; `value` is a reference to the member.
template <class M, class F>
void forEachParameter(M& m, F&& f) {
  const auto visit = [&](std::string key, std::string pointer, std::string part, const char* what, const char* unit,
                         ParameterRule rule, auto& v) {
    f(ParameterEntry{std::move(key), std::move(pointer), std::move(part), std::string(what) + " [" + unit + "]", unit,
                     rule},
      v);
  };
  const char* axes[3] = {"x", "y", "z"};
  const auto vector3 = [&](const std::string& key, const std::string& pointer, const std::string& part,
                           const char* what, auto& v) {
    for (int k = 0; k < 3; ++k)
      visit(key + "." + axes[k], pointer + "/" + std::to_string(k), part, what, "m", ParameterRule::finite, v[k]);
  };
  vector3("tip.rest", "/tip/rest", "tip", "rest position", m.tip_rest);
  visit("tip.radius", "/tip/radius", "tip", "pulley radius r", "m", ParameterRule::positive, m.tip_radius);
  for (std::size_t j = 0; j < m.directions.size(); ++j) {
    auto& dir = m.directions[j];
    const std::string at = "/directions/" + std::to_string(j);
    for (int k = 0; k < 3; ++k)
      visit(dir.name + ".axis." + axes[k], at + "/axis/" + std::to_string(k), "direction '" + dir.name + "'", "axis",
            "-", ParameterRule::finite, dir.axis[k]);
    for (std::size_t n = 0; n < dir.modes.size(); ++n) {
      auto& mode = dir.modes[n];
      const std::string key = dir.name + ".mode" + std::to_string(n + 1), p = at + "/modes/" + std::to_string(n);
      const std::string part = "mode q_" + dir.name + std::to_string(n + 1);
      visit(key + ".mass", p + "/mass", part, "modal mass", "kg", ParameterRule::positive, mode.mass);
      visit(key + ".stiffness", p + "/stiffness", part, "modal stiffness", "N/m", ParameterRule::positive,
            mode.stiffness);
      visit(key + ".damping", p + "/damping", part, "modal damping", "N s/m", ParameterRule::nonNegative,
            mode.damping);
      visit(key + ".participation", p + "/participation", part, "participation Gamma", "kg", ParameterRule::finite,
            mode.participation);
    }
  }
  for (std::size_t i = 0; i < m.cables.size(); ++i) {
    auto& c = m.cables[i];
    const std::string key = "cable" + std::to_string(i + 1), p = "/cables/" + std::to_string(i);
    const std::string part = detail::partName("cable", static_cast<int>(i));
    vector3(key + ".anchor", p + "/anchor", part, "anchor", c.anchor);
    visit(key + ".radius", p + "/radius", part, "pulley radius", "m", ParameterRule::positive, c.radius);
    for (int k = 0; k < 3; ++k)
      visit(key + ".plane_axis." + axes[k], p + "/plane_axis/" + std::to_string(k), part, "plane axis", "-",
            ParameterRule::finite, c.plane_axis[k]);
    visit(key + ".kL", p + "/kL", part, "stiffness kL", "N", ParameterRule::positive, c.kL);
    visit(key + ".bL", p + "/bL", part, "damping bL", "N s", ParameterRule::nonNegative, c.bL);
  }
  for (std::size_t i = 0; i < m.drives.size(); ++i) {
    auto& d = m.drives[i];
    const std::string key = "drive" + std::to_string(i + 1), p = "/drives/" + std::to_string(i);
    const std::string part = detail::partName("drive", static_cast<int>(i));
    visit(key + ".inertia", p + "/inertia", part, "rotor inertia", "kg m^2", ParameterRule::positive, d.inertia);
    visit(key + ".torque_constant", p + "/torque_constant", part, "torque constant", "N m/A", ParameterRule::positive,
          d.torque_constant);
    visit(key + ".damping", p + "/damping", part, "viscous damping", "N m s", ParameterRule::nonNegative, d.damping);
    visit(key + ".coulomb", p + "/coulomb", part, "Coulomb torque", "N m", ParameterRule::nonNegative, d.coulomb);
    visit(key + ".coulomb_velocity", p + "/coulomb_velocity", part, "Coulomb smoothing velocity", "rad/s",
          ParameterRule::positive, d.coulomb_velocity);
    visit(key + ".current_limit", p + "/current_limit", part, "current limit", "A",
          ParameterRule::positiveOrInfinite, d.current_limit);
  }
}

namespace detail {
inline const char* ruleText(ParameterRule r) {
  switch (r) {
    case ParameterRule::finite: return "finite";
    case ParameterRule::positive: return "> 0";
    case ParameterRule::nonNegative: return ">= 0";
    case ParameterRule::positiveOrInfinite: return "> 0";
  }
  return "";
}
/// Whether v satisfies rule r.
inline bool satisfies(ParameterRule r, double v) {
  switch (r) {
    case ParameterRule::finite: return std::isfinite(v);
    case ParameterRule::positive: return std::isfinite(v) && v > 0;
    case ParameterRule::nonNegative: return std::isfinite(v) && v >= 0;
    case ParameterRule::positiveOrInfinite: return v > 0;
  }
  return false;
}
}  // namespace detail

/// Checks that a description is a mechanism the equations can take.
/// @throws std::invalid_argument naming the part (direction, mode, cable, drive) and the
///   offending value: d < 1; M < 1 or unequal across directions; fewer than d + 1 cables
///   or a drive count other than N; a constant against its rule in the table (a
///   non-positive modal mass or stiffness, negative damping, a pulley radius, kL or
///   inertia <= 0, ...); an axis that is not a horizontal unit vector or not orthogonal
///   to the others; coincident anchors; a winding other than +-1; a cable whose free
///   length at rest is not positive or whose drive is not behind it along its plane axis.
template <class Scalar>
void validate(const Mechanism<Scalar>& m) {
  using namespace detail;
  const std::string& n = m.name;
  const int d = m.directionCount(), N = m.cableCount();
  if (d < 1) throwInvalidPart(n, "tip", "direction count d", ">= 1", d);
  for (const auto& dir : m.directions) {
    const int M = static_cast<int>(dir.modes.size());
    if (M < 1) throwInvalidPart(n, "direction '" + dir.name + "'", "mode count M", ">= 1", M);
    if (M != m.modeCount())
      throwInvalidPart(n, "direction '" + dir.name + "'", "mode count M (as the first direction's)", "equal", M);
  }
  if (N < d + 1) {
    std::ostringstream os;
    os << "cablestiff: mechanism '" << n << "': " << N << " cables cannot hold a tip in " << d
       << " direction(s): at least d + 1 = " << d + 1 << " are needed";
    throw std::invalid_argument(os.str());
  }
  if (static_cast<int>(m.drives.size()) != N)
    throwInvalidPart(n, "drives", "count (one per cable)", ("= " + std::to_string(N)).c_str(),
                     static_cast<double>(m.drives.size()));
  forEachParameter(m, [&](const ParameterEntry& e, const Scalar& v) {
    if (!satisfies(e.rule, value(v))) throwInvalidPart(n, e.part, e.what.c_str(), ruleText(e.rule), value(v));
  });
  for (int j = 0; j < d; ++j) {
    const auto& dir = m.directions[static_cast<std::size_t>(j)];
    const std::string part = "direction '" + dir.name + "'";
    const Eigen::Vector3d a = values(dir.axis);
    if (std::abs(a.norm() - 1.0) > 1e-12) throwInvalidPart(n, part, "axis length", "1 (a unit vector)", a.norm());
    if (std::abs(a[1]) > 1e-12) throwInvalidPart(n, part, "axis y component (the axis is horizontal)", "0", a[1]);
    for (int o = 0; o < j; ++o) {
      const double c = a.dot(values(m.directions[static_cast<std::size_t>(o)].axis));
      if (std::abs(c) > 1e-12)
        throwInvalidPart(n, part, ("axis . axis of direction '" + m.directions[static_cast<std::size_t>(o)].name + "'").c_str(), "0", c);
    }
  }
  for (int i = 0; i < N; ++i) {
    const auto& c = m.cables[static_cast<std::size_t>(i)];
    const std::string part = partName("cable", i);
    for (int o = 0; o < i; ++o)
      if ((values(c.anchor) - values(m.cables[static_cast<std::size_t>(o)].anchor)).norm() < 1e-9) {
        std::ostringstream os;
        os << "cablestiff: mechanism '" << n << "': cables " << o + 1 << " and " << i + 1
           << " have coincident anchors at " << formatPoint(values(c.anchor));
        throw std::invalid_argument(os.str());
      }
    if (c.winding != 1 && c.winding != -1) throwInvalidPart(n, part, "winding", "+1 or -1", c.winding);
    const Eigen::Vector3d u0 = values(c.plane_axis);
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
}

/// The keys of `m`'s constants, in table order.
template <class Scalar>
std::vector<std::string> parameterKeys(const Mechanism<Scalar>& m) {
  std::vector<std::string> keys;
  forEachParameter(m, [&](const ParameterEntry& e, const Scalar&) { keys.push_back(e.key); });
  return keys;
}

/// The entry of constant `key` of `m` and its value.
/// @throws std::invalid_argument for a key `m` does not have.
template <class Scalar>
std::pair<ParameterEntry, Scalar> parameterEntry(const Mechanism<Scalar>& m, const std::string& key) {
  std::pair<ParameterEntry, Scalar> found;
  bool seen = false;
  forEachParameter(m, [&](const ParameterEntry& e, const Scalar& v) {
    if (e.key == key) found = {e, v}, seen = true;
  });
  if (!seen) throw std::invalid_argument("cablestiff: mechanism '" + m.name + "' has no parameter '" + key + "'");
  return found;
}

/// The value of constant `key` of `m`.
/// @throws std::invalid_argument for a key `m` does not have.
template <class Scalar>
Scalar parameter(const Mechanism<Scalar>& m, const std::string& key) {
  return parameterEntry(m, key).second;
}

/// Sets constant `key` of `m` to v (not validated: validate() the result).
/// @throws std::invalid_argument for a key `m` does not have.
template <class Scalar>
void setParameter(Mechanism<Scalar>& m, const std::string& key, const Scalar& v) {
  bool found = false;
  forEachParameter(m, [&](const ParameterEntry& e, Scalar& member) {
    if (e.key == key) member = v, found = true;
  });
  if (!found) throw std::invalid_argument("cablestiff: mechanism '" + m.name + "' has no parameter '" + key + "'");
}

/// A Monte Carlo sample of `m`: each constant named in `deviations` (key, delta)
/// multiplied by deviationFactor (1 + delta u, u uniform in [-1, 1); a seed gives the same
/// sample on every platform), in the order given; the others as they are. Not validated: a sample of a geometry may not be a
/// mechanism (validate() it, or let its evaluation say why).
/// @throws std::invalid_argument for an unknown key or a delta outside [0, 1).
inline Mechanism<double> perturbedMechanism(Mechanism<double> m,
                                            const std::vector<std::pair<std::string, double>>& deviations,
                                            std::mt19937_64& rng) {
  for (const auto& [key, delta] : deviations) {
    if (!(delta >= 0 && delta < 1)) {
      std::ostringstream os;
      os << "cablestiff: the deviation of '" << key << "' must be in [0, 1), got " << delta;
      throw std::invalid_argument(os.str());
    }
    setParameter(m, key, parameter(m, key) * deviationFactor(rng, delta));
  }
  return m;
}

}  // namespace cablestiff
