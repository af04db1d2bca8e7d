// Reproduces the paper (issue "One command reproduces the paper"): the beam, cable and
// drive identification from generated records (section 2.1), tracking in both modes
// (Figs. 10, 12), the frequency responses of every variant (Figs. 9, 11) and the
// stiffness study, and figures of the mechanisms beyond the stand (docs/mechanisms.md),
// into one folder (--out, default results/): summary.json (SI units;
// "sampled" is the stand's 1 kHz loop, "continuous" the continuous-time loop; paper.*
// the paper's values), the CSV series and PNG figures behind every number, and report.md,
// a table paper against library with the figures. --quick shortens the chirp (20 s
// sweep) for tests.
#include <cablestiff/analysis/chatter.hpp>
#include <cablestiff/analysis/mechanism_compliance.hpp>
#include <cablestiff/analysis/spillover.hpp>
#include <cablestiff/analysis/stiffness.hpp>
#include <cablestiff/identification/beam.hpp>
#include <cablestiff/identification/drives.hpp>
#include <cablestiff/identification/experiments.hpp>
#include <cablestiff/io/csv.hpp>
#include <cablestiff/mechanism/continuous_observer.hpp>
#include <cablestiff/mechanism/plant_linearization.hpp>
#include <cablestiff/mechanism/presets.hpp>
#include <cablestiff/mechanism/tip_paths.hpp>
#include <cablestiff/sim/mechanism_loop.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/cli.hpp"
#include "support/gnuplot.hpp"
#include "support/paper_records.hpp"

namespace {

using namespace cablestiff;

/// Flat keys "a.b.c" with their values, written as nested JSON objects (in key order,
/// which keeps every object's members together).
class Summary {
 public:
  void set(const std::string& key, double v) {
    if (!std::isfinite(v)) throw std::runtime_error("reproduce: summary value " + key + " is not finite");
    if (!values_.emplace(key, v).second) throw std::runtime_error("reproduce: summary value " + key + " set twice");
  }
  double operator[](const std::string& key) const {
    const auto it = values_.find(key);
    if (it == values_.end()) throw std::runtime_error("reproduce: no summary value " + key);
    return it->second;
  }
  void write(const std::string& path) const {
    std::ofstream f(path);
    f.precision(10);
    std::vector<std::string> open;  // the object path currently open
    f << "{";
    bool first = true;
    for (const auto& [key, v] : values_) {
      std::vector<std::string> parts;
      std::stringstream ks(key);
      for (std::string p; std::getline(ks, p, '.');) parts.push_back(p);
      std::size_t common = 0;
      while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common]) ++common;
      for (std::size_t k = open.size(); k > common; --k) f << "\n" << std::string(2 * k, ' ') << "}";
      open.resize(common);
      for (std::size_t k = common; k + 1 < parts.size(); ++k) {
        f << (first ? "" : ",") << "\n" << std::string(2 * (k + 1), ' ') << "\"" << parts[k] << "\": {";
        open.push_back(parts[k]);
        first = true;
      }
      f << (first ? "" : ",") << "\n" << std::string(2 * (open.size() + 1), ' ') << "\"" << parts.back()
        << "\": " << v;
      first = false;
    }
    for (std::size_t k = open.size(); k > 0; --k) f << "\n" << std::string(2 * k, ' ') << "}";
    f << "\n}\n";
    if (!f) throw std::runtime_error("reproduce: cannot write " + path);
  }

 private:
  std::map<std::string, double> values_;
};

}  // namespace

