// libFuzzer target: readCsvTable (io/csv.hpp) on arbitrary text. An accepted series
// must hold finite numbers or NaN in columns of equal length, a line for each row, and
// what writeCsv writes must read back with the same names, the same bits and NaN where it
// was NaN. The table as a frequency response (io/frf_csv.hpp): accepted, its frequencies
// are finite, positive and increasing and its values finite.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cablestiff/io/csv.hpp"
#include "cablestiff/io/frf_csv.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size) {
  using namespace cablestiff;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  CsvTable table;
  try {
    table = readCsvTable(in, "fuzz");
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const Series& t = table.series;
  if (table.lines.size() != t.rows()) fuzz::fail("row lines", double(table.lines.size()));
  try {
    const FrequencyResponse r = frequencyResponseFrom(table);
    for (std::size_t i = 0; i < r.f.size(); ++i) {
      fuzz::requireFinite("frequency", r.f[i]);
      if (!(r.f[i] > 0) || (i > 0 && !(r.f[i] > r.f[i - 1]))) fuzz::fail("frequency order", r.f[i]);
      fuzz::requireFinite("Re G", r.H[i].real());
      fuzz::requireFinite("Im G", r.H[i].imag());
    }
  } catch (const std::invalid_argument&) {
  }
  for (std::size_t j = 0; j < t.cols(); ++j) {
    if (t.column(j).size() != t.rows()) fuzz::fail("column length", double(t.column(j).size()));
    for (double v : t.column(j))
      if (!std::isnan(v)) fuzz::requireFinite("value", v);
  }
  std::stringstream out;
  writeCsv(t, out);
  const Series back = readCsv(out, "round trip");
  if (back.names() != t.names()) fuzz::fail("names round trip", double(back.cols()));
  if (back.rows() != t.rows()) fuzz::fail("rows round trip", double(back.rows()));
  for (std::size_t j = 0; j < t.cols(); ++j)
    for (std::size_t i = 0; i < t.rows(); ++i)
      if (std::isnan(t.column(j)[i])) {
        if (!std::isnan(back.column(j)[i])) fuzz::fail("NaN round trip", back.column(j)[i]);
      } else {
        fuzz::requireSameBits("value round trip", t.column(j)[i], back.column(j)[i]);
      }
  return 0;
}
