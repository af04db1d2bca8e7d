#pragma once
/// @file excitation.hpp
/// Excitation signals for frequency responses, as desired TCP motions x_nd(t) with their
/// first three derivatives: the logarithmic chirp of the frequency-response scenario
/// (docs/frequency-response.md), a linear chirp and a stepped sine. Each starts and ends
/// at rest through raised-cosine fades and lists its breakpoints (where the third
/// derivative jumps).

#include <algorithm>
#include <cmath>
#include <vector>

#include "cablestiff/trajectory.hpp"

namespace cablestiff {

namespace detail {

constexpr double kPi = 3.14159265358979323846;

/// A sin(ph(t)) under a raised-cosine fade of length `fade` at both ends of [0, length],
/// with its first three derivatives (Leibniz rule); w, w1, w2 are ph', ph'', ph'''.
inline Reference fadedSine(double amplitude, double t, double length, double fade, double ph, double w,
                           double w1, double w2) {
  const double s = std::sin(ph), c = std::cos(ph);
  const double g[4] = {s, c * w, -s * w * w + c * w1, -c * w * w * w - 3 * s * w * w1 + c * w2};
  // Window: 1, or 0.5 (1 - cos(pi tau / fade)) over a fade, tau from the nearer end.
  double h[4] = {1, 0, 0, 0};
  if (fade > 0 && (t < fade || t > length - fade)) {
    const bool in = t < fade;
    const double tau = in ? t : length - t, k = kPi / fade, sg = in ? 1.0 : -1.0;
    h[0] = 0.5 * (1 - std::cos(k * tau));
    h[1] = sg * 0.5 * k * std::sin(k * tau);
    h[2] = 0.5 * k * k * std::cos(k * tau);
    h[3] = -sg * 0.5 * k * k * k * std::sin(k * tau);
  }
  return {amplitude * h[0] * g[0], amplitude * (h[1] * g[0] + h[0] * g[1]),
          amplitude * (h[2] * g[0] + 2 * h[1] * g[1] + h[0] * g[2]),
          amplitude * (h[3] * g[0] + 3 * h[2] * g[1] + 3 * h[1] * g[2] + h[0] * g[3])};
}

inline void checkTime(double t) {
  if (std::isnan(t)) badTrajectory("time must not be NaN", t);
}

}  // namespace detail

/// Settings shared by the chirps: a sweep from f0 to f1 of `sweep` seconds including the
/// raised-cosine fade-in and fade-out of `fade` seconds, then `rest` seconds at 0.
struct SweepSettings {
  double amplitude = 0.01;  ///< [m]
  double f0 = 0.1;          ///< start frequency [Hz]
  double f1 = 50.0;         ///< end frequency [Hz]
  double sweep = 100.0;     ///< sweep duration including the fades [s]
  double fade = 0.5;        ///< fade-in and fade-out durations [s]
  double rest = 20.0;       ///< rest after the sweep [s]

  /// @throws std::invalid_argument for non-finite or inconsistent settings.
  void validate() const {
    const double v[] = {amplitude, f0, f1, sweep, fade, rest};
    for (double x : v)
      if (!std::isfinite(x)) detail::badTrajectory("chirp settings must be finite", x);
    if (!(f0 > 0) || !(f1 > f0)) detail::badTrajectory("chirp needs 0 < f0 < f1, f1", f1);
    if (!(sweep > 0)) detail::badTrajectory("chirp sweep must be > 0 s", sweep);
    if (!(fade >= 0) || !(2 * fade <= sweep)) detail::badTrajectory("chirp fade must be in [0, sweep/2]", fade);
    if (!(rest >= 0)) detail::badTrajectory("chirp rest must be >= 0 s", rest);
  }

  double duration() const { return sweep + rest; }

