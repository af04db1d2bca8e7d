#pragma once
/// @file mechanism/cantilever.hpp
/// The modes of a uniform Euler-Bernoulli cantilever (clamped-free) at its tip
/// (docs/mechanisms.md, "The M-mode cantilever"): lambda_n = beta_n L, the roots of
/// 1 + cos(lambda) cosh(lambda) = 0; mode shapes
///   Phi_n(s) = cosh(lambda s) - cos(lambda s) - sigma_n (sinh(lambda s) - sin(lambda s)),
///   sigma_n = (cosh + cos) / (sinh + sin) of lambda_n,  s = x / L,  integral of Phi_n^2 = 1,
/// normalised to 1 at the tip: modal mass m_n = rho A L / Phi_n(1)^2, participation
/// Gamma_n = rho A L (integral of Phi_n) / Phi_n(1), stiffness k_n = m_n w_n^2 with
/// w_n = w_1 (lambda_n / lambda_1)^2, and rho A fixed by the first undamped frequency.

#include <cmath>
#include <vector>

#include "cablestiff/mechanism/model.hpp"

namespace cablestiff {

/// lambda_n = beta_n L of the n-th cantilever mode (n >= 1), by bisection of
/// cos(x) + 1 / cosh(x) (the same roots, bounded) within 0.4 of (2n - 1) pi / 2.
inline double cantileverEigenvalue(int n) {
  if (n < 1) detail::throwInvalid("n", "cantilever mode number", ">= 1", n);
  const double pi = 3.14159265358979323846;
  const double centre = (2 * n - 1) * pi / 2;
  double lo = centre - 0.4, hi = centre + 0.4;
  auto g = [](double x) { return std::cos(x) + 1.0 / std::cosh(x); };
  const double g_lo = g(lo);
  for (int k = 0; k < 200 && hi - lo > 4e-16 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    if ((g(mid) > 0) == (g_lo > 0))
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

/// The tip-normalised modes q_1..q_M of the cantilever `c` (length, E, J, first undamped
/// frequency, damping ratio of every mode).
/// @throws std::invalid_argument for M < 1 or a non-physical `c`.
inline std::vector<StructureMode<double>> cantileverModes(const CantileverData& c, int M) {
  if (M < 1) detail::throwInvalid("M", "number of cantilever modes", ">= 1", M);
  detail::requirePositive("length", "cantilever length [m]", c.length);
  detail::requirePositive("E", "Young's modulus [Pa]", c.youngs_modulus);
  detail::requirePositive("J", "second moment of area [m^4]", c.second_moment);
  detail::requirePositive("f", "first undamped eigenfrequency [Hz]", c.f_undamped);
  detail::requireNonNegative("zeta", "modal damping ratio [-]", c.zeta);
  const double pi = 3.14159265358979323846;
  const double w1 = 2 * pi * c.f_undamped, l1 = cantileverEigenvalue(1), L = c.length;
  const double rhoA = c.youngs_modulus * c.second_moment * std::pow(l1, 4) / (w1 * w1 * std::pow(L, 4));
  std::vector<StructureMode<double>> modes;
  for (int n = 1; n <= M; ++n) {
    const double l = cantileverEigenvalue(n);
    const double ch = std::cosh(l), sh = std::sinh(l), co = std::cos(l), si = std::sin(l);
    const double sigma = (ch + co) / (sh + si);
    // Phi(1) and the integral of Phi over s, with cosh - sigma sinh and sinh - sigma cosh
    // written over (sinh + sin) so that nothing cancels at large lambda.
    const double tip = (ch * si - co * sh) / (sh + si) - co + sigma * si;
    const double area = ((-1 + sh * si - co * ch) / (sh + si) - si - sigma * co + 2 * sigma) / l;
    const double w = w1 * (l / l1) * (l / l1);
    const double mass = rhoA * L / (tip * tip);
    modes.push_back({mass, mass * w * w, 2 * c.zeta * w * mass, rhoA * L * area / tip});
  }
  return modes;
}

}  // namespace cablestiff
