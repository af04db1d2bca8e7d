#pragma once
/// @file control/gains.hpp
/// Controller gains by pole placement on e'' + Kd e' + Kp e = 0 (paper eqs. 41-42):
/// Kp = Omega^2, Kd = 2 zeta Omega; the stand's three loops (docs/control.md) as defaults.

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cablestiff {

/// One second-order loop placed at natural frequency `omega` [rad/s], damping `zeta`.
struct LoopGains {
  double omega;  ///< [rad/s], > 0
  double zeta;   ///< [-], >= 0
  double kp() const { return omega * omega; }   ///< Kp = Omega^2 [1/s^2] (eq. 42)
  double kd() const { return 2 * zeta * omega; }  ///< Kd = 2 zeta Omega [1/s] (eq. 42)
};

/// The cascade's gains (docs/control.md, "The cascade").
struct ControlGains {
  LoopGains preload{30.0, 0.7};  ///< loop 1: cable pre-load, drive 2
  LoopGains tcp{60.0, 0.5};      ///< loop 2: TCP position -> desired phi1
  double ki = 1e4;               ///< loop 2 integral gain KI [1/s^3] (eq. 43)
  LoopGains drive1{180.0, 0.7};  ///< loop 3: phi1 tracking, drive 1
};

namespace detail {
inline void checkLoop(const char* name, const LoopGains& g) {
  if (!std::isfinite(g.omega) || !(g.omega > 0) || !std::isfinite(g.zeta) || !(g.zeta >= 0)) {
    std::ostringstream os;
    os << "cablestiff: gains of loop '" << name << "' need Omega > 0 and zeta >= 0, got Omega = "
       << g.omega << " rad/s, zeta = " << g.zeta;
    throw std::invalid_argument(os.str());
  }
}
}  // namespace detail

/// @throws std::invalid_argument naming the loop with Omega <= 0, zeta < 0, a negative KI
///         or a non-finite value.
inline void validate(const ControlGains& g) {
  detail::checkLoop("preload", g.preload);
  detail::checkLoop("tcp", g.tcp);
  detail::checkLoop("drive1", g.drive1);
  if (!std::isfinite(g.ki) || !(g.ki >= 0)) {
    std::ostringstream os;
    os << "cablestiff: integral gain KI of loop 'tcp' must be >= 0 and finite, got " << g.ki;
    throw std::invalid_argument(os.str());
  }
}

}  // namespace cablestiff
