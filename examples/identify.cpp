// Parameter identification (paper section 2.1) from recorded CSV data:
//   --beam FILE    free vibration, columns "t [s]" and "x_n [m]" (or "a_n [m/s^2]")
//   --sweep1 FILE  current sweep on drive 1, columns t [s], x [m], x_n [m], phi1 [rad],
//   --sweep2 FILE  phi2 [rad], i1 [A], i2 [A] (current sweep on drive 2); 1 kHz or any
//                  uniform rate, encoders from any zero
//   --static FILE  tip loads and deflections (a stand's weights), columns "F [N]" and
//                  "x_n [m]": the beam's k from them with its 95 % interval; without
//                  it k is computed from E, J, L (eq. 7), which the free vibration
//                  cannot give
// Without record files it first writes the library's own records of the paper's stand,
// with realistic sensor noise (10 um on x_n, 17-bit encoders, unknown encoder zeros), and
// identifies from those. --params gives the stand's geometry; --length, --youngs-modulus
// and --second-moment the cantilever for k (eq. 7). Prints the parameters with their
// 95 % bootstrap intervals, writes identified.json (load it with --params in any
// example) and the verification plot identify_verification.png: measured against
// re-simulated spectra with the identified parameters and the measured currents (the
// paper's Figs. 6 and 7).
#include <cablestiff/identification/beam.hpp>
#include <cablestiff/identification/drives.hpp>
#include <cablestiff/identification/experiments.hpp>
#include <cablestiff/identification/static_stiffness.hpp>
#include <cablestiff/io/csv.hpp>
#include <cablestiff/io/json.hpp>
#include <cablestiff/sim/integrator.hpp>
#include <cablestiff/systems.hpp>

#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "support/gnuplot.hpp"
#include "support/paper_records.hpp"

