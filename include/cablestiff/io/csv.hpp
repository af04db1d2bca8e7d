#pragma once
/// @file io/csv.hpp
/// Column tables written as CSV: a header line of names with units in brackets, then one
/// row per sample, numbers with 17 significant digits so that a round trip is exact.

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
