#pragma once
/// @file identification/signal.hpp
/// Signal tools for identification from sampled records (paper 2.1.2: "numeric time
/// derivative is amended with non-causal zero-phase low pass data filtering"):
/// a Butterworth low-pass designed here (bilinear transform with pre-warping, as
/// second-order sections), zero-phase forward-backward filtering with odd-reflection
/// padding and steady-state initial conditions (like MATLAB/SciPy `filtfilt`), and
/// fourth-order finite-difference derivatives.

#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace cablestiff {

namespace detail {
[[noreturn]] inline void badSignal(const std::string& what, double got) {
  std::ostringstream os;
  os << "cablestiff: signal " << what << ", got " << got;
  throw std::invalid_argument(os.str());
}
}  // namespace detail

/// One second-order section y = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2) x.
struct Biquad {
  double b0, b1, b2, a1, a2;
  double dcGain() const { return (b0 + b1 + b2) / (1 + a1 + a2); }
};

/// A digital Butterworth low-pass of even order as a cascade of second-order sections.
class ButterworthLowPass {
 public:
  /// @param order even filter order >= 2 (the forward-backward pass doubles it)
  /// @param cutoff -3 dB frequency of one pass [Hz], 0 < cutoff < fs / 2
  /// @param fs sampling frequency [Hz]
  ButterworthLowPass(int order, double cutoff, double fs) : order_(order), cutoff_(cutoff), fs_(fs) {
    if (order < 2 || order % 2 != 0 || order > 16) detail::badSignal("Butterworth order must be even, 2 to 16", order);
    if (!std::isfinite(fs) || !(fs > 0)) detail::badSignal("sampling frequency must be > 0 Hz", fs);
    if (!std::isfinite(cutoff) || !(cutoff > 0) || !(cutoff < fs / 2))
      detail::badSignal("cut-off must lie between 0 and fs/2 = " + std::to_string(fs / 2) + " Hz", cutoff);
    const double pi = 3.14159265358979323846;
    // Pre-warped analogue cut-off; the bilinear transform s = 2 fs (z - 1)/(z + 1) maps it to `cutoff`.
    const double K = std::tan(pi * cutoff / fs);
    for (int k = 0; k < order / 2; ++k) {
      // Analogue pole pair s^2 + 2 cos(theta) s + 1 (normalised), theta = pi (2k + 1) / (2 order).
      const double c = 2 * std::cos(pi * (2 * k + 1) / (2.0 * order));
      const double d = 1 + c * K + K * K;
      sections_.push_back({K * K / d, 2 * K * K / d, K * K / d, 2 * (K * K - 1) / d, (1 - c * K + K * K) / d});
    }
  }

  int order() const { return order_; }
  double cutoff() const { return cutoff_; }
  double samplingFrequency() const { return fs_; }
  const std::vector<Biquad>& sections() const { return sections_; }

  /// |H(e^{j 2 pi f / fs})| of one pass.
  double gain(double f) const {
    const std::complex<double> z = std::polar(1.0, -2 * 3.14159265358979323846 * f / fs_);  // z^-1
    std::complex<double> h = 1;
    for (const Biquad& s : sections_) h *= (s.b0 + s.b1 * z + s.b2 * z * z) / (1.0 + s.a1 * z + s.a2 * z * z);
    return std::abs(h);
  }

  /// One causal pass (transposed direct form II), starting in the steady state of x[0].
  void filterInPlace(std::vector<double>& x) const {
    if (x.empty()) return;
    double u0 = x[0];
    for (const Biquad& s : sections_) {
      const double y0 = s.dcGain() * u0;
      double z2 = s.b2 * u0 - s.a2 * y0, z1 = s.b1 * u0 - s.a1 * y0 + z2;
      for (double& v : x) {
        const double in = v, out = s.b0 * in + z1;
        z1 = s.b1 * in - s.a1 * out + z2;
        z2 = s.b2 * in - s.a2 * out;
        v = out;
      }
      u0 = y0;
    }
  }

 private:
  int order_;
  double cutoff_, fs_;
  std::vector<Biquad> sections_;
};

