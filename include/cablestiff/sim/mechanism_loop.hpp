#pragma once
/// @file sim/mechanism_loop.hpp
/// Runs a mechanism's continuous loop (mechanism/continuous_loop.hpp) and records it
/// (docs/mechanisms.md, "The cascade"). Needs SUNDIALS (sim/integrator.hpp).

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "cablestiff/mechanism/continuous_loop.hpp"
#include "cablestiff/series.hpp"
#include "cablestiff/sim/integrator.hpp"

namespace cablestiff {

/// Integrates `loop` from its rest for `duration` [s], restarting at `breakpoints` (the
/// reference's), and records every `record_period` [s]: t [s]; per direction <dir> the
/// reference x_d_<dir> [m] and the TCP error e_<dir> = x_d - x_n [m]; per cable F<i> [N];
/// per drive i<i> [A].
/// @throws InfeasibleTensionsAt where the cascade finds no tensions; IntegrationError.
template <class Loop>
Series simulateMechanismLoop(Loop loop, double duration, std::vector<double> breakpoints, double record_period,
                             const IntegratorOptions& options = {}) {
  const Mechanism<double> plant = loop.plant();
  const MechanismLayout l(plant);
  const typename Loop::State x0 = loop.restState();
  std::vector<std::vector<double>> columns(static_cast<std::size_t>(1 + 2 * l.directions + 2 * l.cables));
  Loop probe = loop;  // evaluates the laws and the plant's forces at the recorded states
  integrateObserved(std::move(loop), 0.0, x0, sampleTimes(duration, record_period), std::move(breakpoints), options,
                    [&](double t, const typename Loop::State& x) {
                      typename Loop::State dx;
                      probe.rhs(t, x, dx);
                      const TipReference& r = probe.reference(t);
                      const MechanismData<double>& data = probe.plantData();
                      std::size_t k = 0;
                      columns[k++].push_back(t);
                      for (int j = 0; j < l.directions; ++j) {
                        columns[k++].push_back(r.x[j]);
                        columns[k++].push_back(-data.deflection[j]);
                      }
                      for (int i = 0; i < l.cables; ++i) {
                        columns[k++].push_back(data.cables[static_cast<std::size_t>(i)].force);
                        columns[k++].push_back(probe.output().currents[i]);
                      }
                    });
  Series s;
  std::size_t k = 0;
  s.add("t [s]", std::move(columns[k++]));
  for (int j = 0; j < l.directions; ++j) {
    const std::string& n = plant.directions[static_cast<std::size_t>(j)].name;
    s.add("x_d_" + n + " [m]", std::move(columns[k++]));
    s.add("e_" + n + " [m]", std::move(columns[k++]));
  }
  for (int i = 0; i < l.cables; ++i) {
    s.add("F" + std::to_string(i + 1) + " [N]", std::move(columns[k++]));
    s.add("i" + std::to_string(i + 1) + " [A]", std::move(columns[k++]));
  }
  return s;
}

/// What a run recorded by simulateMechanismLoop shows: the largest TCP error along any
/// direction and the range of the cable forces.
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
