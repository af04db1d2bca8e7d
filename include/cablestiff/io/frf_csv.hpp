#pragma once
/// @file io/frf_csv.hpp
/// A frequency response as CSV (io/csv.hpp): a column of frequencies [Hz], increasing,
/// and the response's real and imaginary parts, one row per frequency; by default the
/// columns "f [Hz]", "Re G [m/N]", "Im G [m/N]" of a compliance at the tool, which the
/// chatter analysis reads (analysis/chatter.hpp). Reading names the file, line and column
/// of a frequency that is not positive or does not increase and of a value that is not
/// finite, and the header's line for a missing column or one in another unit.

#include <cmath>
#include <complex>
#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cablestiff/analysis/frequency_response.hpp"
#include "cablestiff/io/csv.hpp"
#include "cablestiff/series.hpp"

namespace cablestiff {

/// The names of a response's columns (each found as Series::operator[] finds it, with or
/// without a unit in brackets) and the response's unit; the frequency's unit is Hz.
struct FrfColumns {
  std::string f = "f";
  std::string re = "Re G";
  std::string im = "Im G";
  std::string unit = "m/N";  ///< of Re and Im: a column with another unit in its name is refused
};

/// The response in table `t`.
/// @throws std::invalid_argument naming the source and line: a missing column or one in
///   another unit (the header's line), a frequency that is not finite and > 0 or not above
///   the one before, a real or imaginary part that is not finite (the row's line and the
///   column's number and name), the real and imaginary parts in one column, or no rows.
inline FrequencyResponse frequencyResponseFrom(const CsvTable& t, const FrfColumns& c = {}) {
  const Series& s = t.series;
  const auto column = [&](const std::string& name, const std::string& unit) {
    if (!s.has(name))
      throw std::invalid_argument(t.at(-1) + "no column '" + name + "' (the header has " + s.quotedNames() + ")");
    const std::size_t j = s.columnIndex(name);
    const std::string u = s.unit(name);
    if (!u.empty() && u != unit)
      throw std::invalid_argument(t.at(-1) + "column " + std::to_string(j + 1) + " ('" + s.names()[j] +
                                  "') is in " + u + ", expected " + unit);
    return j;
  };
  const std::size_t jf = column(c.f, "Hz"), jr = column(c.re, c.unit), ji = column(c.im, c.unit);
  if (jf == jr || jf == ji || jr == ji)
    throw std::invalid_argument(t.at(-1) + "the frequency, real and imaginary parts need three columns, got '" + c.f +
                                "', '" + c.re + "' and '" + c.im + "' in columns " + std::to_string(jf + 1) + ", " +
                                std::to_string(jr + 1) + " and " + std::to_string(ji + 1));
  // Throws "<source>:<line>: column <j> ('<name>'): <parts...>" for row `row`.
  const auto fail = [&](std::size_t row, std::size_t j, const auto&... parts) {
    std::ostringstream os;
    os.precision(17);
    os << t.at(static_cast<long>(row)) << "column " << j + 1 << " ('" << s.names()[j] << "'): ";
    (os << ... << parts);
    throw std::invalid_argument(os.str());
  };
  if (s.rows() == 0) throw std::invalid_argument(t.at(-1) + "the response has no rows");
  FrequencyResponse r;
  for (std::size_t row = 0; row < s.rows(); ++row) {
    const double f = s.column(jf)[row], re = s.column(jr)[row], im = s.column(ji)[row];
    if (!std::isfinite(f) || !(f > 0)) fail(row, jf, "the frequency ", f, " Hz must be > 0 and finite");
    if (row > 0 && !(f > r.f.back())) fail(row, jf, f, " Hz is not above the previous row's ", r.f.back(), " Hz");
    if (!std::isfinite(re)) fail(row, jr, "not finite: ", re);
    if (!std::isfinite(im)) fail(row, ji, "not finite: ", im);
    r.f.push_back(f);
    r.H.emplace_back(re, im);
  }
  return r;
}

/// The response in the CSV file at `path`. @throws as readCsvTable and frequencyResponseFrom.
inline FrequencyResponse readFrequencyResponse(const std::string& path, const FrfColumns& c = {}) {
  return frequencyResponseFrom(readCsvTable(path), c);
}

/// `r` as the table frequencyResponseFrom reads (writeCsv writes it with 17 digits, so
/// that the round trip is exact).
inline Series frequencyResponseSeries(const FrequencyResponse& r, const FrfColumns& c = {}) {
  std::vector<double> re, im;
  for (const std::complex<double>& h : r.H) re.push_back(h.real()), im.push_back(h.imag());
  Series s;
  s.add(c.f + " [Hz]", r.f).add(c.re + " [" + c.unit + "]", re).add(c.im + " [" + c.unit + "]", im);
  return s;
}

}  // namespace cablestiff
