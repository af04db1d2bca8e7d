#pragma once
/// @file identification/static_stiffness.hpp
/// The beam's tip stiffness from a static record: known tip loads (a stand's weights) and
/// the measured tip deflections, fitted by the line x = x0 + F / k (the gauge's zero x0
/// unknown), with the 95 % interval of the compliance 1/k from Student's t. The free
/// vibration alone gives the eigenfrequency and damping, not k (identification/beam.hpp
/// computes it from E, J and L, paper eq. 7): with k from here, m and b follow from
/// eq. 8 (beamFromStiffness). docs/identification.md, "Beam stiffness from a static record".

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace cablestiff {

namespace detail {
/// @throws std::invalid_argument for nu < 1.
inline void requireDegreesOfFreedom(int nu) {
  if (nu < 1) {
    std::ostringstream os;
    os << "cablestiff: Student's t needs at least 1 degree of freedom, got " << nu;
    throw std::invalid_argument(os.str());
  }
}
}  // namespace detail

/// P(|T| <= t) of Student's t with nu degrees of freedom at theta = atan(t / sqrt(nu)): the
/// finite series of Abramowitz & Stegun 26.7.3 (even nu) and 26.7.4 (odd nu).
/// @throws std::invalid_argument for nu < 1.
inline double studentTCentralProbability(double theta, int nu) {
  detail::requireDegreesOfFreedom(nu);
  const double pi = 3.14159265358979323846;
  const double s = std::sin(theta), c2 = std::cos(theta) * std::cos(theta);
  if (nu % 2 == 0) {
    double term = 1, sum = 1;
    for (int j = 2; j <= nu - 2; j += 2) sum += term *= (j - 1.0) / j * c2;
    return s * sum;
  }
  double term = std::cos(theta), sum = nu > 1 ? term : 0.0;
  for (int j = 3; j <= nu - 2; j += 2) sum += term *= (j - 1.0) / j * c2;
  return 2 / pi * (theta + s * sum);
}

/// t with P(|T| <= t) = level for Student's t with nu >= 1 degrees of freedom (level 0.95:
/// the half-width of a 95 % interval in standard errors), by bisection in theta.
/// @throws std::invalid_argument for nu < 1 or a level outside (0, 1).
inline double studentTQuantile(double level, int nu) {
  detail::requireDegreesOfFreedom(nu);
  if (!(level > 0) || !(level < 1)) {
    std::ostringstream os;
    os << "cablestiff: a confidence level lies in (0, 1), got " << level;
    throw std::invalid_argument(os.str());
  }
  double lo = 0, hi = 3.14159265358979323846 / 2;
  for (int i = 0; i < 200 && lo < hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    (studentTCentralProbability(mid, nu) < level ? lo : hi) = mid;
  }
  return std::sqrt(static_cast<double>(nu)) * std::tan(0.5 * (lo + hi));
}

/// A static record of the beam's tip: known loads and measured deflections, one row per
/// load (the deflection counted positive in the load's direction).
struct StaticRecord {
  std::vector<double> load;        ///< tip load F [N]
  std::vector<double> deflection;  ///< tip deflection x [m]
};

/// The static record's line x = x0 + F / k.
struct StaticStiffness {
  double k;             ///< tip stiffness [N/m]
  double ci_low;        ///< 95 % interval of k [N/m]
  double ci_high;       ///< infinite when the interval of 1/k reaches 0
  double offset;        ///< x0, the gauge's reading at zero load [m]
  double residual_rms;  ///< sqrt(sum of squared residuals / rows) [m]
  int rows;
};

/// k from a static record by least squares of the deflection on the load (the loads are
/// known; the deflections carry the error), its interval from the compliance's standard
/// error and Student's t with rows - 2 degrees of freedom.
/// @throws std::invalid_argument for fewer than 3 rows, columns of different lengths, a
///         non-finite value (naming its row), loads that do not differ, or a deflection
///         that does not grow with the load.
inline StaticStiffness identifyStaticStiffness(const StaticRecord& r) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("cablestiff: static stiffness: " + what);
  };
  const std::size_t n = r.load.size();
  if (r.deflection.size() != n) {
    std::ostringstream os;
    os << n << " loads but " << r.deflection.size() << " deflections";
    fail(os.str());
  }
  if (n < 3) fail("the line x0 + F / k has two unknowns and its interval needs a third row, got " + std::to_string(n));
  double fm = 0, xm = 0, fmin = r.load[0], fmax = r.load[0];
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(r.load[i]) || !std::isfinite(r.deflection[i])) {
      std::ostringstream os;
      os << "row " << i << " is not finite: load " << r.load[i] << " N, deflection " << r.deflection[i] << " m";
      fail(os.str());
    }
    fm += r.load[i], xm += r.deflection[i];
    fmin = std::min(fmin, r.load[i]), fmax = std::max(fmax, r.load[i]);
  }
  if (fmin == fmax) {
    std::ostringstream os;
    os << "the loads do not differ (all " << fmin << " N)";
    fail(os.str());
  }
  fm /= n, xm /= n;
  double sff = 0, sfx = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sff += (r.load[i] - fm) * (r.load[i] - fm);
    sfx += (r.load[i] - fm) * (r.deflection[i] - xm);
  }
  const double c = sfx / sff;  // compliance [m/N]
  if (!(c > 0)) {
    std::ostringstream os;
    os << "the deflection does not grow with the load (compliance " << c << " m/N)";
    fail(os.str());
  }
  const double x0 = xm - c * fm;
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = r.deflection[i] - x0 - c * r.load[i];
    ss += e * e;
  }
  const double half = studentTQuantile(0.95, static_cast<int>(n) - 2) * std::sqrt(ss / (n - 2) / sff);
  StaticStiffness s;
  s.k = 1 / c;
  s.ci_low = 1 / (c + half);
  s.ci_high = c > half ? 1 / (c - half) : std::numeric_limits<double>::infinity();
  s.offset = x0;
  s.residual_rms = std::sqrt(ss / n);
  s.rows = static_cast<int>(n);
  return s;
}

}  // namespace cablestiff