namespace {

using namespace cablestiff;

void writeBeamCsv(const std::string& path, const FreeVibrationRecord& r) {
  Series t;
  t.add("t [s]", r.t).add("x_n [m]", r.x_n).add("a_n [m/s^2]", r.a_n);
  writeCsv(t, path);
}

void writeSweepCsv(const std::string& path, const DriveSweepRecord& r) {
  Series t;
  t.add("t [s]", r.t).add("x [m]", r.x).add("x_n [m]", r.x_n).add("phi1 [rad]", r.phi1).add("phi2 [rad]", r.phi2)
      .add("i1 [A]", r.i1).add("i2 [A]", r.i2);
  writeCsv(t, path);
}

DriveSweepRecord readSweepCsv(const std::string& path) {
  const Series t = readCsv(path);
  return {t.column("t"), t.column("x"), t.column("x_n"), t.column("phi1"), t.column("phi2"), t.column("i1"),
          t.column("i2")};
}

/// The measured currents, linearly interpolated, as the plant's input.
struct RecordedCurrents {
  const DriveSweepRecord* r;
  double dt;
  DriveCurrents<double> operator()(double t) const {
    const double s = std::clamp((t - r->t.front()) / dt, 0.0, double(r->t.size() - 1));
    const auto i = std::min<std::size_t>(static_cast<std::size_t>(s), r->t.size() - 2);
    const double w = s - i;
    return {(1 - w) * r->i1[i] + w * r->i1[i + 1], (1 - w) * r->i2[i] + w * r->i2[i + 1]};
  }
};

/// Amplitude spectrum |FFT| / n of a record (mean removed) at bins in [f0, f1].
void spectrum(const std::vector<double>& x, double dt, double f0, double f1, std::vector<double>& f,
              std::vector<double>& a) {
  std::vector<double> v = x;
  double mean = 0;
  for (double s : v) mean += s;
  mean /= v.size();
  for (double& s : v) s -= mean;
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> X;
  fft.fwd(X, v);
  f.clear(), a.clear();
  for (std::size_t k = 1; k <= v.size() / 2; ++k) {
    const double fk = k / (v.size() * dt);
    if (fk < f0 || fk > f1) continue;
    f.push_back(fk);
    a.push_back(2 * std::abs(X[k]) / v.size());
  }
}

/// Re-simulates a sweep with the identified parameters and the measured currents, from
/// the identified model's rest under the measured initial currents; writes the spectra.
void verify(const std::string& out, const std::string& name, const Parameters<double>& p, const DriveSweepRecord& r,
            int drive) {
  const double dt = (r.t.back() - r.t.front()) / (r.t.size() - 1);
  const double F2 = -p.kt2 * r.i2.front() / p.r2;  // at rest kt2 i2 = -F2 r2
  const auto rest = preloadedRest(p, F2);
  const TorqueModeSystem<FixedCart, RecordedCurrents> sys{p, FixedCart{}, RecordedCurrents{&r, dt}};
  std::vector<double> times;
  for (double t : r.t) times.push_back(t - r.t.front());
  IntegratorOptions o;
  o.rtol = 1e-9;
  o.atol = 1e-12;
  o.max_step = dt;  // the input is piecewise linear between the samples
  const auto sim = integrate(sys, 0.0, rest.state, times, {}, o);
  std::vector<double> xs, ps;
  for (const auto& x : sim.x) xs.push_back(x[idx::xn]), ps.push_back(x[drive == 1 ? idx::phi1 : idx::phi2]);
  std::vector<double> f, am, as, pm, pa;
  spectrum(r.x_n, dt, 0.3, 40, f, am);
  spectrum(xs, dt, 0.3, 40, f, as);
  spectrum(drive == 1 ? r.phi1 : r.phi2, dt, 0.3, 40, f, pm);
  spectrum(ps, dt, 0.3, 40, f, pa);
  Series t;
  t.add("f [Hz]", f).add("x_n measured [m]", am).add("x_n simulated [m]", as).add("phi measured [rad]", pm)
      .add("phi simulated [rad]", pa);
  writeCsv(t, out + "/" + name + ".csv");
}

void printEstimate(const Estimate& e, double paper) {
  std::printf("  %-8s %14.6g   95%% [%.6g, %.6g]   ls se %.3g", e.name.c_str(), e.value, e.ci_low, e.ci_high,
              e.ls_std_error);
  if (std::isfinite(paper)) std::printf("   paper %g", paper);
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  const auto opt = examples::parseOptions(
      argc, argv,
      "Parameter identification (paper section 2.1) from recorded CSV files; without record files it "
      "writes and identifies the library's own noisy records of the paper's stand.",
      {{"--length", 0.95, "the cantilever's length L for k (eq. 7) [m]"},
       {"--youngs-modulus", 70e9, "its Young's modulus E [Pa]"},
       {"--second-moment", 1.88e-8, "its second moment of area J [m^4]"}},
      {{"--beam", "", "free vibration: columns t [s] and x_n [m] (or a_n [m/s^2])"},
       {"--sweep1", "", "current sweep on drive 1: t [s], x [m], x_n [m], phi1 [rad], phi2 [rad], i1 [A], i2 [A]"},
       {"--sweep2", "", "current sweep on drive 2, the same columns"},
       {"--static", "", "tip loads and deflections, F [N] and x_n [m]: k from them with its 95 % interval "
                        "(without it, k is computed from E, J, L)"}});
  std::string beam_csv = opt.text("--beam"), s1_csv = opt.text("--sweep1"), s2_csv = opt.text("--sweep2");
  if (beam_csv.empty() != s1_csv.empty() || s1_csv.empty() != s2_csv.empty()) {
    std::fprintf(stderr, "identify: give all of --beam, --sweep1, --sweep2, or none\n");
    return 2;
  }
  try {
    if (beam_csv.empty()) {
      const Parameters<double> paper;
      beam_csv = opt.out + "/record_beam_release.csv";
      s1_csv = opt.out + "/record_sweep_drive1.csv";
      s2_csv = opt.out + "/record_sweep_drive2.csv";
      const examples::PaperStandRecords rec = examples::paperStandRecords(paper);
      writeBeamCsv(beam_csv, rec.release);
      writeSweepCsv(s1_csv, rec.sweep1);
      writeSweepCsv(s2_csv, rec.sweep2);
      std::printf("wrote the paper stand's records (10 um x_n noise, 17-bit encoders, encoder zeros 0.7 and -1.3 rad):\n"
                  "  %s\n  %s\n  %s\n", beam_csv.c_str(), s1_csv.c_str(), s2_csv.c_str());
    }
    // 2.1.1: the beam.
    const Series bt = readCsv(beam_csv);
    const std::vector<double>& t = bt.column("t");
    if (t.size() < 2) throw std::invalid_argument(beam_csv + ": fewer than 2 rows");
    BeamIdentificationOptions bo;
    bo.cantilever.length = opt.number("--length");
    bo.cantilever.youngs_modulus = opt.number("--youngs-modulus");
    bo.cantilever.second_moment = opt.number("--second-moment");
    const BeamIdentification beam =
        identifyBeam(bt.has("x_n") ? bt.column("x_n") : bt.column("a_n"), (t.back() - t.front()) / (t.size() - 1), bo);
    // k from the static record if there is one (m and b then follow from it, eq. 8).
    BeamModel beam_model = beam.beam;
    std::optional<StaticStiffness> statics;
    if (!opt.text("--static").empty()) {
      const Series sr = readCsv(opt.text("--static"));
      statics = identifyStaticStiffness({sr.column("F"), sr.column("x_n")});
      beam_model = beamFromStiffness(statics->k, beam.f_undamped, beam.zeta);
    }
    Parameters<double> known = opt.params;
    known.k = beam_model.k, known.m = beam_model.m, known.b = beam_model.b;
    // 2.1.2-2.1.3: cables and drives.
    const DriveSweepRecord s1 = readSweepCsv(s1_csv), s2 = readSweepCsv(s2_csv);
    const CableDriveIdentification id = identifyCableAndDrives(known, s1, s2);

    const Parameters<double> paper;
    std::printf("\nBeam (2.1.1), %d periods:\n", beam.periods);
    std::printf("  f_beam_d %.6f Hz (paper 10.8108)\n  zeta     %.6e, spread %.2e (paper 4.635e-3)\n"
                "  f_beam   %.6f Hz (paper 10.8109)\n", beam.f_damped, beam.zeta, beam.zeta_spread, beam.f_undamped);
    if (statics)
      std::printf("  k %.3f N/m from the static record (%d rows, 95 %% [%.3f, %.3f], gauge zero %.3g m, residual rms "
                  "%.3g m)\n", statics->k, statics->rows, statics->ci_low, statics->ci_high, statics->offset,
                  statics->residual_rms);
    else
      std::printf("  k %.3f N/m computed from E, J, L (eq. 7; paper 4604.75)\n", beam_model.k);
    std::printf("  m %.6f kg (0.998), b %.6f N s/m (0.63)\n", beam_model.m, beam_model.b);
    const Regression& g = id.regression;
    std::printf("\nCables and drives (2.1.2-2.1.3): %ld rows, condition %.3g, residual rms %.3g N of %.3g N\n", g.rows,
                g.condition, g.residual_rms, g.y_rms);
    const double paper_values[] = {paper.kL, paper.bL, NAN, NAN, paper.I1, paper.bM1, paper.kt1,
                                   paper.I2, paper.bM2, paper.kt2};
    for (std::size_t j = 0; j < g.unknowns.size(); ++j) printEstimate(g.unknowns[j], paper_values[j]);
    std::printf("  (95 %% intervals: moving-block bootstrap, 0.5 s blocks, %d replicates; estimates and intervals\n"
                "   corrected by SIMEX for the x_n noise, estimated at %.3g m and %.3g m in the two records)\n",
                RegressionOptions{}.replicates, id.x_n_noise[0], id.x_n_noise[1]);

    const std::string json = opt.out + "/identified.json";
    {
      std::ofstream f(json);
      f << "{\n  \"parameters\": ";
      writeParametersJson(f, id.parameters, "  ");
      f << ",\n  \"beam\": {\"f_damped_hz\": " << beam.f_damped << ", \"zeta\": " << beam.zeta
        << ", \"zeta_spread\": " << beam.zeta_spread << ", \"f_undamped_hz\": " << beam.f_undamped
        << ", \"periods\": " << beam.periods << ", \"k_source\": ";
      if (statics) {
        // An interval of 1/k that reaches 0 leaves k unbounded above: null in JSON.
        f << "\"static record\", \"k_ci95\": [" << statics->ci_low << ", ";
        if (std::isfinite(statics->ci_high))
          f << statics->ci_high << "]";
        else
          f << "null]";
      } else {
        f << "\"computed from E, J, L (eq. 7)\"";
      }
      f << "},\n  \"regression\": {\"rows\": " << g.rows
        << ", \"condition\": " << g.condition << ", \"residual_rms_n\": " << g.residual_rms
        << ", \"interval\": \"95 % moving-block bootstrap, SIMEX noise-bias correction\", \"x_n_noise_m\": ["
        << id.x_n_noise[0] << ", " << id.x_n_noise[1] << "], \"estimates\": {";
      for (std::size_t j = 0; j < g.unknowns.size(); ++j) {
        const Estimate& e = g.unknowns[j];
        f << (j ? ", " : "") << "\"" << e.name << "\": {\"value\": " << e.value << ", \"ls_std_error\": "
          << e.ls_std_error << ", \"ci95\": [" << e.ci_low << ", " << e.ci_high << "], \"noise_bias\": " << e.noise_bias
          << "}";
      }
      f << "}}\n}\n";
      if (!f) throw std::runtime_error("cannot write " + json);
    }
    readParametersJson(json);  // what the examples will load
    std::printf("\nwrote %s (use it with --params in any example)\n", json.c_str());

    verify(opt.out, "identify_verification_drive1", id.parameters, s1, 1);
    verify(opt.out, "identify_verification_drive2", id.parameters, s2, 2);
    const std::string png = opt.out + "/identify_verification.png";
    std::string script = "set terminal pngcairo size 1000,760 font ',10'\nset output '" + png +
                         "'\nset datafile separator ','\nset multiplot layout 2,2 title 'Identified model against "
                         "the record: amplitude spectra, measured currents as input (paper Figs. 6, 7)'\n"
                         "set logscale xy\nset grid\nset xlabel 'f [Hz]'\n";
    for (int d = 1; d <= 2; ++d) {
      const std::string csv = "'" + opt.out + "/identify_verification_drive" + std::to_string(d) + ".csv'";
      script += "set ylabel '|x_n| [m]'\nset title 'sweep on drive " + std::to_string(d) + ": tip'\nplot " + csv +
                " using 1:2 skip 1 with lines title 'measured', '' using 1:3 skip 1 with lines dt 2 lw 1.5 title "
                "'simulated'\nset ylabel '|phi" + std::to_string(d) + "| [rad]'\nset title 'sweep on drive " +
                std::to_string(d) + ": its angle'\nplot " + csv +
                " using 1:4 skip 1 with lines title 'measured', '' using 1:5 skip 1 with lines dt 2 lw 1.5 title "
                "'simulated'\n";
    }
    script += "unset multiplot\n";
    if (examples::plot(opt.out + "/identify_verification.gp", script)) std::printf("wrote %s\n", png.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "identify: %s\n", e.what());
    return 1;
  }
  return 0;
}
