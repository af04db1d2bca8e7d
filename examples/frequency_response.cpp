// Frequency responses x_n / x_nd (paper Figs. 9 and 11, spec scenario "Frequency
// response"): the spec's log chirp drives each variant -- beam alone, pre-stressed cables
// with the drives locked, controlled in position and in torque mode (the continuous loop
// and the stand's sampled 1 kHz loop) -- and the whole-record FFT estimate is set beside
// the linearised response at the same rest. A stepped sine on the beam alone checks the
// chirp estimate by a second method. Writes frf_<variant>.csv (estimate and linearised
// curve), frf_<variant>_welch.csv (H1 with coherence), fig9_bode.png, fig11_bode.png and
// prints the resonance table and what each run demanded of the stand.
#include <cablestiff/analysis/feasibility.hpp>
#include <cablestiff/analysis/variants.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "support/gnuplot.hpp"
#include "support/progress.hpp"

namespace {

using namespace cablestiff;

struct Run {
  Variant variant;
  bool sampled;
  std::string name, title;
  FrequencyResponse chirp{}, welch{}, linear{};
  Feasibility demand{};          ///< what the chirp demanded of the stand
  double first_slack_hz = NAN;  ///< chirp frequency at the first non-positive cable force
};

/// Peak magnitude [dB] and its frequency over a response.
std::pair<double, double> peak(const FrequencyResponse& r) {
  double p = -1e300, f = 0;
  for (std::size_t i = 0; i < r.f.size(); ++i)
    if (FrequencyResponse::db(r.H[i]) > p) p = FrequencyResponse::db(r.H[i]), f = r.f[i];
  return {f, p};
}

double maxAbsDb(const FrequencyResponse& r) {
  double m = 0;
  for (auto h : r.H) m = std::max(m, std::abs(FrequencyResponse::db(h)));
  return m;
}

void writeCsv(const std::string& out, const Run& r) {
  std::vector<double> cd, cp, ld, lp, wd, wp;
  for (std::size_t i = 0; i < r.chirp.f.size(); ++i) {
    cd.push_back(FrequencyResponse::db(r.chirp.H[i]));
    cp.push_back(FrequencyResponse::degrees(r.chirp.H[i]));
    ld.push_back(FrequencyResponse::db(r.linear.H[i]));
    lp.push_back(FrequencyResponse::degrees(r.linear.H[i]));
  }
  CsvTable t;
  t.add("f [Hz]", r.chirp.f).add("chirp |H| [dB]", cd).add("chirp phase [deg]", cp)
      .add("linearised |H| [dB]", ld).add("linearised phase [deg]", lp);
  t.write(out + "/frf_" + r.name + ".csv");
  CsvTable w;
  w.add("f [Hz]", r.welch.f).add("H1 |H| [dB]", r.welch.magnitudeDb()).add("H1 phase [deg]", r.welch.phaseDeg())
      .add("coherence [-]", r.welch.coherence);
  w.write(out + "/frf_" + r.name + "_welch.csv");
}

/// A two-panel Bode plot (magnitude over phase, log frequency axis) of the given runs.
void bode(const std::string& out, const std::string& file, const std::string& title,
          const std::vector<const Run*>& runs) {
  std::string mag, ph;
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"};
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const std::string csv = "'" + out + "/frf_" + runs[k]->name + ".csv'";
    const std::string c = colours[k % 5];
    const std::string sep = k ? ", " : "";
    mag += sep + csv + " using 1:2 skip 1 with lines lw 1.6 lc rgb '" + c + "' title '" + runs[k]->title +
           ", chirp', " + csv + " using 1:4 skip 1 with lines dt 2 lw 1.6 lc rgb 'black' notitle";
    ph += sep + csv + " using 1:3 skip 1 with lines lw 1.6 lc rgb '" + c + "' notitle, " + csv +
          " using 1:5 skip 1 with lines dt 2 lw 1.6 lc rgb 'black' notitle";
  }
  const std::string png = out + "/" + file + ".png";
  const std::string script =
      "set terminal pngcairo size 1000,760 font ',10'\n"
      "set output '" + png + "'\n"
      "set datafile separator ','\n"
      "set multiplot layout 2,1 title '" + title + " (dashed black: linearised)'\n"
      "set logscale x\nset xrange [0.1:50]\nset grid xtics mxtics ytics\nset key bottom left\n"
      "set ylabel '|x_n / x_{nd}| [dB]'\nplot " + mag + "\n"
      "set xlabel 'f [Hz]'\nset ylabel 'phase [deg]'\nset yrange [-200:200]\nset ytics 90\nplot " + ph + "\n"
      "unset multiplot\n";
  if (examples::plot(out + "/" + file + ".gp", script)) std::printf("wrote %s\n", png.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const auto opt = examples::parseOptions(
      argc, argv,
      "usage: frequency_response [--out DIR] [--params FILE] [--sweep S] [--rest S]\n"
      "  the spec's log chirp 0.1-50 Hz, 0.01 m; --sweep and --rest shorten it (defaults 100 s, 20 s)",
      {{"--sweep", 100.0}, {"--rest", 20.0}});
  const Parameters<double> plant = opt.params;
  LogChirp chirp;
  chirp.sweep = opt.number("--sweep");
  chirp.rest = opt.number("--rest");
  chirp.validate();
  const double fmin = std::max(chirp.f0, 1.0 / chirp.duration()), fmax = chirp.f1;
  WelchOptions welch;
  welch.segment = std::min(welch.segment, chirp.duration() / 3);

  std::vector<Run> runs = {
      {Variant::beam_alone, false, "beam_alone", "beam alone"},
      {Variant::prestressed, false, "prestressed", "pre-stressed cables, drives locked"},
      {Variant::position_mode, false, "position_continuous", "position mode, continuous"},
      {Variant::position_mode, true, "position_sampled", "position mode, sampled 1 kHz"},
      {Variant::torque_mode, false, "torque_continuous", "torque mode, continuous"},
      {Variant::torque_mode, true, "torque_sampled", "torque mode, sampled 1 kHz"},
  };
  std::printf("log chirp %.1f-%.0f Hz, %.3f m, %.0f s sweep + %.0f s rest, recorded at 1 kHz\n", chirp.f0,
              chirp.f1, chirp.amplitude, chirp.sweep, chirp.rest);
  for (Run& r : runs) {
    examples::ProgressLine bar(r.name, chirp.duration());
    ClosedLoopOptions o;
    o.controller.model = plant;  // the controller and observer know the stand they run on
    o.continuous = !r.sampled;
    o.progress = [&bar](double t) { bar(t); };
    const ExcitationRecord rec = excite(r.variant, plant, chirp, o);
    r.chirp = estimateFrfWholeRecord(rec.t, rec.x_nd, rec.x_n, fmin, fmax);
    r.welch = estimateFrfWelch(rec.t, rec.x_nd, rec.x_n, std::max(fmin, 1 / welch.segment), fmax, welch);
    r.linear = linearModel(r.variant, plant, o).on(r.chirp.f);
    r.demand = feasibility(rec);
    if (!r.demand.cablesStayTaut()) r.first_slack_hz = chirp.frequency(r.demand.first_slack_t);
    writeCsv(opt.out, r);
    std::printf("  %-22s %6.1f s wall; wrote frf_%s.csv, frf_%s_welch.csv\n", r.name.c_str(), bar.elapsed(),
                r.name.c_str(), r.name.c_str());
  }

  // Second method: a stepped sine on the beam alone against its chirp estimate and the
  // linearised curve (settling 20 s: the beam's transients decay with 1/(zeta w) = 3.2 s).
  SteppedSineSettings ss;
  ss.amplitude = chirp.amplitude;
  ss.settle_time = 20;
  const SteppedSine stepped = SteppedSine::logarithmic(0.5, 40, 15, ss);
  ClosedLoopOptions so;
  const ExcitationRecord srec = excite(Variant::beam_alone, plant, stepped, so);
  const FrequencyResponse sest = estimateFrfSteppedSine(srec.t, srec.x_nd, srec.x_n, stepped);
  const LinearModel beam = beamAloneModel(plant);
  double stepped_worst = 0;
  for (std::size_t i = 0; i < sest.f.size(); ++i)
    stepped_worst = std::max(stepped_worst,
                             std::abs(FrequencyResponse::db(sest.H[i]) - FrequencyResponse::db(beam.at(sest.f[i]))));
  CsvTable st;
  st.add("f [Hz]", sest.f).add("stepped sine |H| [dB]", sest.magnitudeDb())
      .add("stepped sine phase [deg]", sest.phaseDeg())
      .add("linearised |H| [dB]", beam.on(sest.f).magnitudeDb());
  st.write(opt.out + "/frf_beam_alone_stepped.csv");

  bode(opt.out, "fig9_bode", "Fig. 9: drives in position mode against the beam alone",
       {&runs[0], &runs[2], &runs[3]});
  bode(opt.out, "fig11_bode", "Fig. 11: beam, beam with pre-stressed cables, beam with cables under control",
       {&runs[0], &runs[1], &runs[4], &runs[5]});

  std::printf("\nResonances and levels over %.2f-%.0f Hz (chirp: whole-record FFT estimate)\n", fmin, fmax);
  std::printf("%-22s %10s %10s %10s %10s %11s %11s\n", "variant", "chirp peak", "at [Hz]", "lin. peak", "at [Hz]",
              "max|dB| lin", "chirp-lin");
  for (const Run& r : runs) {
    const auto pc = peak(r.chirp), pl = peak(r.linear);
    double diff = 0;
    for (std::size_t i = 0; i < r.chirp.f.size(); ++i)
      diff = std::max(diff, std::abs(FrequencyResponse::db(r.chirp.H[i]) - FrequencyResponse::db(r.linear.H[i])));
    std::printf("%-22s %10.3f %10.3f %10.3f %10.3f %11.4f %11.4f\n", r.name.c_str(), pc.second, pc.first,
                pl.second, pl.first, maxAbsDb(r.linear), diff);
  }
  std::printf("(the linearised curve is the continuous loop's; the sampled rows differ from it by the sampling)\n");
  std::printf("pre-stressed cables at %.3f Hz: %.3f dB\n", runs[1].linear.f.front(),
              FrequencyResponse::db(runs[1].linear.H.front()));
  std::printf("stepped sine, beam alone, 15 frequencies 0.5-40 Hz: largest difference to the linearised %.4f dB\n",
              stepped_worst);

  for (int k : {3, 5}) {  // sampled against continuous
    const Run &s = runs[k], &c = runs[k - 1];
    double part = NAN, worst = 0;
    for (std::size_t i = 0; i < s.chirp.f.size(); ++i) {
      const double d = std::abs(FrequencyResponse::db(s.chirp.H[i]) - FrequencyResponse::db(c.chirp.H[i]));
      worst = std::max(worst, d);
      if (std::isnan(part) && d > 1) part = s.chirp.f[i];
    }
    const std::string where = std::isnan(part) ? "no frequency of the band" : std::to_string(part) + " Hz";
    std::printf("%s against continuous: largest difference %.3f dB; parts by more than 1 dB at %s\n",
                s.name.c_str(), worst, where.c_str());
  }

  std::printf("\nWhat the chirp demanded of the stand (no cable law, no current limit in this run)\n");
  std::printf("%-22s %10s %10s %10s %10s %16s\n", "variant", "F1 min [N]", "F2 min [N]", "|i1| [A]", "|i2| [A]",
              "slack from [Hz]");
  for (const Run& r : runs)
    std::printf("%-22s %10.2f %10.2f %10.2f %10.2f %16.3f\n", r.name.c_str(), r.demand.F1_min.value,
                r.demand.F2_min.value, r.demand.i1_peak.value, r.demand.i2_peak.value, r.first_slack_hz);
  std::printf("paper (4.1.1, 4.2.1): beam peak at 10.81 Hz, about 40.7 dB; controlled loop balanced (0 dB)\n");
  return 0;
}
