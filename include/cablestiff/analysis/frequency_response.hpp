#pragma once
/// @file analysis/frequency_response.hpp
/// A frequency response on a frequency grid: what the estimators (analysis/frf.hpp) and
/// the linear models (analysis/linear.hpp) give, and what io/frf_csv.hpp reads and writes.
/// The standard library only.

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace cablestiff {

/// A frequency response on a frequency grid.
struct FrequencyResponse {
  std::vector<double> f;                  ///< frequency [Hz]
  std::vector<std::complex<double>> H;    ///< output / input
  std::vector<double> coherence;          ///< magnitude-squared coherence (Welch); empty otherwise

  static double db(std::complex<double> h) { return 20 * std::log10(std::abs(h)); }
  static double degrees(std::complex<double> h) { return std::arg(h) * 180 / 3.14159265358979323846; }
  std::vector<double> magnitudeDb() const {
    std::vector<double> m;
    for (auto h : H) m.push_back(db(h));
    return m;
  }
  std::vector<double> phaseDeg() const {
    std::vector<double> p;
    for (auto h : H) p.push_back(degrees(h));
    return p;
  }
  /// The largest |20 log10 |H|| on the grid [dB] (0 dB: balanced).
  double maxAbsDb() const {
    double m = 0;
    for (auto h : H) m = std::max(m, std::abs(db(h)));
    return m;
  }
  /// The largest magnitude difference to `other` on the same grid [dB].
  /// @throws std::invalid_argument for responses of different lengths.
  double maxDbDifference(const FrequencyResponse& other) const {
    if (other.H.size() != H.size())
      throw std::invalid_argument("cablestiff: comparing frequency responses of different lengths");
    double m = 0;
    for (std::size_t i = 0; i < H.size(); ++i) m = std::max(m, std::abs(db(H[i]) - db(other.H[i])));
    return m;
  }
};

}  // namespace cablestiff
