#pragma once
/// @file io/csv.hpp
/// Column tables as CSV: a header line of names with units in brackets, then one row per
/// sample, numbers with 17 significant digits so that a round trip is exact (subnormal
/// numbers included). A name with a comma, a quote or spaces at its ends is written in
/// double quotes (RFC 4180). Reading checks every line and names the offending one.

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace cablestiff {

/// A table of named numeric columns of equal length.
class CsvTable {
 public:
  /// Adds a column; `name` should carry its unit, e.g. "x_n [m]".
  /// @throws std::invalid_argument if its length differs from the columns already added,
  ///   or the name is empty or has a line break (it could not be read back).
  CsvTable& add(std::string name, std::vector<double> values) {
    if (name.empty() || name.find_first_of("\r\n") != std::string::npos)
      throw std::invalid_argument("cablestiff: CSV column name '" + name +
                                  "' must be non-empty and on one line");
    if (!columns_.empty() && values.size() != rows()) {
      std::ostringstream os;
      os << "cablestiff: CSV column '" << name << "' has " << values.size()
         << " rows, the table has " << rows();
      throw std::invalid_argument(os.str());
    }
    names_.push_back(std::move(name));
    columns_.push_back(std::move(values));
    return *this;
  }

  std::size_t rows() const { return columns_.empty() ? 0 : columns_.front().size(); }
  std::size_t cols() const { return columns_.size(); }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<double>& column(std::size_t j) const { return columns_.at(j); }

  /// The column whose name is `name` or starts with `name` followed by " [" (its unit).
  /// @throws std::invalid_argument naming the missing column and the ones there are.
  const std::vector<double>& column(const std::string& name) const {
    for (std::size_t j = 0; j < names_.size(); ++j)
      if (names_[j] == name || names_[j].rfind(name + " [", 0) == 0) return columns_[j];
    std::string have;
    for (const auto& n : names_) have += (have.empty() ? "'" : ", '") + n + "'";
    throw std::invalid_argument("cablestiff: CSV has no column '" + name + "' (it has " + have + ")");
  }
  bool has(const std::string& name) const {
    for (const auto& n : names_)
      if (n == name || n.rfind(name + " [", 0) == 0) return true;
    return false;
  }

  /// Reads a table: a header line, then rows of as many numbers as there are names.
  /// @param source a name for error messages (the file's path)
  /// @throws std::invalid_argument with the line number for a malformed line (wrong
  ///   field count, a field that is not a finite number) or an empty input.
  static CsvTable read(std::istream& is, const std::string& source = "input") {
    CsvTable t;
    std::string line;
    long number = 0;
    const auto fail = [&](const std::string& what) {
      throw std::invalid_argument("cablestiff: " + source + ":" + std::to_string(number) + ": " + what);
    };
    while (std::getline(is, line)) {
      ++number;
      if (trimmed(line).empty()) continue;
      if (t.names_.empty()) {
        for (const std::string& n : headerFields(line, fail)) {
          if (n.empty()) fail("empty column name in the header");
          t.names_.push_back(n);
          t.columns_.emplace_back();
        }
        continue;
      }
      const std::vector<std::string> f = split(line);
      if (f.size() != t.names_.size())
        fail("expected " + std::to_string(t.names_.size()) + " fields, got " + std::to_string(f.size()));
      for (std::size_t j = 0; j < f.size(); ++j) {
        const std::string v = trimmed(f[j]);
        double x = 0;
        if (!parseNumber(v, x))
          fail("field " + std::to_string(j + 1) + " ('" + t.names_[j] + "') is not a finite number: '" + v + "'");
        t.columns_[j].push_back(x);
      }
    }
    if (t.names_.empty()) throw std::invalid_argument("cablestiff: " + source + ": no header line");
    return t;
  }

  /// Reads a table from a file. @throws std::runtime_error if it cannot be opened.
  static CsvTable read(const std::string& path) {
    std::ifstream f(path);
    if (!f) throw std::runtime_error("cablestiff: cannot open '" + path + "' for reading");
    return read(f, path);
  }

  /// Writes the table to `os`.
  void write(std::ostream& os) const {
    for (std::size_t j = 0; j < names_.size(); ++j) os << (j ? "," : "") << quoted(names_[j]);
    os << '\n' << std::setprecision(std::numeric_limits<double>::max_digits10);
    for (std::size_t i = 0; i < rows(); ++i) {
      for (std::size_t j = 0; j < columns_.size(); ++j) os << (j ? "," : "") << columns_[j][i];
      os << '\n';
    }
  }

  /// Writes the table to a file. @throws std::runtime_error naming the path on failure.
  void write(const std::string& path) const {
    std::ofstream f(path);
    if (!f) throw std::runtime_error("cablestiff: cannot open '" + path + "' for writing");
    write(f);
    if (!f) throw std::runtime_error("cablestiff: writing '" + path + "' failed");
  }

 private:
  static std::string trimmed(const std::string& v) {
    const auto b = v.find_first_not_of(" \t\r"), e = v.find_last_not_of(" \t\r");
    return b == std::string::npos ? std::string() : v.substr(b, e - b + 1);
  }
  static std::vector<std::string> split(const std::string& l) {
    std::vector<std::string> f;
    std::size_t a = 0;
    while (true) {
      const std::size_t b = l.find(',', a);
      f.push_back(l.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (b == std::string::npos) return f;
      a = b + 1;
    }
  }
  // A name in double quotes (doubled inside) where a comma or a quote would break the line
  // or spaces at its ends would be trimmed away.
  static std::string quoted(const std::string& name) {
    if (name.find_first_of(",\"") == std::string::npos && trimmed(name) == name) return name;
    std::string q = "\"";
    for (char c : name) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  // The header's names, trimmed; a field that starts with a quote runs to its closing quote.
  template <class Fail>
  static std::vector<std::string> headerFields(const std::string& l, const Fail& fail) {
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
        if (!trimmed(l.substr(i, b == std::string::npos ? std::string::npos : b - i)).empty())
          fail("text after a quoted column name in the header");
        i = b;
      } else {
        const std::size_t b = l.find(',', i);
        name = trimmed(l.substr(i, b == std::string::npos ? std::string::npos : b - i));
        i = b;
      }
      names.push_back(name);
      if (i == std::string::npos) return names;
      ++i;
    }
  }
  // A finite number taking the whole field, by strtod: its ERANGE on a subnormal or an
  // underflow to zero is accepted (the value is the nearest double), an overflow is not.
  static bool parseNumber(const std::string& v, double& x) {
    if (v.empty()) return false;
    char* end = nullptr;
    x = std::strtod(v.c_str(), &end);
    return end == v.c_str() + v.size() && std::isfinite(x);
  }

  std::vector<std::string> names_;
  std::vector<std::vector<double>> columns_;
};

}  // namespace cablestiff
