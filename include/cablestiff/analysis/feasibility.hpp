#pragma once
/// @file analysis/feasibility.hpp
/// What a run demanded of the stand: the smallest cable forces and the largest currents,
/// with when they occurred, and the first instant a cable would have had to push, of a
/// run's series t, F1, F2, i1, i2 (a ClosedLoopResult, or excite()'s Series); entries that
/// are NaN (no cables, or ideal servos without currents) are skipped.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "cablestiff/series.hpp"

namespace cablestiff {

/// A value of a series and the time it occurred; NaN for an empty or all-NaN series.
struct Extremum {
  double value = NAN;
  double t = NAN;  ///< [s]
};

/// The feasibility report of a run (SI units).
struct Feasibility {
  Extremum F1_min, F2_min;    ///< smallest cable forces [N]
  Extremum i1_peak, i2_peak;  ///< largest |current| [A]
  double first_slack_t = NAN; ///< first record with a cable force <= 0 [s] (NaN: never)
  int first_slack_cable = 0;  ///< which cable (0: none)

  bool cablesStayTaut() const { return first_slack_cable == 0; }
  /// Whether the peak currents stay within the drives' limits [A] (true without currents).
  bool withinCurrents(double limit1, double limit2) const {
    return !(i1_peak.value > limit1) && !(i2_peak.value > limit2);
  }
};

namespace detail {
template <class Better>
Extremum extremum(const std::vector<double>& t, const std::vector<double>& v, Better better) {
  Extremum e;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::isfinite(v[i]) && (std::isnan(e.value) || better(v[i], e.value))) e = {v[i], t[i]};
  return e;
}
}  // namespace detail

/// The report of a record with time t and series F1, F2, i1, i2 of t's length.
/// @throws std::invalid_argument for series of unequal length.
inline Feasibility feasibility(const std::vector<double>& t, const std::vector<double>& F1,
                               const std::vector<double>& F2, const std::vector<double>& i1,
                               const std::vector<double>& i2) {
  for (const auto* v : {&F1, &F2, &i1, &i2})
    if (v->size() != t.size()) {
      std::ostringstream os;
      os << "cablestiff: feasibility: a series has " << v->size() << " entries, time has " << t.size();
      throw std::invalid_argument(os.str());
    }
  Feasibility f;
  const auto less = [](double a, double b) { return a < b; };
  f.F1_min = detail::extremum(t, F1, less);
  f.F2_min = detail::extremum(t, F2, less);
  std::vector<double> a1(i1.size()), a2(i2.size());
  for (std::size_t i = 0; i < i1.size(); ++i) a1[i] = std::abs(i1[i]), a2[i] = std::abs(i2[i]);
  const auto greater = [](double a, double b) { return a > b; };
  f.i1_peak = detail::extremum(t, a1, greater);
  f.i2_peak = detail::extremum(t, a2, greater);
  for (std::size_t i = 0; i < t.size() && !f.first_slack_cable; ++i)
    if (F1[i] <= 0 || F2[i] <= 0) f.first_slack_t = t[i], f.first_slack_cable = F1[i] <= 0 ? 1 : 2;
  return f;
}

/// The report of a series with the columns t, F1, F2, i1, i2 (excite()'s).
/// @throws std::invalid_argument naming a missing column.
inline Feasibility feasibility(const Series& s) { return feasibility(s["t"], s["F1"], s["F2"], s["i1"], s["i2"]); }

/// The report of a record with members t, F1, F2, i1, i2 (a ClosedLoopResult).
template <class Record>
Feasibility feasibility(const Record& r) {
  return feasibility(r.t, r.F1, r.F2, r.i1, r.i2);
}

}  // namespace cablestiff