  /// The four fade ends: breakpoints, where the integrator restarts.
  std::vector<double> breakpoints() const { return {0.0, fade, sweep - fade, sweep}; }
};

/// Logarithmic chirp (its defaults: the frequency-response scenario): frequency
/// f0 e^{beta t}, beta = ln(f1 / f0) / sweep, so every decade gets the same time.
struct LogChirp : SweepSettings {
  Reference evaluate(double t, Side /*side*/ = Side::right) const {
    detail::checkTime(t);
    if (t <= 0 || t >= sweep) return {};
    // Phase ph = 2 pi f0 (e^{beta t} - 1) / beta, ph' = 2 pi f0 e^{beta t}.
    const double beta = std::log(f1 / f0) / sweep;
    const double w = 2 * detail::kPi * f0 * std::exp(beta * t);
    const double ph = 2 * detail::kPi * f0 * std::expm1(beta * t) / beta;
    return detail::fadedSine(amplitude, t, sweep, fade, ph, w, beta * w, beta * beta * w);
  }
  /// Instantaneous frequency at t within the sweep [Hz].
  double frequency(double t) const { return f0 * std::exp(std::log(f1 / f0) * t / sweep); }
};

/// Linear chirp: frequency f0 + (f1 - f0) t / sweep, the same time for every hertz.
struct LinearChirp : SweepSettings {
  Reference evaluate(double t, Side /*side*/ = Side::right) const {
    detail::checkTime(t);
    if (t <= 0 || t >= sweep) return {};
    // Phase ph = 2 pi (f0 t + rate t^2 / 2), ph' = 2 pi (f0 + rate t), ph'' = 2 pi rate.
    const double rate = (f1 - f0) / sweep;
    const double ph = 2 * detail::kPi * (f0 * t + 0.5 * rate * t * t);
    return detail::fadedSine(amplitude, t, sweep, fade, ph, 2 * detail::kPi * (f0 + rate * t),
                             2 * detail::kPi * rate, 0.0);
  }
  /// Instantaneous frequency at t within the sweep [Hz].
  double frequency(double t) const { return f0 + (f1 - f0) * t / sweep; }
};

/// Settings of a stepped sine. Each step is a sine of its frequency under a
/// raised-cosine fade-in and fade-out; after the fade-in it settles, then whole periods
/// are measured (estimateFrfSteppedSine in analysis/frf.hpp).
struct SteppedSineSettings {
  double amplitude = 0.01;     ///< [m]
  double fade_periods = 3;     ///< fade-in and fade-out of each step [periods]
  double settle_periods = 10;  ///< settling after the fade-in: the longer of these periods
  double settle_time = 2.0;    ///<   and this time [s] (lightly damped systems need long)
  double measure_periods = 10; ///< measured: whole periods, at least this many
  double measure_time = 1.0;   ///<   and at least this long [s]
};

/// A stepped sine through a list of frequencies, one step after the other.
class SteppedSine {
 public:
  /// One step: frequency and its instants [s].
  struct Step {
    double f;              ///< [Hz]
    double begin;          ///< start of the fade-in
    double measure_begin;  ///< start of the measured whole periods
    double measure_end;    ///< end of them
    double end;            ///< end of the fade-out
  };

  /// @throws std::invalid_argument for no frequency, a non-positive or non-finite
  ///   frequency or amplitude, or negative durations.
  explicit SteppedSine(const std::vector<double>& frequencies, const SteppedSineSettings& s = {})
      : settings_(s) {
    if (frequencies.empty()) detail::badTrajectory("stepped sine needs at least one frequency, count", 0);
    const double v[] = {s.amplitude, s.fade_periods, s.settle_periods, s.settle_time, s.measure_periods,
                        s.measure_time};
    for (double x : v)
      if (!std::isfinite(x) || x < 0) detail::badTrajectory("stepped sine settings must be finite and >= 0", x);
    if (!(s.measure_periods >= 1)) detail::badTrajectory("stepped sine must measure >= 1 period", s.measure_periods);
    double t = 0;
    for (double f : frequencies) {
      if (!std::isfinite(f) || !(f > 0)) detail::badTrajectory("stepped sine frequency must be > 0 Hz", f);
      const double T = 1 / f, fade = s.fade_periods * T;
      const double settle = std::max(s.settle_periods * T, s.settle_time);
      const double periods = std::ceil(std::max(s.measure_periods, s.measure_time * f) - 1e-9);
      const double m0 = t + fade + settle, m1 = m0 + periods * T;
      steps_.push_back({f, t, m0, m1, m1 + fade});
      t = m1 + fade;
    }
  }

  /// Logarithmically spaced frequencies, n >= 2 from f0 to f1 [Hz].
  static SteppedSine logarithmic(double f0, double f1, int n, const SteppedSineSettings& s = {}) {
    if (!(f0 > 0) || !(f1 > f0) || !std::isfinite(f1)) detail::badTrajectory("stepped sine needs 0 < f0 < f1, f1", f1);
    if (n < 2) detail::badTrajectory("stepped sine needs n >= 2 frequencies, n", n);
    std::vector<double> f;
    for (int i = 0; i < n; ++i) f.push_back(f0 * std::pow(f1 / f0, double(i) / (n - 1)));
    return SteppedSine(f, s);
  }

  const std::vector<Step>& steps() const { return steps_; }
  const SteppedSineSettings& settings() const { return settings_; }
  double duration() const { return steps_.back().end; }

  Reference evaluate(double t, Side /*side*/ = Side::right) const {
    detail::checkTime(t);
    if (t <= 0 || t >= duration()) return {};
    // The step holding t (at a step boundary both sides are at rest).
    const Step& s = *std::upper_bound(steps_.begin(), steps_.end(), t,
                                      [](double tt, const Step& st) { return tt < st.end; });
    const double tau = t - s.begin, w = 2 * detail::kPi * s.f;
    return detail::fadedSine(settings_.amplitude, tau, s.end - s.begin, settings_.fade_periods / s.f, w * tau,
                             w, 0.0, 0.0);
  }

  /// The fade ends of every step.
  std::vector<double> breakpoints() const {
    std::vector<double> b{0.0};
    for (const Step& s : steps_) {
      const double fade = settings_.fade_periods / s.f;
      b.insert(b.end(), {s.begin + fade, s.end - fade, s.end});
    }
    return b;
  }

 private:
  SteppedSineSettings settings_;
  std::vector<Step> steps_;
};

}  // namespace cablestiff
