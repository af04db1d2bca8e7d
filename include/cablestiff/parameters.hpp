#pragma once
/// @file parameters.hpp
/// Parameters of the stand: the paper's identified values (section 2.1) and the stand's
/// geometry (not in the paper; docs/model.md, "Geometry and operating point") as defaults.

#include <cmath>
#include <exception>
#include <initializer_list>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "cablestiff/scalar.hpp"

namespace cablestiff {

/// How a cable carries load.
enum class CableLaw {
  bilateral,    ///< the paper's equations: the force may become negative (default)
  tensionOnly,  ///< a cable cannot push: F_i = max(0, F_i)
};

/// Beam data of paper section 2.1.1 from which eqs. 7-8 give the reduced model.
struct CantileverData {
  double length = 0.95;          ///< L_beam [m] (eq. 7)
  double youngs_modulus = 70e9;  ///< E [Pa] (eq. 7)
  double second_moment = 1.88e-8;  ///< J [m^4] (eq. 7)
  double f_undamped = 10.8109;   ///< f_beam, undamped eigenfrequency [Hz] (Fig. 5)
  double zeta = 4.635e-3;        ///< damping ratio [-] (Fig. 5)
};

/// Reduced beam model (k, m, b) of a cantilever.
struct BeamModel {
  double k;  ///< tip stiffness [N/m]
  double m;  ///< equivalent tip mass [kg]
  double b;  ///< damping [N s/m]
};

namespace detail {

/// The message of a library error without its "cablestiff: " prefix, for an error that
/// says where it arose ahead of it.
inline std::string withoutPrefix(const std::exception& e) {
  const std::string what = e.what(), prefix = "cablestiff: ";
  return what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
}

/// Throws std::invalid_argument "parameter <name> (<what>) must be <rule>, got <value>".
[[noreturn]] inline void throwInvalid(const char* name, const char* what,
                                      const char* rule, double got) {
  std::ostringstream os;
  os << "cablestiff: parameter " << name << " (" << what << ") must be " << rule
     << ", got " << got;
  throw std::invalid_argument(os.str());
}

inline void requireFinite(const char* name, const char* what, double v) {
  if (!std::isfinite(v)) throwInvalid(name, what, "finite", v);
}

inline void requirePositive(const char* name, const char* what, double v) {
  requireFinite(name, what, v);
  if (!(v > 0.0)) throwInvalid(name, what, "> 0", v);
}

inline void requireNonNegative(const char* name, const char* what, double v) {
  requireFinite(name, what, v);
  if (!(v >= 0.0)) throwInvalid(name, what, ">= 0", v);
}

/// Throws std::invalid_argument "cablestiff: <context>: the <name> must be > 0 and finite,
/// got <value>" for the first of `values` that is not.
inline void requirePositiveFinite(const char* context,
                                  std::initializer_list<std::pair<const char*, double>> values) {
  for (const auto& [name, v] : values)
    if (!(v > 0) || !std::isfinite(v)) {
      std::ostringstream os;
      os << "cablestiff: " << context << ": the " << name << " must be > 0 and finite, got " << v;
      throw std::invalid_argument(os.str());
    }
}

}  // namespace detail

/// A Monte Carlo deviation factor 1 + delta u, u uniform in [-1, 1) from the raw
/// mt19937_64 stream (53-bit fractions, so that a seed gives the same factors on every
/// platform, which std::uniform_real_distribution does not promise).
inline double deviationFactor(std::mt19937_64& rng, double delta) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
  return 1 + delta * (2 * u - 1);
}

