#pragma once
/// @file identification/beam.hpp
/// Beam identification from a free-vibration record (paper 2.1.1, Fig. 5; scenario
/// "Free vibration" of docs/model.md): the damped eigenfrequency from zero crossings over
/// many periods, the damping ratio by logarithmic decrement over many periods, the
/// undamped eigenfrequency, and the reduced beam k = 3 E J / L^3 (eq. 7), m = k / (2 pi f)^2,
/// b = 2 zeta (2 pi f) m (eq. 8). Works on displacement or acceleration alike: both are
/// e^{-zeta w t} times a sinusoid of the damped frequency.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cablestiff/identification/signal.hpp"
#include "cablestiff/parameters.hpp"

namespace cablestiff {

/// Settings of the beam identification.
struct BeamIdentificationOptions {
  /// Zero-phase low-pass cut-off as a multiple of the damped frequency (0: no filtering).
  /// The filter's gain at the eigenfrequency is the same for every period, so it changes
  /// neither the crossings nor the amplitude ratios.
  double cutoff_factor = 2.0;
  int filter_order = 4;
  /// Periods whose peak is below this fraction of the largest peak are not used (noise).
  double min_amplitude = 0.1;
  CantileverData cantilever{};  ///< length, E, J for k (eq. 7); its f and zeta are not used
};

/// Result of the beam identification (SI units).
struct BeamIdentification {
  double f_damped;       ///< damped eigenfrequency [Hz]
  double zeta;           ///< damping ratio [-]
  double zeta_spread;    ///< standard deviation of the per-period decrements, as a damping ratio [-]
  double f_undamped;     ///< f_damped / sqrt(1 - zeta^2) [Hz]
  int periods;           ///< periods used
  BeamModel beam;        ///< k, m, b
};

namespace detail {
[[noreturn]] inline void badBeamRecord(const std::string& what) {
  throw std::invalid_argument("cablestiff: beam identification: " + what);
}

/// The zero of the cubic through (k, x_k), k = i-1 .. i+2, between samples i and i+1
/// (x_i and x_{i+1} of opposite signs), by bisection on the Lagrange interpolant [samples].
inline double crossing(const std::vector<double>& x, std::size_t i) {
  const double y[4] = {x[i - 1], x[i], x[i + 1], x[i + 2]};
  const auto p = [&](double s) {  // s in [0, 1] between samples i and i + 1
    const double u[4] = {-1, 0, 1, 2};
    double v = 0;
    for (int a = 0; a < 4; ++a) {
      double l = 1;
      for (int b = 0; b < 4; ++b)
        if (b != a) l *= (s - u[b]) / (u[a] - u[b]);
      v += y[a] * l;
    }
    return v;
  };
  double lo = 0, hi = 1;
  const bool rising = y[1] < 0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    ((p(mid) < 0) == rising ? lo : hi) = mid;
  }
  return i + 0.5 * (lo + hi);
}
}  // namespace detail

