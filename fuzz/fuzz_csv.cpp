// libFuzzer target: readCsv (io/csv.hpp) on arbitrary text. An accepted series
// must hold finite numbers or NaN in columns of equal length, and what writeCsv writes
// must read back with the same names, the same bits and NaN where it was NaN.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cablestiff/io/csv.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size) {
  using namespace cablestiff;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  Series t;
  try {
    t = readCsv(in, "fuzz");
  } catch (const std::invalid_argument&) {
    return 0;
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
