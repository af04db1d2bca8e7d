#pragma once
/// @file analysis/frf.hpp
/// Frequency-response estimation from recorded input/output series (paper 4.1.1: "FFT
/// signal analysis for obtaining transfer function"): the whole-record ratio Y/X and the
/// Welch-averaged H1 = Sxy/Sxx with the magnitude-squared coherence
/// |Sxy|^2 / (Sxx Syy), and the stepped-sine estimate. FFTs through Eigen's FFT module
/// (Bluestein's algorithm on top of it for record lengths with a large prime factor).

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <unsupported/Eigen/FFT>

#include "cablestiff/analysis/frequency_response.hpp"
#include "cablestiff/excitation.hpp"

namespace cablestiff {

/// Welch settings (defaults: 20 s Hann segments with 50 % overlap).
struct WelchOptions {
  double segment = 20.0;  ///< segment length [s]
  double overlap = 0.5;   ///< fraction of a segment shared with the next, in [0, 1)
};

namespace detail {

[[noreturn]] inline void badRecord(const std::string& what) {
  throw std::invalid_argument("cablestiff: frequency response: " + what);
}

/// Checks the record and returns its sample period.
inline double checkRecord(const std::vector<double>& t, const std::vector<double>& x,
                          const std::vector<double>& y) {
  if (x.size() != t.size() || y.size() != t.size()) {
    std::ostringstream os;
    os << "records of unequal length: t " << t.size() << ", input " << x.size() << ", output " << y.size();
    badRecord(os.str());
  }
  if (t.size() < 4) badRecord("a record needs at least 4 samples, got " + std::to_string(t.size()));
  const double dt = (t.back() - t.front()) / (t.size() - 1);
  if (!(dt > 0) || !std::isfinite(dt)) badRecord("time must increase");
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double d = t[i] - t[i - 1];
    if (std::abs(d - dt) > 1e-6 * dt) {
      std::ostringstream os;
      os << "non-uniform sampling: step " << d << " s at sample " << i << " (t = " << t[i]
         << " s), the mean step is " << dt << " s";
      badRecord(os.str());
    }
  }
  for (std::size_t i = 0; i < t.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      std::ostringstream os;
      os << "non-finite sample " << i << " at t = " << t[i] << " s";
      badRecord(os.str());
    }
  return dt;
}

/// Largest prime factor of n >= 1 (1 for n = 1).
inline std::size_t largestPrimeFactor(std::size_t n) {
  std::size_t p = 1;
  for (std::size_t d = 2; d * d <= n; ++d)
    while (n % d == 0) n /= d, p = d;
  return n > 1 ? n : p;
}

/// The DFT Z_k = sum_n z_n exp(-2 pi i n k / N), k = 0..N-1. Eigen's FFT (kissfft)
/// costs O(N p) for a prime factor p of N (the default chirp's 120 001-sample record is
/// 7^2 * 31 * 79; what that costs: docs/performance.md); for a factor above 7 the DFT is
/// Bluestein's: with b_m = exp(i pi m^2 / N), Z_k = conj(b_k) sum_n (z_n conj(b_n))
/// b_(k-n), a convolution done by power-of-two FFTs, O(N log N).
inline std::vector<std::complex<double>> dft(const std::vector<std::complex<double>>& z) {
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> Z;
  const std::size_t N = z.size();
  if (largestPrimeFactor(N) <= 7) {
    fft.fwd(Z, z);
    return Z;
  }
  std::size_t M = 1;
  while (M < 2 * N - 1) M <<= 1;
  std::vector<std::complex<double>> b(N), a(M, 0.0), c(M, 0.0), A, C, conv;
  for (std::size_t m = 0; m < N; ++m) {
    const std::size_t q = static_cast<std::size_t>((static_cast<unsigned long long>(m) * m) % (2 * N));
    b[m] = std::polar(1.0, kPi * static_cast<double>(q) / static_cast<double>(N));  // m^2 mod 2N: exact phase
    a[m] = z[m] * std::conj(b[m]);
    c[m] = b[m];
    if (m > 0) c[M - m] = b[m];
  }
  fft.fwd(A, a);
  fft.fwd(C, c);
  for (std::size_t k = 0; k < M; ++k) A[k] *= C[k];
  fft.inv(conv, A);  // scaled by 1/M
  Z.resize(N);
  for (std::size_t k = 0; k < N; ++k) Z[k] = std::conj(b[k]) * conv[k];
  return Z;
}

/// The DFTs of two real series of one length from one complex DFT of z = x + i y:
/// X_k = (Z_k + conj Z_(N-k)) / 2, Y_k = (Z_k - conj Z_(N-k)) / 2i.
inline std::pair<std::vector<std::complex<double>>, std::vector<std::complex<double>>> dft(
    const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t N = x.size();
  std::vector<std::complex<double>> z(N);
  for (std::size_t n = 0; n < N; ++n) z[n] = {x[n], y[n]};
  const std::vector<std::complex<double>> Z = dft(z);
  std::vector<std::complex<double>> X(N), Y(N);
  for (std::size_t k = 0; k < N; ++k) {
    const std::complex<double> zc = std::conj(Z[k == 0 ? 0 : N - k]);
    X[k] = 0.5 * (Z[k] + zc);
    Y[k] = std::complex<double>(0.0, -0.5) * (Z[k] - zc);
  }
  return {std::move(X), std::move(Y)};
}

inline void checkBand(double fmin, double fmax, double resolution, double nyquist, const char* what) {
  if (!(fmin > 0) || !(fmax > fmin)) {
    std::ostringstream os;
    os << "band must satisfy 0 < fmin < fmax, got " << fmin << " to " << fmax << " Hz";
    badRecord(os.str());
  }
  if (fmax > nyquist) {
    std::ostringstream os;
    os << "fmax " << fmax << " Hz is above the Nyquist frequency " << nyquist << " Hz";
    badRecord(os.str());
  }
  if (resolution > fmin) {
    std::ostringstream os;
    os << what << " too short for the band: its resolution " << resolution << " Hz is coarser than fmin "
       << fmin << " Hz";
    badRecord(os.str());
  }
}

}  // namespace detail

