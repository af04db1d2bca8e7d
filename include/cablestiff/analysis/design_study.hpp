#pragma once
/// @file analysis/design_study.hpp
/// Design study: many designs (pre-load, geometry, gains, or a stand whose parameters
/// deviate from the controller's model), each evaluated independently -- TCP stiffness
/// of the linearised loop, its stability, tracking of a trajectory by the sampled loop
/// and what that run demanded of the stand -- spread over threads. Every design's result
/// depends on its inputs alone, so a study gives bitwise the same table on any number of
/// threads.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cablestiff/analysis/feasibility.hpp"
#include "cablestiff/analysis/parallel.hpp"
#include "cablestiff/analysis/stiffness.hpp"

namespace cablestiff {

/// One design: the stand, what its controller believes, the controller's gains and the
/// cable pre-load.
struct Design {
  Parameters<double> plant{};  ///< the stand a run uses
  Parameters<double> model{};  ///< the controller's and observer's parameters
  ControlGains gains{};
  double F2d = 30.0;           ///< cable 2 pre-load [N]
};

/// What one design achieved. `ok` is false if its evaluation failed (`error` says why:
/// an impossible geometry, an integrator failure of an unstable loop, ...).
struct DesignResult {
  bool ok = false;
  std::string error;
  double max_real_pole = NAN;      ///< largest real part of the linearised loop's poles [1/s] (< 0: stable)
  StiffnessFigures stiffness{};    ///< of the linearised loop (continuous, at its equilibrium)
  double peak_error = NAN;         ///< tracking, sampled loop [m]
  double rms_error = NAN;          ///< [m]
  Feasibility demand{};            ///< of the tracking run
  std::size_t slack_intervals = 0; ///< of the tracking run
};

/// How each design is evaluated.
struct DesignStudySettings {
  DriveMode mode = DriveMode::torque;
  /// Everything but the mode, model, gains and pre-load; its `progress`, if set, is called
  /// from every thread.
  ClosedLoopOptions base{};
  MoveSequence trajectory = defaultMoves();
  double f_max = 200.0;                    ///< top of the stiffness grid [Hz]
  int grid_points = 1000;                  ///< points of the logarithmic stiffness grid from 0.01 Hz
  int threads = 0;                         ///< 0: std::thread::hardware_concurrency()
};

/// Evaluates one design (no exception escapes: a failure is reported in the result).
inline DesignResult evaluateDesign(const Design& d, const DesignStudySettings& s) {
  DesignResult r;
  r.ok = reportingFailure(r.error, [&] {
    ClosedLoopOptions o = s.base;
    o.mode = s.mode;
    o.controller_model = d.model;
    o.controller.gains = d.gains;
    o.controller.F2d = d.F2d;
    const Variant v = s.mode == DriveMode::torque ? Variant::torque_mode : Variant::position_mode;
    const LinearModel c = complianceModel(v, d.plant, o);
    r.max_real_pole = -INFINITY;
    for (const ModalData& m : modes(c.A))
      r.max_real_pole = std::max(r.max_real_pole, m.pole.real());
    r.stiffness = stiffnessFigures(c, s.f_max, s.grid_points);
    const ClosedLoopResult run = simulate(d.plant, s.trajectory, o);
    r.peak_error = run.peakError();
    r.rms_error = run.rmsError();
    r.demand = feasibility(run);
    r.slack_intervals = run.slack.size();
  });
  return r;
}

/// Evaluates every design, spread over s.threads threads (each takes the next design
/// not taken yet; results land at their design's index).
inline std::vector<DesignResult> runDesignStudy(const std::vector<Design>& designs, const DesignStudySettings& s) {
  std::vector<DesignResult> results(designs.size());
  forEachIndex(designs.size(), s.threads, "design study",
               [&](std::size_t i) { results[i] = evaluateDesign(designs[i], s); });
  return results;
}

/// The grid of a parameter sweep: every combination of the listed values (an empty list
/// keeps the base design's value). The controller knows the stand (model = plant).
struct DesignGrid {
  std::vector<double> F2d;          ///< pre-load [N]
  std::vector<double> drive_dx;     ///< horizontal distance of both drives from the tip, dx1 = dx2 [m]
  std::vector<double> drive_y;      ///< height of both drives, y1 = y2 [m]
  std::vector<double> tcp_omega;    ///< loop 2's Omega [rad/s]
};

/// The designs of a grid around `base`, in the order F2d (slowest), dx, y, tcp_omega.
inline std::vector<Design> designGrid(const Design& base, const DesignGrid& g) {
  const auto values = [](const std::vector<double>& v, double keep) {
    return v.empty() ? std::vector<double>{keep} : v;
  };
  std::vector<Design> out;
  for (double F2d : values(g.F2d, base.F2d))
    for (double dx : values(g.drive_dx, base.plant.dx1))
      for (double y : values(g.drive_y, base.plant.y1))
        for (double w : values(g.tcp_omega, base.gains.tcp.omega)) {
          Design d = base;
          d.F2d = F2d;
          d.plant.dx1 = d.plant.dx2 = dx;
          d.plant.y1 = d.plant.y2 = y;
          d.model = d.plant;
          d.gains.tcp.omega = w;
          out.push_back(d);
        }
  return out;
}

/// Monte Carlo robustness: n stands whose physical constants (m, k, b, kL, bL, I1, I2,
/// kt1, kt2, bM1, bM2) deviate from `nominal.plant` by independent factors 1 + delta u,
/// u uniform in [-1, 1), the controller's model kept at `nominal.model`. The deviations
/// come from the raw mt19937_64 stream (53-bit fractions), so a seed gives the same
/// stands on every platform.
/// @throws std::invalid_argument for delta outside [0, 1) or a negative n.
inline std::vector<Design> monteCarloDesigns(const Design& nominal, double delta, int n, std::uint64_t seed = 1) {
  if (!(delta >= 0 && delta < 1)) {
    std::ostringstream os;
    os << "cablestiff: Monte Carlo deviation must be in [0, 1), got " << delta;
    throw std::invalid_argument(os.str());
  }
  if (n < 0) throw std::invalid_argument("cablestiff: Monte Carlo sample count must be >= 0");
  std::mt19937_64 rng(seed);
  std::vector<Design> out;
  for (int i = 0; i < n; ++i) {
    Design d = nominal;
    Parameters<double>& p = d.plant;
    for (double* c : {&p.m, &p.k, &p.b, &p.kL, &p.bL, &p.I1, &p.I2, &p.kt1, &p.kt2, &p.bM1, &p.bM2})
      *c *= deviationFactor(rng, delta);
    out.push_back(d);
  }
  return out;
}

/// The study as a table, one row per design (failed designs: NaN figures, ok = 0).
inline Series designTable(const std::vector<Design>& designs, const std::vector<DesignResult>& results) {
  if (designs.size() != results.size())
    throw std::invalid_argument("cablestiff: design table: designs and results differ in number");
  std::vector<double> cols[20];
  for (std::size_t i = 0; i < designs.size(); ++i) {
    const Design& d = designs[i];
    const DesignResult& r = results[i];
    const double row[20] = {static_cast<double>(i), d.F2d, d.plant.dx1, d.plant.y1, d.gains.tcp.omega,
                            d.plant.m / d.model.m, d.plant.k / d.model.k, d.plant.kL / d.model.kL,
                            r.ok ? 1.0 : 0.0, r.max_real_pole, r.stiffness.static_stiffness,
                            r.stiffness.quasi_static_stiffness, r.stiffness.min_dynamic_stiffness, r.stiffness.min_at_hz,
                            r.peak_error, r.rms_error, r.demand.F1_min.value, r.demand.F2_min.value,
                            r.demand.i1_peak.value, r.demand.i2_peak.value};
    for (int c = 0; c < 20; ++c) cols[c].push_back(r.ok || c < 9 ? row[c] : NAN);
  }
  const char* names[20] = {"design", "F2d [N]", "dx [m]", "y [m]", "tcp omega [rad/s]", "m/m_model",
                           "k/k_model", "kL/kL_model", "ok", "max Re pole [1/s]", "static stiffness [N/m]",
                           "0.01 Hz stiffness [N/m]", "min dynamic stiffness [N/m]", "min at [Hz]",
                           "peak error [m]", "RMS error [m]", "F1 min [N]", "F2 min [N]", "|i1| peak [A]",
                           "|i2| peak [A]"};
  Series t;
  for (int c = 0; c < 20; ++c) t.add(names[c], cols[c]);
  return t;
}

}  // namespace cablestiff