/// Paper eq. 8: the reduced beam of tip stiffness k [N/m] with undamped eigenfrequency
/// f [Hz] and damping ratio zeta: m = k / (2 pi f)^2, b = 2 zeta (2 pi f) m.
/// @throws std::invalid_argument naming k or f if not finite and > 0, or zeta if not
///         finite and >= 0.
inline BeamModel beamFromStiffness(double k, double f_undamped, double zeta) {
  detail::requirePositive("k", "beam tip stiffness [N/m]", k);
  detail::requirePositive("f", "beam undamped eigenfrequency [Hz]", f_undamped);
  detail::requireNonNegative("zeta", "beam damping ratio [-]", zeta);
  const double pi = 3.14159265358979323846;
  const double w = 2.0 * pi * f_undamped;
  const double m = k / (w * w);
  return {k, m, 2.0 * zeta * w * m};
}

/// Paper eqs. 7-8: k = 3 E J / L^3, then m and b as beamFromStiffness.
inline BeamModel beamFromCantilever(const CantileverData& c) {
  const double k = 3.0 * c.youngs_modulus * c.second_moment /
                   (c.length * c.length * c.length);
  return beamFromStiffness(k, c.f_undamped, c.zeta);
}

/// All constants of the plant (docs/model.md). SI units throughout.
/// Defaults: the paper's identified values and the stand's geometry.
template <class Scalar = double>
struct Parameters {
  // Beam, reduced to its first bending mode (paper eqs. 7-8 from CantileverData{}).
  Scalar m = Scalar(beamFromCantilever({}).m);  ///< equivalent tip mass [kg]
  Scalar k = Scalar(beamFromCantilever({}).k);  ///< beam stiffness [N/m]
  Scalar b = Scalar(beamFromCantilever({}).b);  ///< beam damping [N s/m]
  // Cables (paper 2.1.2): F_i = (kL/L_i) xi_i + (bL/L_i) xi_i'.
  Scalar kL = Scalar(16432);  ///< cable stiffness, force per unit strain [N]
  Scalar bL = Scalar(131);    ///< cable damping [N s]
  // Drives (paper 2.1.3).
  Scalar I1 = Scalar(7.98e-4);  ///< rotor inertia, drive 1 [kg m^2]
  Scalar I2 = Scalar(8.74e-4);  ///< rotor inertia, drive 2 [kg m^2]
  Scalar kt1 = Scalar(0.15);    ///< current constant, drive 1 [N m/A]
  Scalar kt2 = Scalar(0.20);    ///< current constant, drive 2 [N m/A]
  Scalar bM1 = Scalar(0.035);   ///< viscous damping, drive 1 [N m s]
  Scalar bM2 = Scalar(0.005);   ///< viscous damping, drive 2 [N m s]
  // Geometry (not given in the paper). Drive 1 at (-dx1, y1), drive 2 at (dx2, y2).
  Scalar dx1 = Scalar(0.60);  ///< horizontal distance tip rest -> drive 1 [m]
  Scalar dx2 = Scalar(0.60);  ///< horizontal distance tip rest -> drive 2 [m]
  Scalar y1 = Scalar(0.80);   ///< height of drive 1 [m]
  Scalar y2 = Scalar(0.80);   ///< height of drive 2 [m]
  Scalar yn = Scalar(0.95);   ///< height of the tip (constant, small deflection) [m]
  Scalar r = Scalar(0.005);   ///< tip pulley radius [m]
  Scalar r1 = Scalar(0.010);  ///< drive 1 pulley radius [m]
  Scalar r2 = Scalar(0.010);  ///< drive 2 pulley radius [m]
  CableLaw cable_law = CableLaw::bilateral;

  /// The parameters with `f` applied to each constant (the cable law is kept).
  template <class Other, class F>
  Parameters<Other> map(F&& f) const {
    Parameters<Other> o;
    o.m = f(m), o.k = f(k), o.b = f(b), o.kL = f(kL), o.bL = f(bL);
    o.I1 = f(I1), o.I2 = f(I2), o.kt1 = f(kt1), o.kt2 = f(kt2), o.bM1 = f(bM1), o.bM2 = f(bM2);
    o.dx1 = f(dx1), o.dx2 = f(dx2), o.y1 = f(y1), o.y2 = f(y2), o.yn = f(yn);
    o.r = f(r), o.r1 = f(r1), o.r2 = f(r2);
    o.cable_law = cable_law;
    return o;
  }