/// Whole-record estimate H(f) = Y(f) / X(f) at every FFT bin in [fmin, fmax].
/// @throws std::invalid_argument for unequal lengths, non-uniform sampling, a record too
///   short for fmin (resolution 1/T > fmin), fmax above Nyquist, or a zero input spectrum
///   at a bin of the band.
inline FrequencyResponse estimateFrfWholeRecord(const std::vector<double>& t, const std::vector<double>& x,
                                                const std::vector<double>& y, double fmin, double fmax) {
  const double dt = detail::checkRecord(t, x, y);
  const std::size_t n = t.size();
  detail::checkBand(fmin, fmax, 1.0 / (n * dt), 0.5 / dt, "the record is");
  const auto [X, Y] = detail::dft(x, y);
  FrequencyResponse r;
  double xmax = 0;
  for (std::size_t k = 1; k <= n / 2; ++k) xmax = std::max(xmax, std::abs(X[k]));
  for (std::size_t k = 1; k <= n / 2; ++k) {
    const double f = k / (n * dt);
    if (f < fmin || f > fmax) continue;
    if (!(std::abs(X[k]) > 1e-12 * xmax)) {
      std::ostringstream os;
      os << "the input spectrum is zero at " << f << " Hz: the input does not excite the band";
      detail::badRecord(os.str());
    }
    r.f.push_back(f);
    r.H.push_back(Y[k] / X[k]);
  }
  return r;
}