/// filtfilt's default reflection at each end [samples]: three periods of the cut-off, at
/// least 3 (order + 1). SciPy's `filtfilt` and `sosfiltfilt` reflect 3 x (filter length)
/// = 3 (order + 1) samples, 15 for order 4 (MATLAB's filtfilt 3 order), whatever the cut-off;
/// against three periods (75 samples for 40 Hz at 1 kHz) that leaves a filter's start
/// transient of about one period of the cut-off inside the record's ends.
inline long filtfiltPadding(const ButterworthLowPass& f) {
  return std::max<long>(3 * (f.order() + 1), std::lround(3 * f.samplingFrequency() / f.cutoff()));
}

/// Zero-phase filtering: forward and backward passes over the record extended at both
/// ends by its odd reflection (2 x(0) - x(k)), each pass started in its steady state
/// (as SciPy's: pass pad = 3 (order + 1) for its result); the magnitude response is the
/// pass's squared, the phase is zero.
/// @param pad samples of reflection at each end; < 0: filtfiltPadding(f); shortened to
///   the record's length minus 1.
/// @throws std::invalid_argument for a record shorter than 2 samples or non-finite samples.
inline std::vector<double> filtfilt(const ButterworthLowPass& f, const std::vector<double>& x, long pad = -1) {
  const long n = static_cast<long>(x.size());
  if (n < 2) detail::badSignal("record to filter needs at least 2 samples, count", n);
  for (long i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) detail::badSignal("sample " + std::to_string(i) + " is not finite", x[i]);
  if (pad < 0) pad = filtfiltPadding(f);
  pad = std::min(pad, n - 1);
  std::vector<double> y;
  y.reserve(n + 2 * pad);
  for (long k = pad; k >= 1; --k) y.push_back(2 * x[0] - x[k]);
  y.insert(y.end(), x.begin(), x.end());
  for (long k = 1; k <= pad; ++k) y.push_back(2 * x[n - 1] - x[n - 1 - k]);
  f.filterInPlace(y);
  std::vector<double> r(y.rbegin(), y.rend());
  f.filterInPlace(r);
  return std::vector<double>(r.rbegin() + pad, r.rbegin() + pad + n);
}

/// First derivative of uniformly sampled x (step dt [s]): fourth-order central
/// differences (f(-2) - 8 f(-1) + 8 f(1) - f(2)) / (12 dt) inside, fourth-order one-sided
/// stencils at the two samples of each end. Error about dt^4 / 30 |x^(5)| inside.
/// @throws std::invalid_argument for fewer than 5 samples or a bad step.
inline std::vector<double> derivative(const std::vector<double>& x, double dt) {
  const std::size_t n = x.size();
  if (n < 5) detail::badSignal("derivative needs at least 5 samples, count", n);
  if (!std::isfinite(dt) || !(dt > 0)) detail::badSignal("sample step must be > 0 s", dt);
  std::vector<double> d(n);
  for (std::size_t i = 2; i + 2 < n; ++i) d[i] = (x[i - 2] - 8 * x[i - 1] + 8 * x[i + 1] - x[i + 2]) / (12 * dt);
  // One-sided: f'(0) = (-25 f0 + 48 f1 - 36 f2 + 16 f3 - 3 f4) / 12, f'(1) = (-3 f0 - 10 f1 + 18 f2 - 6 f3 + f4) / 12.
  const auto ends = [&](auto at, double sign, std::size_t i0, std::size_t i1) {
    d[i0] = sign * (-25 * at(0) + 48 * at(1) - 36 * at(2) + 16 * at(3) - 3 * at(4)) / (12 * dt);
    d[i1] = sign * (-3 * at(0) - 10 * at(1) + 18 * at(2) - 6 * at(3) + at(4)) / (12 * dt);
  };
  ends([&](std::size_t k) { return x[k]; }, 1.0, 0, 1);
  ends([&](std::size_t k) { return x[n - 1 - k]; }, -1.0, n - 1, n - 2);
  return d;
}

}  // namespace cablestiff