  /// The same values in another scalar type (constants: zero derivatives for an
  /// automatic-differentiation type); in the same type, these parameters themselves
  /// (no copy in a double right-hand side).
  template <class Other>
  decltype(auto) cast() const {
    if constexpr (std::is_same_v<Other, Scalar>) {
      return (*this);
    } else {
      return map<Other>([](const Scalar& v) { return Other(value(v)); });
    }
  }
};

namespace detail {

/// Cable i's free length at rest, L_i^2 = dx_i^2 + (yn - y_i)^2 - (r_i - r)^2 > 0.
inline void requireRealCableLength(int i, double dx, double dy, double dr) {
  const double L2 = dx * dx + dy * dy - dr * dr;
  if (L2 > 0.0) return;
  std::ostringstream os;
  os << "cablestiff: impossible cable " << i << " geometry: L" << i << "^2 = dx" << i
     << "^2 + (yn - y" << i << ")^2 - (r" << i << " - r)^2 must be > 0, got " << L2
     << " m^2 (dx" << i << " = " << dx << ", yn - y" << i << " = " << dy << ", r" << i
     << " - r = " << dr << ")";
  throw std::invalid_argument(os.str());
}

}  // namespace detail

/// Checks that the parameters describe a physical stand.
/// @throws std::invalid_argument naming the first offending parameter and its value:
///   non-finite values; non-positive m, k, kL, bL, I1, I2, kt1, kt2, r, r1, r2, dx1, dx2;
///   negative b, bM1, bM2; a cable geometry with L_i^2 <= 0 at the rest position.
template <class Scalar>
void validate(const Parameters<Scalar>& p) {
  using detail::requireFinite;
  using detail::requireNonNegative;
  using detail::requirePositive;
  requirePositive("m", "equivalent beam mass [kg]", value(p.m));
  requirePositive("k", "beam stiffness [N/m]", value(p.k));
  requireNonNegative("b", "beam damping [N s/m]", value(p.b));
  requirePositive("kL", "cable stiffness [N]", value(p.kL));
  requirePositive("bL", "cable damping [N s]", value(p.bL));
  requirePositive("I1", "drive 1 rotor inertia [kg m^2]", value(p.I1));
  requirePositive("I2", "drive 2 rotor inertia [kg m^2]", value(p.I2));
  requirePositive("kt1", "drive 1 current constant [N m/A]", value(p.kt1));
  requirePositive("kt2", "drive 2 current constant [N m/A]", value(p.kt2));
  requireNonNegative("bM1", "drive 1 damping [N m s]", value(p.bM1));
  requireNonNegative("bM2", "drive 2 damping [N m s]", value(p.bM2));
  requirePositive("r", "tip pulley radius [m]", value(p.r));
  requirePositive("r1", "drive 1 pulley radius [m]", value(p.r1));
  requirePositive("r2", "drive 2 pulley radius [m]", value(p.r2));
  // The tip at rest (x_n = 0) lies strictly between the drives: -dx1 < 0 < dx2.
  requirePositive("dx1", "horizontal distance to drive 1 [m]", value(p.dx1));
  requirePositive("dx2", "horizontal distance to drive 2 [m]", value(p.dx2));
  requireFinite("y1", "height of drive 1 [m]", value(p.y1));
  requireFinite("y2", "height of drive 2 [m]", value(p.y2));
  requireFinite("yn", "height of the tip [m]", value(p.yn));
  // L_i (paper eq. 4): the free cable length at rest must be real and positive.
  detail::requireRealCableLength(1, value(p.dx1), value(p.yn) - value(p.y1),
                                 value(p.r1) - value(p.r));
  detail::requireRealCableLength(2, value(p.dx2), value(p.yn) - value(p.y2),
                                 value(p.r2) - value(p.r));
}

}  // namespace cablestiff