/// Welch-averaged H1 = Sxy / Sxx with coherence |Sxy|^2 / (Sxx Syy), Hann segments.
/// @throws std::invalid_argument as estimateFrfWholeRecord, for a segment longer than the
///   record or too short for fmin, or a bad overlap.
inline FrequencyResponse estimateFrfWelch(const std::vector<double>& t, const std::vector<double>& x,
                                          const std::vector<double>& y, double fmin, double fmax,
                                          const WelchOptions& w = {}) {
  const double dt = detail::checkRecord(t, x, y);
  if (!(w.overlap >= 0 && w.overlap < 1)) detail::badRecord("overlap must be in [0, 1)");
  const std::size_t L = static_cast<std::size_t>(std::llround(w.segment / dt));
  if (!(w.segment > 0) || L < 4 || L > t.size()) {
    std::ostringstream os;
    os << "Welch segment of " << w.segment << " s does not fit the record of " << t.size() * dt << " s";
    detail::badRecord(os.str());
  }
  detail::checkBand(fmin, fmax, 1.0 / (L * dt), 0.5 / dt, "the Welch segment is");
  const std::size_t step = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(L * (1 - w.overlap))));
  std::vector<double> window(L);
  for (std::size_t i = 0; i < L; ++i) window[i] = 0.5 - 0.5 * std::cos(2 * 3.14159265358979323846 * i / L);
  const std::size_t bins = L / 2 + 1;
  std::vector<double> Sxx(bins, 0.0), Syy(bins, 0.0);
  std::vector<std::complex<double>> Sxy(bins, 0.0);
  Eigen::FFT<double> fft;
  std::vector<double> xs(L), ys(L);
  std::vector<std::complex<double>> X, Y;
  for (std::size_t s = 0; s + L <= t.size(); s += step) {
    for (std::size_t i = 0; i < L; ++i) {
      xs[i] = window[i] * x[s + i];
      ys[i] = window[i] * y[s + i];
    }
    fft.fwd(X, xs);
    fft.fwd(Y, ys);
    for (std::size_t k = 0; k < bins; ++k) {
      Sxx[k] += std::norm(X[k]);
      Syy[k] += std::norm(Y[k]);
      Sxy[k] += std::conj(X[k]) * Y[k];
    }
  }
  double smax = 0;
  for (double v : Sxx) smax = std::max(smax, v);
  FrequencyResponse r;
  for (std::size_t k = 1; k < bins; ++k) {
    const double f = k / (L * dt);
    if (f < fmin || f > fmax) continue;
    if (!(Sxx[k] > 1e-24 * smax)) {
      std::ostringstream os;
      os << "the input spectrum is zero at " << f << " Hz: the input does not excite the band";
      detail::badRecord(os.str());
    }
    r.f.push_back(f);
    r.H.push_back(Sxy[k] / Sxx[k]);
    r.coherence.push_back(Syy[k] > 0 ? std::norm(Sxy[k]) / (Sxx[k] * Syy[k]) : 0.0);
  }
  return r;
}

/// Stepped-sine estimate: at each step's frequency f, H = Y / X of the Hann-weighted
/// Fourier coefficients at f over the step's measured whole periods (the weighting
/// suppresses the leakage of a window that is not a whole number of samples).
/// @throws std::invalid_argument as estimateFrfWholeRecord, or if the record does not
///   cover a step's measured periods with at least 8 samples per period.
inline FrequencyResponse estimateFrfSteppedSine(const std::vector<double>& t, const std::vector<double>& x,
                                                const std::vector<double>& y, const SteppedSine& excitation) {
  const double dt = detail::checkRecord(t, x, y);
  FrequencyResponse r;
  for (const SteppedSine::Step& s : excitation.steps()) {
    if (s.measure_begin < t.front() - 1e-9 * dt || s.measure_end > t.back() + 1e-9 * dt || s.f * 8 * dt > 1) {
      std::ostringstream os;
      os << "the record (" << t.front() << " to " << t.back() << " s, step " << dt
         << " s) does not cover the step at " << s.f << " Hz (" << s.measure_begin << " to " << s.measure_end
         << " s) with 8 samples per period";
      detail::badRecord(os.str());
    }
    const auto i0 = static_cast<std::size_t>(std::ceil((s.measure_begin - t.front()) / dt - 1e-9));
    const auto i1 = static_cast<std::size_t>(std::floor((s.measure_end - t.front()) / dt + 1e-9));
    const double w = 2 * detail::kPi * s.f, span = s.measure_end - s.measure_begin;
    std::complex<double> X = 0, Y = 0;
    for (std::size_t i = i0; i <= i1; ++i) {
      const double hann = 0.5 - 0.5 * std::cos(2 * detail::kPi * (t[i] - s.measure_begin) / span);
      const std::complex<double> e = std::polar(hann, -w * t[i]);
      X += x[i] * e;
      Y += y[i] * e;
    }
    if (!(std::abs(X) > 0)) {
      std::ostringstream os;
      os << "the input is zero at " << s.f << " Hz";
      detail::badRecord(os.str());
    }
    r.f.push_back(s.f);
    r.H.push_back(Y / X);
  }
  return r;
}

}  // namespace cablestiff
