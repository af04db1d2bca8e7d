#pragma once
/// @file series.hpp
/// A series: named numeric columns of equal length, each name carrying its unit in
/// brackets ("x_n [m]"). What the simulations record and the analyses read (feasibility,
/// FRF, stiffness), and what io/csv.hpp writes and reads.

#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace cablestiff {

/// Named numeric columns of equal length (SI units, named in the column names).
class Series {
 public:
  /// Adds a column; `name` carries its unit, e.g. "x_n [m]".
  /// @throws std::invalid_argument if its length differs from the columns already added,
  ///   or the name is empty or has a line break (it could not be written and read back).
  Series& add(std::string name, std::vector<double> values) {
    if (name.empty() || name.find_first_of("\r\n") != std::string::npos)
      throw std::invalid_argument("cablestiff: column name '" + name + "' must be non-empty and on one line");
    if (!columns_.empty() && values.size() != rows()) {
      std::ostringstream os;
      os << "cablestiff: column '" << name << "' has " << values.size() << " rows, the series has " << rows();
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

  /// The column whose name is `name` or starts with `name` followed by " [" (its unit):
  /// series["x_n"] is the column "x_n [m]".
  /// @throws std::invalid_argument naming the missing column and the ones there are.
  const std::vector<double>& operator[](const std::string& name) const { return columns_[index(name)]; }
  const std::vector<double>& column(const std::string& name) const { return (*this)[name]; }
  bool has(const std::string& name) const { return find(name) < names_.size(); }
  /// The position of column `name` (as operator[] finds it). @throws as operator[].
  std::size_t columnIndex(const std::string& name) const { return index(name); }
  /// The column names for a message: "'t [s]', 'x_n [m]'".
  std::string quotedNames() const {
    std::string have;
    for (const auto& n : names_) have += (have.empty() ? "'" : ", '") + n + "'";
    return have;
  }

  /// The unit of column `name`: the text in its name's brackets (empty if it has none).
  std::string unit(const std::string& name) const {
    const std::string& n = names_[index(name)];
    const std::size_t b = n.rfind(" [");
    return b == std::string::npos || n.back() != ']' ? std::string() : n.substr(b + 2, n.size() - b - 3);
  }

 private:
  std::size_t find(const std::string& name) const {
    for (std::size_t j = 0; j < names_.size(); ++j)
      if (names_[j] == name || names_[j].rfind(name + " [", 0) == 0) return j;
    return names_.size();
  }
  std::size_t index(const std::string& name) const {
    const std::size_t j = find(name);
    if (j < names_.size()) return j;
    throw std::invalid_argument("cablestiff: the series has no column '" + name + "' (it has " + quotedNames() + ")");
  }

  std::vector<std::string> names_;
  std::vector<std::vector<double>> columns_;
};

}  // namespace cablestiff
