#pragma once
/// @file analysis/mechanism_study.hpp
/// A design study over mechanisms (docs/mechanisms.md, "Design study"): each design a
/// plant, the controller's model of it and the controller's settings, evaluated by its
/// sampled loop (mechanism/controller.hpp):
///   the one-sample map's spectral radius at rest (analysis/spillover.hpp);
///   a run along C3 moves in the first direction: peak TCP error and cable-force range;
///   the plant's least static tip stiffness at rest with the drives held (the smallest
///   eigenvalue of the symmetric part of tipStiffness).
/// The designs are spread over threads; every result depends on its design alone, so a
/// study gives bitwise the same table on any number of threads. Monte Carlo designs vary
/// the plant's constants by their keys in the parameter table
/// (mechanism/parameter_table.hpp). Needs only Eigen.

#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cablestiff/analysis/parallel.hpp"
#include "cablestiff/analysis/spillover.hpp"
#include "cablestiff/analysis/workspace.hpp"
#include "cablestiff/mechanism/parameter_table.hpp"
#include "cablestiff/mechanism/run_record.hpp"
#include "cablestiff/mechanism/sampled_loop.hpp"
#include "cablestiff/mechanism/statics.hpp"
#include "cablestiff/mechanism/tip_paths.hpp"
#include "cablestiff/trajectory.hpp"

namespace cablestiff {

/// One design: the mechanism a run uses, what its controller believes, the controller's
/// settings.
struct MechanismDesign {
  Mechanism<double> plant;
  Mechanism<double> model;
  MechanismControllerSettings controller{};
};

/// What one design achieved; `ok` false if its evaluation failed (`error` says why).
struct MechanismDesignResult {
  bool ok = false;
  std::string error;
  double spectral_radius = NAN;  ///< of the sampled loop's map at rest (< 1: locally stable)
  MechanismRunFigures tracking{NAN, NAN, NAN};  ///< of the run along the moves [m, N, N]
  double least_stiffness = NAN;  ///< the plant's at rest, drives held [N/m]
};

struct MechanismStudySettings {
  MoveSequence moves = defaultMoves(MoveProfile::c3);  ///< along the first direction
  int steps = 128;   ///< RK4 steps of the plant per sample
  int threads = 0;   ///< 0: std::thread::hardware_concurrency()
};

/// Evaluates one design (no exception escapes: a failure is reported in the result).
inline MechanismDesignResult evaluateMechanismDesign(const MechanismDesign& d, const MechanismStudySettings& s) {
  MechanismDesignResult r;
  r.ok = reportingFailure(r.error, [&] {
    const MechanismController controller(d.model, d.controller);
    r.spectral_radius = sampledMechanismLoopRest(d.plant, controller).spectral_radius;
    const MovesAlong along{s.moves, Eigen::VectorXd::Unit(d.plant.directionCount(), 0)};
    r.tracking = mechanismRunFigures(runSampledMechanismLoop(d.plant, controller, along, s.moves.duration(), s.steps),
                                     d.plant);
    MechanismData<double> data(d.plant);
    computeCables(d.plant, data, mechanismRest(d.plant, controller.restTensions()).state,
                  MechanismInput<double>(d.plant));
    r.least_stiffness = leastStiffness(tipStiffness(d.plant, data).total());
  });
  return r;
}

/// Evaluates every design, spread over s.threads threads (results at their design's index).
/// @throws std::invalid_argument for a negative thread count.
inline std::vector<MechanismDesignResult> runMechanismStudy(const std::vector<MechanismDesign>& designs,
                                                            const MechanismStudySettings& s = {}) {
  std::vector<MechanismDesignResult> results(designs.size());
  forEachIndex(designs.size(), s.threads, "mechanism study",
               [&](std::size_t i) { results[i] = evaluateMechanismDesign(designs[i], s); });
  return results;
}

/// Monte Carlo robustness: n plants whose constants named in `deviations` (key, delta)
/// deviate from `nominal.plant` by independent factors 1 + delta u, u uniform in [-1, 1),
/// the controller's model kept (perturbedMechanism: the raw mt19937_64 stream, the same
/// plants on every platform). A sample that is not a valid mechanism is kept as it is:
/// its evaluation reports why.
/// @throws std::invalid_argument for a negative n, or as perturbedMechanism for a key or
///         delta.
inline std::vector<MechanismDesign> monteCarloMechanisms(const MechanismDesign& nominal,
                                                         const std::vector<std::pair<std::string, double>>& deviations,
                                                         int n, std::uint64_t seed = 1) {
  if (n < 0) throw std::invalid_argument("cablestiff: Monte Carlo sample count must be >= 0");
  std::mt19937_64 rng(seed);
  std::vector<MechanismDesign> out;
  for (int k = 0; k < n; ++k) {
    MechanismDesign d = nominal;
    d.plant = perturbedMechanism(nominal.plant, deviations, rng);
    out.push_back(std::move(d));
  }
  return out;
}

/// The study as a table, one row per design: its index, the plant's values of `keys` (each
/// column named by its key and unit),
/// ok, spectral radius, peak error [m], F min and F max [N], least stiffness [N/m]
/// (failed designs: NaN figures, ok = 0).
/// @throws std::invalid_argument for designs and results of different number or a key a
///         plant does not have.
inline Series mechanismStudyTable(const std::vector<MechanismDesign>& designs,
                                  const std::vector<MechanismDesignResult>& results,
                                  const std::vector<std::string>& keys = {}) {
  if (designs.size() != results.size())
    throw std::invalid_argument("cablestiff: mechanism study table: designs and results differ in number");
  std::vector<std::vector<double>> cols(keys.size() + 7);
  for (std::size_t i = 0; i < designs.size(); ++i) {
    const MechanismDesignResult& r = results[i];
    std::size_t c = 0;
    cols[c++].push_back(static_cast<double>(i));
    for (const std::string& key : keys) cols[c++].push_back(parameter(designs[i].plant, key));
    cols[c++].push_back(r.ok ? 1.0 : 0.0);
    for (double v : {r.spectral_radius, r.tracking.peak_error, r.tracking.force_min, r.tracking.force_max,
                     r.least_stiffness})
      cols[c++].push_back(r.ok ? v : NAN);
  }
  std::vector<std::string> names = {"design"};
  for (const std::string& key : keys)
    names.push_back(key + " [" + (designs.empty() ? "" : parameterEntry(designs[0].plant, key).first.unit) + "]");
  for (const char* n : {"ok", "spectral radius", "peak error [m]", "F min [N]", "F max [N]", "least stiffness [N/m]"})
    names.emplace_back(n);
  Series t;
  for (std::size_t c = 0; c < names.size(); ++c) t.add(names[c], std::move(cols[c]));
  return t;
}

}  // namespace cablestiff