int main(int argc, char** argv) {
  const auto opt = examples::parseOptions(
      argc, argv,
      "Every result of the paper the library reproduces, with summary.json and report.md.",
      {{"--quick", 0.0, "1: a 20 s chirp instead of 100 s (the tests' run)", true}});
  try {
    const std::string out = opt.out;
    const bool quick = opt.number("--quick") != 0;
    const Parameters<double> paper;  // the paper's identified values, the stand's geometry (docs/model.md)
    Summary s;

    // 2.1: identification from the stand's generated records (the identify example's).
    const examples::PaperStandRecords records = examples::paperStandRecords(paper);
    const FreeVibrationRecord& release = records.release;
    const BeamIdentification beam = identifyBeam(release.x_n, 1e-3);
    Parameters<double> known = paper;
    known.k = beam.beam.k, known.m = beam.beam.m, known.b = beam.beam.b;
    const Parameters<double> id = identifyCableAndDrives(known, records.sweep1, records.sweep2).parameters;
    s.set("beam.f_damped_hz", beam.f_damped);
    s.set("beam.zeta", beam.zeta);
    s.set("beam.f_undamped_hz", beam.f_undamped);
    s.set("beam.k", beam.beam.k);
    s.set("beam.m", beam.beam.m);
    s.set("beam.b", beam.beam.b);
    s.set("cable.kL", id.kL);
    s.set("cable.bL", id.bL);
    s.set("drives.I1", id.I1), s.set("drives.I2", id.I2);
    s.set("drives.kt1", id.kt1), s.set("drives.kt2", id.kt2);
    s.set("drives.bM1", id.bM1), s.set("drives.bM2", id.bM2);
    Series rel;
    rel.add("t [s]", release.t).add("x_n [m]", release.x_n);
    writeCsv(rel, out + "/reproduce_beam_release.csv");
    std::printf("identified: f_d %.4f Hz, zeta %.4e, kL %.0f N, I1 %.3e kg m^2\n", beam.f_damped, beam.zeta, id.kL,
                id.I1);

    // Figs. 10, 12: the default moves. The controller knows the stand (paper values).
    const MoveSequence moves = defaultMoves();
    const auto track = [&](DriveMode mode, bool continuous, ServoReading reading = ServoReading::command) {
      ClosedLoopOptions o;
      o.mode = mode;
      o.continuous = continuous;
      o.controller.servo_reading = reading;
      return simulate(paper, moves, o);
    };
    const ClosedLoopResult ts = track(DriveMode::torque, false), ps = track(DriveMode::position, false);
    const ClosedLoopResult ps_ramp_end = track(DriveMode::position, false, ServoReading::rampEnd);
    const ClosedLoopResult tc = track(DriveMode::torque, true), pc = track(DriveMode::position, true);
    const Series ba = excite(Variant::beam_alone, paper, moves);
    double beam_peak = 0;
    for (std::size_t i = 0; i < ba["t"].size(); ++i) beam_peak = std::max(beam_peak, std::abs(ba["x_nd"][i] - ba["x_n"][i]));
    s.set("tracking.sampled.torque.peak_error_m", ts.peakError());
    s.set("tracking.sampled.torque.rms_error_m", ts.rmsError());
    s.set("tracking.sampled.torque.F2_min_n", ClosedLoopResult::minOf(ts.F2));
    s.set("tracking.sampled.torque.F2_max_n", ClosedLoopResult::maxOf(ts.F2));
    s.set("tracking.sampled.position.peak_error_m", ps.peakError());
    s.set("tracking.sampled.position.rms_error_m", ps.rmsError());
    s.set("tracking.sampled.position_ramp_end.peak_error_m", ps_ramp_end.peakError());
    s.set("tracking.sampled.position_ramp_end.rms_error_m", ps_ramp_end.rmsError());
    s.set("tracking.continuous.torque.peak_error_m", tc.peakError());
    s.set("tracking.continuous.position.peak_error_m", pc.peakError());
    s.set("tracking.beam_alone.peak_error_m", beam_peak);
    writeCsv(ts.series(), out + "/tracking_sampled_torque.csv");
    writeCsv(ps.series(), out + "/tracking_sampled_position.csv");
    const std::string tcsv = "'" + out + "/tracking_sampled_torque.csv'", pcsv = "'" + out + "/tracking_sampled_position.csv'";
    examples::plot(out + "/tracking.gp",
                   "set terminal pngcairo size 1000,600 font ',10'\nset output '" + out + "/tracking.png'\n"
                   "set datafile separator ','\nset grid\nset xlabel 't [s]'\nset ylabel 'x_{nd} - x_n [m]'\n"
                   "set title 'Tracking error on the default moves, sampled 1 kHz loop (paper Figs. 10, 12)'\n"
                   "plot " + tcsv + " using 1:5 skip 1 with lines lw 1.4 title 'torque mode', " + pcsv +
                   " using 1:5 skip 1 with lines lw 1.4 title 'position mode'\n");

    // The variants, paperStand() exactly linearised (docs/mechanisms.md, "Frequency
    // responses"): the beam alone, the cables pre-stressed with the drives held, and the
    // generic cascade in continuous time with the true state, with the continuous observer
    // of the stand's poles, and with the one that estimates the tip force too.
    const Mechanism<double> stand = paperStand(paper);
    const MechanismCascade cascade(stand, MechanismCascadeSettings{});  // at rest the window does not bind
    const auto observer = [&](bool tip_force, DriveMode mode) {
      return continuousObserverFor(cascade, observerPolesFor(stand, {}, tip_force), mode);
    };
    constexpr MechanismLayout sizes = paperStandLayout;
    constexpr DriveMode torque = DriveMode::torque, position = DriveMode::position;
    constexpr int torque_plant = sizes.plantStates(torque), position_plant = sizes.plantStates(position);
    constexpr int filters = sizes.filters();
    const MechanismLoopLinearization torque_ideal = linearizeMechanismLoop<torque_plant, filters>(stand, cascade);
    const MechanismLoopLinearization torque_observed =
        linearizeMechanismLoop<torque_plant, filters, torque, sizes.estimate(torque, false)>(stand, cascade,
                                                                                              observer(false, torque));
    const MechanismLoopLinearization torque_force_observed =
        linearizeMechanismLoop<torque_plant, filters, torque, sizes.estimate(torque, true)>(stand, cascade,
                                                                                             observer(true, torque));
    const MechanismLoopLinearization position_observed =
        linearizeMechanismLoop<position_plant, filters, position, sizes.estimate(position, false)>(
            stand, cascade, observer(false, position));
    Eigen::VectorXd preload;  // the tensions of the rest [N], from a copy (restFilter uses the distributor)
    MechanismCascade(cascade).restFilter(&preload);
    const MechanismLoopLinearization beam_alone = linearizeStructure(stand);
    const MechanismLoopLinearization prestressed = linearizeHeldDrives(stand, preload);

    // Figs. 9, 11: the log chirp of docs/frequency-response.md on the variants.
    LogChirp chirp;
    if (quick) chirp.sweep = 20, chirp.rest = 5;
    const double fmin = std::max(chirp.f0, 1.0 / chirp.duration()), fmax = chirp.f1;
    const auto frf = [&](Variant v, bool continuous) {
      ClosedLoopOptions o;
      o.continuous = continuous;
      const Series r = excite(v, paper, chirp, o);
      return estimateFrfWholeRecord(r["t"], r["x_nd"], r["x_n"], fmin, fmax);
    };
    const FrequencyResponse hb = frf(Variant::beam_alone, false), hp = frf(Variant::prestressed, false);
    const FrequencyResponse htc = frf(Variant::torque_mode, true), hpc = frf(Variant::position_mode, true);
    const FrequencyResponse hts = frf(Variant::torque_mode, false);
    std::size_t ip = 0;
    for (std::size_t i = 0; i < hb.f.size(); ++i)
      if (std::abs(hb.H[i]) > std::abs(hb.H[ip])) ip = i;
    s.set("frf.beam_alone.peak_hz", hb.f[ip]);
    s.set("frf.beam_alone.peak_db", FrequencyResponse::db(hb.H[ip]));
    s.set("frf.prestressed.low_frequency_db", FrequencyResponse::db(hp.H.front()));
    s.set("frf.continuous.torque.max_abs_db", htc.maxAbsDb());
    s.set("frf.continuous.position.max_abs_db", hpc.maxAbsDb());
    s.set("frf.continuous.torque.chirp_max_abs_db_diff",
          htc.maxDbDifference(referenceToTcpResponse(torque_observed, htc.f)));
    Series ft;
    ft.add("f [Hz]", hb.f).add("beam alone [dB]", hb.magnitudeDb()).add("pre-stressed [dB]", hp.magnitudeDb());
    ft.add("torque continuous [dB]", htc.magnitudeDb()).add("torque sampled [dB]", hts.magnitudeDb());
    ft.add("position continuous [dB]", hpc.magnitudeDb());
    writeCsv(ft, out + "/frf.csv");
    const std::string fcsv = "'" + out + "/frf.csv'";
    examples::plot(out + "/frf.gp",
                   "set terminal pngcairo size 1000,600 font ',10'\nset output '" + out + "/frf.png'\n"
                   "set datafile separator ','\nset grid\nset logscale x\nset xrange [0.1:50]\n"
                   "set xlabel 'f [Hz]'\nset ylabel '|x_n / x_{nd}| [dB]'\nset key top left\n"
                   "set title 'Frequency responses, 0.01 m log chirp (paper Figs. 9, 11)'\nplot " + fcsv +
                   " using 1:2 skip 1 with lines lw 1.4 title 'beam alone', " + fcsv +
                   " using 1:3 skip 1 with lines lw 1.4 title 'pre-stressed cables', " + fcsv +
                   " using 1:4 skip 1 with lines lw 1.4 title 'torque mode, continuous', " + fcsv +
                   " using 1:5 skip 1 with lines lw 1.4 title 'torque mode, sampled', " + fcsv +
                   " using 1:6 skip 1 with lines lw 1.4 title 'position mode, continuous'\n");

    // Stiffness: the controlled static stiffness over the beam's k. Where the integral
    // holds the true tip (ideal measurement, disturbance observer) it is unbounded; the
    // summary then gives the value at 0.01 Hz and says so in static_unbounded.
    const double k = paper.k;
    const auto gain = [&](const LinearModel& compliance, const std::string& name) {
      const StiffnessFigures f = stiffnessFigures(compliance);
      const bool unbounded = f.static_stiffness > 1e9 * k;
      s.set("stiffness.static_gain." + name, (unbounded ? f.quasi_static_stiffness : f.static_stiffness) / k);
      s.set("stiffness.static_unbounded." + name, unbounded ? 1.0 : 0.0);
      s.set("stiffness.gain_at_0_01_hz." + name, f.quasi_static_stiffness / k);
      s.set("stiffness.min_dynamic_n_per_m." + name, f.min_dynamic_stiffness);
    };
    gain(tcpComplianceModel(torque_ideal), "ideal");
    gain(tcpComplianceModel(torque_observed), "observer");
    gain(tcpComplianceModel(torque_force_observed), "disturbance_observer");
    s.set("stiffness.beam_alone.min_dynamic_n_per_m",
          stiffnessFigures(tcpComplianceModel(beam_alone)).min_dynamic_stiffness);

    // Chatter in orthogonal cutting at the TCP (K_f = 1e9 N/m^2, a light-alloy cut; the
    // widths scale with 1 / K_f): the absolute stability limit of each variant's
    // linearised compliance, and how much the cables under control raise it.
    const double K_f = 1e9;
    const std::vector<double> chatter_grid = logGrid(0.1, 200, 4000);
    double b_beam = 0, b_torque = 0;
    for (Variant v : {Variant::beam_alone, Variant::prestressed, Variant::torque_mode, Variant::position_mode}) {
      const MechanismLoopLinearization& lin = v == Variant::beam_alone    ? beam_alone
                                              : v == Variant::prestressed   ? prestressed
                                              : v == Variant::torque_mode   ? torque_observed
                                                                            : position_observed;
      const StabilityLobes lobes = orthogonalCuttingLobes(tcpComplianceModel(lin), chatter_grid, K_f);
      s.set(std::string("chatter.") + variantName(v) + ".b_lim_abs_m", lobes.b_lim_abs_m);
      if (v == Variant::beam_alone) b_beam = lobes.b_lim_abs_m;
      if (v == Variant::torque_mode) b_torque = lobes.b_lim_abs_m;
      std::printf("chatter, %s: absolute limit %.4g m at %.3f Hz\n", variantName(v), lobes.b_lim_abs_m,
                  lobes.f_abs_hz);
    }
    s.set("chatter.controlled_over_beam", b_torque / b_beam);

    // Mechanisms beyond the stand (docs/mechanisms.md): the three-mode cantilever's
    // undamped frequencies, and the four-cable quill under the generic cascade (improved
    // distribution in [10, 100] N around 30 N) on a 1 mm circle at 2 Hz, faded in over 0.5 s.
    const Mechanism<double> cantilever = paperStandModal(3);
    for (int n = 0; n < 3; ++n) {
      const StructureMode<double>& q = cantilever.directions[0].modes[static_cast<std::size_t>(n)];
      s.set("mechanisms.cantilever.f_hz." + std::to_string(n + 1), std::sqrt(q.stiffness / q.mass) / (2 * 3.14159265358979323846));
    }
    {
      MechanismCascadeSettings quill_settings;
      quill_settings.method = TensionMethod::improved;
      IntegratorOptions quill_options;
      quill_options.rtol = 1e-10;
      quill_options.atol = 1e-13;
      const Series circle = simulateMechanismLoop(
          MechanismLoop<quill4Layout.plantStates(torque), quill4Layout.filters(), FadedCircle>(
              quill4(), MechanismCascade(quill4(), quill_settings), FadedCircle{}),
          2.0, {}, 1e-3, quill_options);
      const MechanismRunFigures run = mechanismRunFigures(circle, quill4());
      s.set("mechanisms.quill4.circle.peak_error_m", run.peak_error);
      s.set("mechanisms.quill4.F_min_n", run.force_min);
      s.set("mechanisms.quill4.F_max_n", run.force_max);
      writeCsv(circle, out + "/quill4_circle.csv");
      std::printf("quill, 1 mm circle at 2 Hz: peak TCP error %.3g m, cable forces %.4f..%.4f N\n", run.peak_error,
                  run.force_min, run.force_max);
    }
    // Spillover: the paper's sampled cascade, built on the lumped beam, on the two-mode
    // cantilever: the one-sample map's spectral radius at rest.
    const double spillover =
        sampledMechanismLoopRest(paperStandModal(2), MechanismController(paperStand(paper))).spectral_radius;
    s.set("mechanisms.spillover.m2.spectral_radius", spillover);
    std::printf("spillover, sampled cascade on the two-mode cantilever: spectral radius %.9f\n", spillover);

    // The paper's own values (section 2.1, 4.1.1, 4.2.1).
    const double paper_values[][2] = {{10.8108, 0}, {4.635e-3, 0}, {10.8109, 0}, {4604.75, 0}, {0.998, 0}, {0.63, 0},
                                      {16432, 0}, {131, 0}, {7.98e-4, 0}, {8.74e-4, 0}, {0.15, 0}, {0.20, 0},
                                      {0.035, 0}, {0.005, 0}};
    const char* paper_keys[] = {"beam.f_damped_hz", "beam.zeta", "beam.f_undamped_hz", "beam.k", "beam.m", "beam.b",
                                "cable.kL", "cable.bL", "drives.I1", "drives.I2", "drives.kt1", "drives.kt2",
                                "drives.bM1", "drives.bM2"};
    for (std::size_t i = 0; i < sizeof paper_keys / sizeof paper_keys[0]; ++i)
      s.set(std::string("paper.") + paper_keys[i], paper_values[i][0]);
    s.set("paper.tracking.torque.peak_error_m", 5e-5);
    s.set("paper.frf.beam_alone.peak_hz", 10.81);
    s.set("paper.frf.beam_alone.peak_db", 20 * std::log10(1 / (2 * 4.635e-3)));
    s.set("paper.frf.controlled.max_abs_db", 0.0);
    s.write(out + "/summary.json");

    // report.md: paper against library.
    std::ofstream md(out + "/report.md");
    md << "# cablestiff: the paper reproduced\n\nGenerated by `reproduce`" << (quick ? " (quick: 20 s chirp)" : "")
       << ". All values SI; `summary.json` holds them. \"sampled\": the stand's 1 kHz loop; \"continuous\": "
          "the continuous-time loop.\n\n| figure | paper | library |\n|---|---|---|\n";
    const auto line = [&](const std::string& what, const std::string& paper_text, double v) {
      char b[64];
      std::snprintf(b, sizeof b, "%.6g", v);
      md << "| " << what << " | " << paper_text << " | " << b << " |\n";
    };
    for (std::size_t i = 0; i < sizeof paper_keys / sizeof paper_keys[0]; ++i) {
      char p[32];
      std::snprintf(p, sizeof p, "%.6g", paper_values[i][0]);
      // k is computed from E, J, L (eq. 7): the free vibration gives f and zeta, not k.
      const bool computed = std::string(paper_keys[i]) == "beam.k";
      line(std::string(paper_keys[i]) + (computed ? " (computed from E, J, L, eq. 7)" : " (identified)"), p,
           s[paper_keys[i]]);
    }
    line("torque mode, sampled: peak tracking error [m]", "about 5e-5", s["tracking.sampled.torque.peak_error_m"]);
    line("position mode, sampled: peak tracking error [m]", "larger than torque mode (see note)",
         s["tracking.sampled.position.peak_error_m"]);
    line("position mode, sampled, drives seen at the previous ramp's end: peak tracking error [m]", "-",
         s["tracking.sampled.position_ramp_end.peak_error_m"]);
    line("torque mode, continuous: peak tracking error [m]", "-", s["tracking.continuous.torque.peak_error_m"]);
    line("beam alone: peak tracking error [m]", "-", s["tracking.beam_alone.peak_error_m"]);
    for (const char* v : {"beam_alone", "prestressed", "torque", "position"})
      line(std::string("chatter, orthogonal cutting, K_f 1e9 N/m^2: absolute stable width [m], ") + v, "-",
           s[std::string("chatter.") + v + ".b_lim_abs_m"]);
    line("chatter: the torque-mode control's limit over the beam alone's", "raised (motivation, not quantified)",
         s["chatter.controlled_over_beam"]);
    for (int n = 1; n <= 3; ++n)
      line("three-mode cantilever: undamped eigenfrequency " + std::to_string(n) + " [Hz]",
           n == 1 ? "10.8109 (the beam's, Fig. 5)" : "-", s["mechanisms.cantilever.f_hz." + std::to_string(n)]);
    line("four-cable quill, 1 mm circle at 2 Hz: peak TCP error [m]", "-", s["mechanisms.quill4.circle.peak_error_m"]);
    line("four-cable quill, 1 mm circle: cable forces min [N] (pre-load 30 N)", "-", s["mechanisms.quill4.F_min_n"]);
    line("four-cable quill, 1 mm circle: cable forces max [N]", "-", s["mechanisms.quill4.F_max_n"]);
    line("the stand's sampled cascade on the two-mode cantilever: spectral radius (< 1: stable)", "-",
         s["mechanisms.spillover.m2.spectral_radius"]);
    line("torque mode, sampled: F2 min [N] (pre-load 30 N)", "-", s["tracking.sampled.torque.F2_min_n"]);
    line("torque mode, sampled: F2 max [N]", "-", s["tracking.sampled.torque.F2_max_n"]);
    line("beam alone FRF peak [Hz]", "10.81", s["frf.beam_alone.peak_hz"]);
    line("beam alone FRF peak [dB]", "about 40.7", s["frf.beam_alone.peak_db"]);
    line("pre-stressed cables at 0.1 Hz [dB]", "-", s["frf.prestressed.low_frequency_db"]);
    line("controlled FRF, torque, continuous: max abs [dB]", "0 (balanced)", s["frf.continuous.torque.max_abs_db"]);
    line("controlled FRF, position, continuous: max abs [dB]", "0 (balanced)", s["frf.continuous.position.max_abs_db"]);
    line("torque chirp against linearised: max diff [dB]", "-", s["frf.continuous.torque.chirp_max_abs_db_diff"]);
    line("static stiffness / k, plain observer", "- (not in the paper)", s["stiffness.static_gain.observer"]);
    line("stiffness / k at 0.01 Hz, ideal measurement (static: unbounded)", "-", s["stiffness.static_gain.ideal"]);
    line("stiffness / k at 0.01 Hz, disturbance observer (static: unbounded)", "-",
         s["stiffness.static_gain.disturbance_observer"]);
    md << "\nWhat differs from the paper and why: the geometry (drive positions, pulley radii) is not given in "
          "the paper; the library's (docs/model.md) is used, so cable forces and currents are that stand's. The controller "
          "runs at 1 kHz with zero-order hold as on the stand; the continuous loop is its exact twin for "
          "analysis. The paper's typos are corrected as docs/model.md lists. Position mode with "
          "ideal servos comes out more precise than torque mode (docs/control.md explains why); the "
          "paper's ordering is not asserted. The identification runs on the library's own records of the "
          "paper's stand with sensor noise.\n\n"
          "![tracking](tracking.png)\n\n![frequency responses](frf.png)\n";
    if (!md) throw std::runtime_error("reproduce: cannot write report.md");
    std::printf("wrote %s/summary.json, %s/report.md, tracking.png, frf.png and their CSV\n", out.c_str(), out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "reproduce: %s\n", e.what());
    return 1;
  }
  return 0;
}