/// Identifies the beam from a free-vibration record x (displacement or acceleration,
/// any unit) sampled at step dt [s], starting at or after the release.
/// @throws std::invalid_argument for a bad step, non-finite samples, or fewer than 4
///   usable periods (the message gives the crossings, or the largest peak and when: a
///   spike shows there).
inline BeamIdentification identifyBeam(const std::vector<double>& x_in, double dt,
                                       const BeamIdentificationOptions& o = {}) {
  if (!std::isfinite(dt) || !(dt > 0)) detail::badSignal("sample step must be > 0 s", dt);
  if (x_in.size() < 16) detail::badBeamRecord("record too short: " + std::to_string(x_in.size()) + " samples");
  for (std::size_t i = 0; i < x_in.size(); ++i)
    if (!std::isfinite(x_in[i])) detail::badSignal("sample " + std::to_string(i) + " is not finite", x_in[i]);
  // The record scaled by the power of two 2^-e nearest its largest magnitude: exact, so the
  // figures are those of the record itself, and nothing overflows whatever its unit or a
  // spike in it; the peaks are scaled back.
  std::size_t largest = 0;  // the row of the largest |sample|
  for (std::size_t i = 0; i < x_in.size(); ++i)
    if (std::abs(x_in[i]) > std::abs(x_in[largest])) largest = i;
  int e = 0;
  std::frexp(x_in[largest], &e);
  std::vector<double> x(x_in.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::ldexp(x_in[i], -e);
  // Remove the rest level (a static sensor offset) by the mean of the record's last
  // quarter, where the oscillation has decayed most.
  double mean = 0;
  const std::size_t q0 = 3 * x.size() / 4;
  for (std::size_t i = q0; i < x.size(); ++i) mean += x[i];
  mean /= static_cast<double>(x.size() - q0);
  for (double& v : x) v -= mean;
  // Times below are in samples (converted to seconds at the end), so that no step
  // overflows them.
  const auto crossingsOf = [&](const std::vector<double>& s) {
    std::vector<double> c;
    for (std::size_t i = 1; i + 2 < s.size(); ++i)
      if ((s[i] < 0) != (s[i + 1] < 0)) c.push_back(detail::crossing(s, i));
    return c;
  };
  // A first frequency estimate from the raw crossings picks the filter's cut-off.
  std::vector<double> c = crossingsOf(x);
  const auto tooFewCrossings = [&] {
    std::ostringstream os;
    os << "fewer than 4 periods of oscillation in the record: " << c.size()
       << " zero crossings about its rest level " << std::ldexp(mean, e)
       << " (the mean of its last quarter; the largest sample is " << x_in[largest] << " at row "
       << largest << ")";
    detail::badBeamRecord(os.str());
  };
  if (c.size() < 9) tooFewCrossings();
  double f = (c.size() - 1) / (2 * (c.back() - c.front()));  // [1/sample]
  double edge = 0;  // the filter's transient at the record's ends [samples]
  if (o.cutoff_factor > 0 && o.cutoff_factor * f < 0.45) {
    x = filtfilt(ButterworthLowPass(o.filter_order, o.cutoff_factor * f, 1.0), x);
    edge = 3 / (o.cutoff_factor * f);
  }
  // Peaks: the largest |x| between successive crossings k and k + 1, refined by a parabola.
  c = crossingsOf(x);
  std::vector<double> peaks;  // peaks[k]: |amplitude| of the half period after crossing k
  for (std::size_t k = 0; k + 1 < c.size(); ++k) {
    const auto i0 = static_cast<std::size_t>(std::ceil(c[k])),
               i1 = static_cast<std::size_t>(c[k + 1]);
    if (i1 < i0 + 2 || i1 + 1 >= x.size() || c[k + 1] + edge >= x.size())
      break;  // chatter, or the end
    std::size_t im = i0;
    for (std::size_t i = i0; i <= i1; ++i)
      if (std::abs(x[i]) > std::abs(x[im])) im = i;
    const double a = std::abs(x[im - 1]), b = std::abs(x[im]), d = std::abs(x[im + 1]);
    const double den = a - 2 * b + d;
    peaks.push_back(std::ldexp(den != 0 ? b - 0.125 * (a - d) * (a - d) / den : b, e));
  }
  if (peaks.size() < 8) tooFewCrossings();
  // Usable: from the largest peak clear of the filter's edge transient until the first
  // below min_amplitude of it, whole periods.
  std::size_t skip = 0;
  while (skip < peaks.size() && c[skip] < edge) ++skip;
  if (skip >= peaks.size()) detail::badBeamRecord("no oscillation after the filter's edge transient");
  const std::size_t first = std::max_element(peaks.begin() + skip, peaks.end()) - peaks.begin();
  const double pmax = peaks[first];
  std::size_t last = first;
  while (last + 1 < peaks.size() && peaks[last + 1] >= o.min_amplitude * pmax) ++last;
  const std::size_t half_periods = (last - first) / 2 * 2;
  if (half_periods < 8) {
    std::ostringstream os;
    os << "fewer than 4 periods above " << o.min_amplitude << " of the largest peak, |x| = " << pmax
       << " in the half period after t = " << c[first] * dt << " s (" << half_periods / 2
       << " periods; the largest sample is " << x_in[largest] << " at row " << largest << ")";
    detail::badBeamRecord(os.str());
  }
  // Damped period: least-squares slope of the crossing times against their index, for
  // the rising and the falling crossings apart (noise averages out over all of them); a
  // residual offset delays one kind and advances the other as the amplitude decays,
  // and cancels in their mean.
  const auto period = [&](std::size_t from, std::size_t count) {
    double sj = 0, st = 0, sjj = 0, sjt = 0;
    for (std::size_t j = 0; j < count; ++j) {
      const double tj = c[from + 2 * j];
      sj += j, st += tj, sjj += double(j) * j, sjt += j * tj;
    }
    return (count * sjt - sj * st) / (count * sjj - sj * sj);
  };
  f = 2 / (period(first, half_periods / 2 + 1) + period(first + 1, half_periods / 2)) / dt;  // [Hz]
  // Log decrement per period: the slope of ln(peak / largest peak) against the
  // half-period index (least squares; the ratio makes it the same in any unit), and the
  // spread of the single-period decrements.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = half_periods + 1;
  for (std::size_t j = 0; j <= half_periods; ++j) {
    const double y = std::log(peaks[first + j] / pmax);
    sx += j, sy += y, sxx += double(j) * j, sxy += j * y;
  }
  const double delta = -2 * (n * sxy - sx * sy) / (n * sxx - sx * sx);  // per full period
  const double pi = 3.14159265358979323846;
  const auto zetaOf = [&](double d) { return d / std::sqrt(4 * pi * pi + d * d); };
  double s1 = 0, s2 = 0;
  int count = 0;
  for (std::size_t j = 0; j + 2 <= half_periods; j += 2) {
    const double z = zetaOf(std::log(peaks[first + j] / peaks[first + j + 2]));
    s1 += z, s2 += z * z, ++count;
  }
  if (!std::isfinite(f) || !std::isfinite(delta)) {
    std::ostringstream os;
    os << "the record gives no finite frequency and decrement (f = " << f << " Hz, decrement "
       << delta << ")";
    detail::badBeamRecord(os.str());
  }
  BeamIdentification r;
  r.f_damped = f;
  r.zeta = zetaOf(delta);
  r.zeta_spread = count > 1 ? std::sqrt(std::max(0.0, (s2 - s1 * s1 / count) / (count - 1))) : 0.0;
  r.f_undamped = f / std::sqrt(1 - r.zeta * r.zeta);
  r.periods = static_cast<int>(half_periods / 2);
  CantileverData cd = o.cantilever;
  cd.f_undamped = r.f_undamped;
  cd.zeta = r.zeta;
  r.beam = beamFromCantilever(cd);
  // The mass k / (2 pi f)^2 leaves the range of double for a step far from any stand's.
  if (!std::isfinite(r.zeta_spread) || !std::isfinite(r.f_undamped) || !std::isfinite(r.beam.m) ||
      !std::isfinite(r.beam.b)) {
    std::ostringstream os;
    os << "the record's frequency " << f << " Hz (at a step of " << dt
       << " s) gives a beam model out of range: m = " << r.beam.m << " kg, b = " << r.beam.b
       << " N s/m";
    detail::badBeamRecord(os.str());
  }
  return r;
}

}  // namespace cablestiff
