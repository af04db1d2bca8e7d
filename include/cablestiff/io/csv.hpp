#pragma once
/// @file io/csv.hpp
/// A Series (series.hpp) as CSV: a header line of the column names (units in brackets),
/// then one row per sample, numbers with 17 significant digits so that a round trip is
/// exact (subnormal numbers included). A name with a comma, a quote or spaces at its ends
/// is written in double quotes (RFC 4180). Reading checks every line and names the
/// offending one.

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cablestiff/series.hpp"

namespace cablestiff {

namespace detail::csv {
inline std::string trimmed(const std::string& v) {
  const auto b = v.find_first_not_of(" \t\r"), e = v.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : v.substr(b, e - b + 1);
}
inline std::vector<std::string> split(const std::string& l) {
  std::vector<std::string> f;
  std::size_t a = 0;
  while (true) {
    const std::size_t b = l.find(',', a);
    f.push_back(l.substr(a, b - a));  // to the end if there is no comma (b - a >= the rest)
    if (b == std::string::npos) return f;
    a = b + 1;
  }
}
// A name in double quotes (doubled inside) where a comma or a quote would break the line
// or spaces at its ends would be trimmed away.
inline std::string quoted(const std::string& name) {
  if (name.find_first_of(",\"") == std::string::npos && trimmed(name) == name) return name;
  std::string q = "\"";
  for (char c : name) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
// The header's names, trimmed; a field that starts with a quote runs to its closing quote.
template <class Fail>
inline std::vector<std::string> headerFields(const std::string& l, const Fail& fail) {
  std::vector<std::string> names;
  std::size_t i = 0;
  while (true) {
    while (i < l.size() && (l[i] == ' ' || l[i] == '\t')) ++i;
    std::string name;
    if (i < l.size() && l[i] == '"') {
      for (++i;; ++i) {
        if (i >= l.size()) fail("unterminated quoted column name in the header");
        if (l[i] == '"') {
          if (i + 1 < l.size() && l[i + 1] == '"') {
            name += '"', ++i;
            continue;
          }
          break;
        }
        name += l[i];
      }
      ++i;  // past the closing quote: only spaces may follow before the comma
      const std::size_t b = l.find(',', i);
      if (!trimmed(l.substr(i, b - i)).empty())
        fail("text after a quoted column name in the header");
      i = b;
    } else {
      const std::size_t b = l.find(',', i);
      name = trimmed(l.substr(i, b - i));
      i = b;
    }
    names.push_back(name);
    if (i == std::string::npos) return names;
    ++i;
  }
}
// A number taking the whole field, by strtod: finite, or "nan" (a value a series does not
// have: a current in position mode, an estimate the observer does not make), read as a
// quiet NaN; its ERANGE on a subnormal or an underflow to zero is accepted (the value is
// the nearest double), an overflow or an infinity is not.
inline bool parseNumber(const std::string& v, double& x) {
  if (v.empty()) return false;
  char* end = nullptr;
  x = std::strtod(v.c_str(), &end);
  if (std::isnan(x)) x = std::numeric_limits<double>::quiet_NaN();
  return end == v.c_str() + v.size() && !std::isinf(x);
}
}  // namespace detail::csv

/// A series read from CSV with the line each row came from, so that a check of its values
/// can name the line: blank lines are skipped, so row r is not always line r + 2.
struct CsvTable {
  std::string source;    ///< the file's path or the stream's name
  long header_line = 0;  ///< 1-based
  std::vector<long> lines;  ///< lines[r]: the 1-based line of row r
  Series series;

  /// "cablestiff: <source>:<line>: " for row `row`, or for the header line when row < 0;
  /// "cablestiff: <source>: row <row + 1>: " for a row `lines` does not hold (a table
  /// built or changed by hand).
  std::string at(long row) const {
    if (row >= 0 && static_cast<std::size_t>(row) >= lines.size())
      return "cablestiff: " + source + ": row " + std::to_string(row + 1) + ": ";
    const long line = row < 0 ? header_line : lines[static_cast<std::size_t>(row)];
    return "cablestiff: " + source + ":" + std::to_string(line) + ": ";
  }
};

/// Reads a series: a header line, then rows of as many numbers as there are names (finite,
/// or nan for a value the series does not have, as writeCsv writes it).
/// @param source a name for error messages (the file's path)
/// @throws std::invalid_argument with the line number for a malformed line (wrong field
///   count, a field that is neither a finite number nor nan) or an empty input.
inline CsvTable readCsvTable(std::istream& is, const std::string& source = "input") {
  using namespace detail::csv;
  CsvTable t;
  t.source = source;
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::string line;
  long number = 0;
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument("cablestiff: " + source + ":" + std::to_string(number) + ": " + what);
  };
  while (std::getline(is, line)) {
    ++number;
    if (trimmed(line).empty()) continue;
    if (names.empty()) {
      names = headerFields(line, fail);
      for (const std::string& n : names)
        if (n.empty()) fail("empty column name in the header");
      columns.resize(names.size());
      t.header_line = number;
      continue;
    }
    const std::vector<std::string> f = split(line);
    if (f.size() != names.size())
      fail("expected " + std::to_string(names.size()) + " fields, got " + std::to_string(f.size()));
    for (std::size_t j = 0; j < f.size(); ++j) {
      const std::string v = trimmed(f[j]);
      double x = 0;
      if (!parseNumber(v, x))
        fail("field " + std::to_string(j + 1) + " ('" + names[j] + "') is not a finite number or nan: '" + v + "'");
      columns[j].push_back(x);
    }
    t.lines.push_back(number);
  }
  if (names.empty()) throw std::invalid_argument("cablestiff: " + source + ": no header line");
  for (std::size_t j = 0; j < names.size(); ++j) t.series.add(std::move(names[j]), std::move(columns[j]));
  return t;
}

/// Reads a table from a file. @throws std::runtime_error if it cannot be opened.
inline CsvTable readCsvTable(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cablestiff: cannot open '" + path + "' for reading");
  return readCsvTable(f, path);
}

/// The series of readCsvTable. @throws as readCsvTable.
inline Series readCsv(std::istream& is, const std::string& source = "input") {
  return readCsvTable(is, source).series;
}

/// Reads a series from a file. @throws std::runtime_error if it cannot be opened.
inline Series readCsv(const std::string& path) { return readCsvTable(path).series; }

/// Writes the series to `os`.
inline void writeCsv(const Series& s, std::ostream& os) {
  for (std::size_t j = 0; j < s.cols(); ++j) os << (j ? "," : "") << detail::csv::quoted(s.names()[j]);
  os << '\n' << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (std::size_t i = 0; i < s.rows(); ++i) {
    for (std::size_t j = 0; j < s.cols(); ++j) os << (j ? "," : "") << s.column(j)[i];
    os << '\n';
  }
}

/// Writes the series to a file. @throws std::runtime_error naming the path on failure.
inline void writeCsv(const Series& s, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cablestiff: cannot open '" + path + "' for writing");
  writeCsv(s, f);
  if (!f) throw std::runtime_error("cablestiff: writing '" + path + "' failed");
}

}  // namespace cablestiff
