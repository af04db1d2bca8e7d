#pragma once
/// @file io/csv.hpp
/// Column tables as CSV: a header line of names with units in brackets, then one row per
/// sample, numbers with 17 significant digits so that a round trip is exact. Reading
/// checks every line and names the offending one.

#include <cmath>
#include <cstddef>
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
  /// @throws std::invalid_argument if its length differs from the columns already added.
  CsvTable& add(std::string name, std::vector<double> values) {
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
    const auto split = [](const std::string& l) {
      std::vector<std::string> f;
      std::size_t a = 0;
      while (true) {
        const std::size_t b = l.find(',', a);
        f.push_back(l.substr(a, b == std::string::npos ? std::string::npos : b - a));
        if (b == std::string::npos) return f;
        a = b + 1;
      }
    };
    const auto trim = [](std::string v) {
      const auto b = v.find_first_not_of(" \t\r"), e = v.find_last_not_of(" \t\r");
      return b == std::string::npos ? std::string() : v.substr(b, e - b + 1);
    };
    while (std::getline(is, line)) {
      ++number;
      if (trim(line).empty()) continue;
      const std::vector<std::string> f = split(line);
      if (t.names_.empty()) {
        for (const auto& n : f) {
          if (trim(n).empty()) fail("empty column name in the header");
          t.names_.push_back(trim(n));
          t.columns_.emplace_back();
        }
        continue;
      }
      if (f.size() != t.names_.size())
        fail("expected " + std::to_string(t.names_.size()) + " fields, got " + std::to_string(f.size()));
      for (std::size_t j = 0; j < f.size(); ++j) {
        const std::string v = trim(f[j]);
        std::size_t used = 0;
        double x = 0;
        try {
          x = std::stod(v, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (v.empty() || used != v.size() || !std::isfinite(x))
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
    for (std::size_t j = 0; j < names_.size(); ++j) os << (j ? "," : "") << names_[j];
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
  std::vector<std::string> names_;
  std::vector<std::vector<double>> columns_;
};

}  // namespace cablestiff
