#pragma once
/// @file mechanism/run_record.hpp
/// The record of a mechanism's run, continuous (sim/mechanism_loop.hpp) or sampled
/// (mechanism/sampled_loop.hpp), and what it shows. Columns: t [s]; per direction <dir>
/// the reference x_d_<dir> [m] and the TCP error e_<dir> = x_d - x_n [m]; per cable
/// F<i> [N]; per drive i<i> [A].

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cablestiff/mechanism/cascade.hpp"
#include "cablestiff/mechanism/dynamics.hpp"
#include "cablestiff/series.hpp"

namespace cablestiff {

class MechanismRunRecord {
 public:
  explicit MechanismRunRecord(Mechanism<double> plant)
      : plant_(std::move(plant)),
        columns_(static_cast<std::size_t>(1 + 2 * plant_.directionCount() + 2 * plant_.cableCount())) {}

  /// One row at t: the reference r, the plant's workspace `data` after computeCables at
  /// the recorded state (the cart at the reference: the error is minus the deflection),
  /// and the drives' currents [A].
  void add(double t, const TipReference& r, const MechanismData<double>& data, const Eigen::VectorXd& currents) {
    std::size_t k = 0;
    columns_[k++].push_back(t);
    for (int j = 0; j < plant_.directionCount(); ++j) {
      columns_[k++].push_back(r.x[j]);
      columns_[k++].push_back(-data.deflection[j]);
    }
    for (int i = 0; i < plant_.cableCount(); ++i) {
      columns_[k++].push_back(data.cables[static_cast<std::size_t>(i)].force);
      columns_[k++].push_back(currents[i]);
    }
  }

  /// The record as a series (the columns move into it).
  Series series() {
    Series s;
    std::size_t k = 0;
    s.add("t [s]", std::move(columns_[k++]));
    for (const TipDirection<double>& d : plant_.directions) {
      s.add("x_d_" + d.name + " [m]", std::move(columns_[k++]));
      s.add("e_" + d.name + " [m]", std::move(columns_[k++]));
    }
    for (int i = 1; i <= plant_.cableCount(); ++i) {
      s.add("F" + std::to_string(i) + " [N]", std::move(columns_[k++]));
      s.add("i" + std::to_string(i) + " [A]", std::move(columns_[k++]));
    }
    return s;
  }

 private:
  Mechanism<double> plant_;
  std::vector<std::vector<double>> columns_;
};

/// What a run shows: the largest TCP error along any direction and the range of the
/// cable forces.
struct MechanismRunFigures {
  double peak_error = 0;  ///< max over t and j of |e_j| [m]
  double force_min = 0;   ///< [N]
  double force_max = 0;   ///< [N]
};

/// The figures of `run`, the record of a loop on `plant`.
inline MechanismRunFigures mechanismRunFigures(const Series& run, const Mechanism<double>& plant) {
  MechanismRunFigures f;
  f.force_min = std::numeric_limits<double>::infinity();
  f.force_max = -f.force_min;
  for (const TipDirection<double>& d : plant.directions)
    for (double e : run["e_" + d.name]) f.peak_error = std::max(f.peak_error, std::abs(e));
  for (int i = 1; i <= plant.cableCount(); ++i)
    for (double F : run["F" + std::to_string(i)]) f.force_min = std::min(f.force_min, F), f.force_max = std::max(f.force_max, F);
  return f;
}

}  // namespace cablestiff
