#pragma once
/// @file disturbance.hpp
/// External forces on the tool tip (TCP) along +x [N], the disturbance the cables are
/// there to resist (paper, abstract: "random exciting by the external force effects"):
/// a step, a harmonic force, a band-limited random force with a seed, any excitation of
/// excitation.hpp read as a force, or a user function (e.g. a milling force). They act on
/// the plant only: the controller and observer do not know them.

#include <cmath>
#include <complex>
#include <cstdint>
#include <functional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include <unsupported/Eigen/FFT>

#include "cablestiff/excitation.hpp"

namespace cablestiff {

/// A force on the tip as a function of time, f(t) [N], with the instants where it jumps
/// (the integrators stop and restart there). Default: no force.
class TipForce {
 public:
  TipForce() = default;
  /// @param f           callable double(double t) [N]
  /// @param breakpoints where f or its derivatives jump [s]
  template <class F>
  explicit TipForce(F f, std::vector<double> breakpoints = {})
      : f_(std::move(f)), breakpoints_(std::move(breakpoints)) {}

  /// An excitation of excitation.hpp (or any trajectory) read as a force: f(t) = u(t).x [N].
  template <class Excitation>
  static TipForce following(Excitation u) {
    std::vector<double> b = u.breakpoints();
    return TipForce([u = std::move(u)](double t) { return u.evaluate(t).x; }, std::move(b));
  }

  double operator()(double t) const { return f_ ? f_(t) : 0.0; }
  const std::vector<double>& breakpoints() const { return breakpoints_; }
  /// Whether any force is set.
  bool active() const { return static_cast<bool>(f_); }

 private:
  std::function<double(double)> f_;
  std::vector<double> breakpoints_;
};

/// F for t >= t_on, 0 before.
inline TipForce stepForce(double amplitude, double t_on = 0.0) {
  return TipForce([=](double t) { return t >= t_on ? amplitude : 0.0; }, {t_on});
}

/// F sin(2 pi f t + phase).
inline TipForce harmonicForce(double amplitude, double frequency_hz, double phase = 0.0) {
  return TipForce([=](double t) { return amplitude * std::sin(2 * detail::kPi * frequency_hz * t + phase); });
}

/// A band-limited random force: equal power at every frequency from 1/period up to
/// `bandwidth`, random phases from the seed (a multisine, Gaussian in its amplitude
/// distribution), periodic with the period, scaled to the given RMS.
struct RandomForceSettings {
  double rms = 1.0;          ///< [N]
  double bandwidth = 50.0;   ///< highest frequency [Hz]
  double period = 20.0;      ///< the signal repeats after this many seconds [s]
  std::uint64_t seed = 1;
};

namespace detail {
[[noreturn]] inline void badForce(const char* what, double v) {
  std::ostringstream os;
  os << "cablestiff: random force " << what << " must be > 0 and finite, got " << v;
  throw std::invalid_argument(os.str());
}
}  // namespace detail

/// The random force of `s`, sampled at 10 points per period of its highest frequency
/// and interpolated by Catmull-Rom cubics (continuous with its rate: no breakpoints).
/// The same seed gives the same force on every platform (the phases come from the
/// raw mt19937_64 stream).
/// @throws std::invalid_argument for a non-positive or non-finite setting.
inline TipForce randomForce(const RandomForceSettings& s) {
  if (!(s.rms > 0) || !std::isfinite(s.rms)) detail::badForce("rms", s.rms);
  if (!(s.bandwidth > 0) || !std::isfinite(s.bandwidth)) detail::badForce("bandwidth", s.bandwidth);
  if (!(s.period * s.bandwidth > 1) || !std::isfinite(s.period))
    detail::badForce("period (longer than 1/bandwidth)", s.period);
  std::size_t n = 16;
  while (static_cast<double>(n) < 10 * s.bandwidth * s.period) n <<= 1;
  const double dt = s.period / static_cast<double>(n);
  const std::size_t kmax = static_cast<std::size_t>(s.bandwidth * s.period);
  std::mt19937_64 gen(s.seed);
  std::vector<std::complex<double>> spectrum(n, 0.0);
  for (std::size_t k = 1; k <= kmax && k < n / 2; ++k) {
    const double phase = 2 * detail::kPi * static_cast<double>(gen() >> 11) * 0x1.0p-53;
    spectrum[k] = std::polar(1.0, phase);
    spectrum[n - k] = std::conj(spectrum[k]);
  }
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> series;
  fft.inv(series, spectrum);
  std::vector<double> v(n);
  double sum2 = 0;
  for (std::size_t i = 0; i < n; ++i) sum2 += series[i].real() * series[i].real();
  const double scale = s.rms / std::sqrt(sum2 / static_cast<double>(n));
  for (std::size_t i = 0; i < n; ++i) v[i] = scale * series[i].real();
  return TipForce([v = std::move(v), dt, n](double t) {
    const double u = t / dt;
    const double fl = std::floor(u);
    const double a = u - fl;
    const long i = static_cast<long>(fl);
    const auto at = [&](long j) { return v[static_cast<std::size_t>(((j % long(n)) + long(n)) % long(n))]; };
    const double p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
    return p1 + 0.5 * a * (p2 - p0 + a * (2 * p0 - 5 * p1 + 4 * p2 - p3 + a * (3 * (p1 - p2) + p3 - p0)));
  });
}

}  // namespace cablestiff
