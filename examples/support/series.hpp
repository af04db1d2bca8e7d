#pragma once
// Summaries of recorded series for the examples' tables, over the finite entries only
// (position-mode runs record NaN currents, uncontrolled variants NaN cable forces).

#include <algorithm>
#include <cmath>
#include <vector>

namespace examples {

/// Largest |v| over the finite entries; NaN if there are none.
inline double peakAbs(const std::vector<double>& v) {
  double p = NAN;
  for (double x : v)
    if (std::isfinite(x)) p = std::isnan(p) ? std::abs(x) : std::max(p, std::abs(x));
  return p;
}

/// Smallest v over the finite entries; NaN if there are none.
inline double minFinite(const std::vector<double>& v) {
  double m = NAN;
  for (double x : v)
    if (std::isfinite(x)) m = std::isnan(m) ? x : std::min(m, x);
  return m;
}

}  // namespace examples
