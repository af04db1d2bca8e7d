// Frequency responses x_n / x_nd (paper Figs. 9 and 11; the scenario of
// docs/frequency-response.md): the default log chirp drives each variant -- beam alone,
// pre-stressed cables with the drives locked, controlled in position and in torque mode
// (the continuous loop and the stand's sampled 1 kHz loop) -- and the whole-record FFT
// estimate is set beside the linearised response at the same rest. A stepped sine on the beam alone checks the
// chirp estimate by a second method. Writes frf_<variant>.csv (estimate and linearised
// curve), frf_<variant>_welch.csv (H1 with coherence), fig9_bode.png, fig11_bode.png and
// prints the resonance table and what each run demanded of the stand. Then what the
// stand can deliver: the sampled loops again, a stepped sine with tension-only cables (and
// the current limit of --current-limit, if given), frf_<variant>_tension_only.csv and
// deliverable_bode.png, and the largest chirp amplitude whose full band keeps both
// cables taut (and the currents within the limit).
#include <cablestiff/analysis/feasibility.hpp>
#include <cablestiff/analysis/variants.hpp>
#include <cablestiff/io/csv.hpp>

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
  FrequencyResponse chirp{}, welch{}, linear{};  ///< `chirp`: the run's estimate (see `estimate`)
  std::string estimate = "chirp";               ///< how `chirp` was measured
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

void writeCsv(const std::string& out, const Run& r) {
  std::vector<double> cd, cp, ld, lp, wd, wp;
  for (std::size_t i = 0; i < r.chirp.f.size(); ++i) {
    cd.push_back(FrequencyResponse::db(r.chirp.H[i]));
    cp.push_back(FrequencyResponse::degrees(r.chirp.H[i]));
    ld.push_back(FrequencyResponse::db(r.linear.H[i]));
    lp.push_back(FrequencyResponse::degrees(r.linear.H[i]));
  }
  Series t;
  t.add("f [Hz]", r.chirp.f).add("chirp |H| [dB]", cd).add("chirp phase [deg]", cp)
      .add("linearised |H| [dB]", ld).add("linearised phase [deg]", lp);
  writeCsv(t, out + "/frf_" + r.name + ".csv");
  Series w;
  w.add("f [Hz]", r.welch.f).add("H1 |H| [dB]", r.welch.magnitudeDb()).add("H1 phase [deg]", r.welch.phaseDeg())
      .add("coherence [-]", r.welch.coherence);
  writeCsv(w, out + "/frf_" + r.name + "_welch.csv");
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
           ", " + runs[k]->estimate + "', " + csv + " using 1:4 skip 1 with lines dt 2 lw 1.6 lc rgb 'black' notitle";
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

/// Where a response first parts from the linearised one by more than 1 dB [Hz] (NaN:
/// nowhere on its grid).
double firstParting(const FrequencyResponse& r, const FrequencyResponse& linear) {
  for (std::size_t i = 0; i < r.f.size(); ++i)
    if (std::abs(FrequencyResponse::db(r.H[i]) - FrequencyResponse::db(linear.H[i])) > 1) return r.f[i];
  return NAN;
}

/// What the stand can deliver, for the sampled runs given (bilateral cables, no limit):
/// a stepped sine at the chirp's amplitude with tension-only cables in the plant (the
/// controller's model keeps the bilateral law it was designed with) and the current limit
/// (0: none; torque mode), estimated per step: the first-harmonic response, which is
/// what a slackening stand delivers (a whole-record chirp estimate of a nonlinear run
/// spreads the distortion over the band). Then the largest chirp amplitude whose full
/// band is feasible with the bilateral model.
void deliverable(const std::string& out, const Parameters<double>& plant, const LogChirp& chirp, double limit,
                 const std::vector<const Run*>& bilateral) {
  Parameters<double> stand = plant;
  stand.cable_law = CableLaw::tensionOnly;
  const double i_max = limit > 0 ? limit : INFINITY;
  SteppedSineSettings ss;
  ss.amplitude = chirp.amplitude;
  const SteppedSine stepped = SteppedSine::logarithmic(std::max(0.2, chirp.f0), chirp.f1, 30, ss);
  char limited[64] = "";
  if (limit > 0) std::snprintf(limited, sizeof limited, ", currents limited to %.4g A", limit);
  std::printf("\nWhat the stand can deliver at %.3f m: tension-only cables%s; stepped sine, 30 steps %.1f-%.0f Hz\n",
              chirp.amplitude, limited, std::max(0.2, chirp.f0), chirp.f1);
  std::printf("%-30s %10s %12s %12s %18s\n", "variant", "intervals", "slack [s]", "max|dB|", "parts by 1 dB at");
  std::vector<Run> runs;
  for (const Run* b : bilateral) {
    Run r = *b;
    r.name += "_tension_only";
    r.title += ", tension-only";
    r.estimate = "stepped sine";
    ClosedLoopOptions o;
    o.controller_model = plant;  // the model has the bilateral cables, the stand does not
    o.controller.current_limit1 = o.controller.current_limit2 = i_max;
    const ClosedLoopOptions vo = variantOptions(r.variant, o);
    const ClosedLoopResult res = simulate(stand, stepped, vo);
    r.chirp = estimateFrfSteppedSine(res.t, res.x_nd, res.x_n, stepped);
    r.welch = r.chirp;
    r.welch.coherence.assign(r.chirp.f.size(), NAN);
    r.linear = linearModel(r.variant, plant, vo).on(r.chirp.f);
    r.demand = feasibility(res);
    double slack_s = 0;
    for (const SlackInterval& sl : res.slack) slack_s += sl.t_end - sl.t_begin;
    writeCsv(out, r);
    std::printf("%-30s %10zu %12.3f %12.3f %15.3f Hz\n", r.name.c_str(), res.slack.size(), slack_s,
                r.chirp.maxAbsDb(), firstParting(r.chirp, r.linear));
    runs.push_back(r);
  }
  std::vector<const Run*> plotted;
  for (std::size_t k = 0; k < runs.size(); ++k) plotted.push_back(bilateral[k]), plotted.push_back(&runs[k]);
  bode(out, "deliverable_bode", "Sampled loops at 0.01 m: bilateral (chirp) against tension-only cables (stepped sine)",
       plotted);

  // The largest feasible amplitude: the demands scale about linearly with the amplitude
  // from the rest values (F_i at the pre-load, the holding currents); checked by a run
  // at the scaled amplitude (bilateral model) and lowered by 5 % until it passes.
  const auto rest = preloadedRest(plant, ClosedLoopOptions{}.controller.F2d);
  const PlantForces<double> f0 = plantForces(plant, rest.state, CartInput<double>{});
  std::printf("\nLargest chirp amplitude with the full band feasible (bilateral model: both cables taut%s)\n",
              limit > 0 ? ", currents within the limit" : "");
  for (const Run* b : bilateral) {
    const Feasibility& d = b->demand;
    double scale = std::min(f0.left.force / (f0.left.force - d.F1_min.value),
                            f0.right.force / (f0.right.force - d.F2_min.value));
    if (limit > 0 && b->variant == Variant::torque_mode)
      scale = std::min({scale, (limit - std::abs(rest.holding.i1)) / (d.i1_peak.value - std::abs(rest.holding.i1)),
                        (limit - std::abs(rest.holding.i2)) / (d.i2_peak.value - std::abs(rest.holding.i2))});
    LogChirp c = chirp;
    c.amplitude = chirp.amplitude * scale;
    Feasibility check;
    bool ok = false;
    for (int tries = 0; tries < 10 && !ok; ++tries) {
      if (tries) c.amplitude *= 0.95;
      ClosedLoopOptions o;
      check = feasibility(simulate(plant, c, variantOptions(b->variant, o)));
      ok = check.cablesStayTaut() && check.withinCurrents(i_max, i_max);
    }
    if (!ok) {
      std::printf("%-22s no feasible amplitude found down to %.4g m\n", b->name.c_str(), c.amplitude);
      continue;
    }
    char currents[64] = "no currents (ideal position servos)";  // Feasibility: NaN peaks
    if (!std::isnan(check.i1_peak.value))
      std::snprintf(currents, sizeof currents, "|i1| %.3f A, |i2| %.3f A", check.i1_peak.value,
                    check.i2_peak.value);
    std::printf("%-22s %.4g m (%.3g %% of %.3f m): F1 min %.3f N, F2 min %.3f N, %s\n", b->name.c_str(),
                c.amplitude, 100 * c.amplitude / chirp.amplitude, chirp.amplitude, check.F1_min.value,
                check.F2_min.value, currents);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const auto opt = examples::parseOptions(
      argc, argv,
      "Frequency responses of the beam alone, the pre-stressed cables and both controlled modes "
      "(paper Figs. 9, 11): the log chirp 0.1-50 Hz, 0.01 m.",
      {{"--sweep", 100.0, "the chirp's sweep [s]"},
       {"--rest", 20.0, "the rest after it [s]"},
       {"--current-limit", 0.0, "the drives' current limit for what the stand can deliver [A]; 0: none"}});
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
    o.continuous = !r.sampled;
    o.progress = [&bar](double t) { bar(t); };
    const Series rec = excite(r.variant, plant, chirp, o);
    r.chirp = estimateFrfWholeRecord(rec["t"], rec["x_nd"], rec["x_n"], fmin, fmax);
    r.welch = estimateFrfWelch(rec["t"], rec["x_nd"], rec["x_n"], std::max(fmin, 1.001 / welch.segment), fmax, welch);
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
  const Series srec = excite(Variant::beam_alone, plant, stepped, so);
  const FrequencyResponse sest = estimateFrfSteppedSine(srec["t"], srec["x_nd"], srec["x_n"], stepped);
  const LinearModel beam = beamAloneModel(plant);
  double stepped_worst = 0;
  for (std::size_t i = 0; i < sest.f.size(); ++i)
    stepped_worst = std::max(stepped_worst,
                             std::abs(FrequencyResponse::db(sest.H[i]) - FrequencyResponse::db(beam.at(sest.f[i]))));
  Series st;
  st.add("f [Hz]", sest.f).add("stepped sine |H| [dB]", sest.magnitudeDb())
      .add("stepped sine phase [deg]", sest.phaseDeg())
      .add("linearised |H| [dB]", beam.on(sest.f).magnitudeDb());
  writeCsv(st, opt.out + "/frf_beam_alone_stepped.csv");

  bode(opt.out, "fig9_bode", "Fig. 9: drives in position mode against the beam alone",
       {&runs[0], &runs[2], &runs[3]});
  bode(opt.out, "fig11_bode", "Fig. 11: beam, beam with pre-stressed cables, beam with cables under control",
       {&runs[0], &runs[1], &runs[4], &runs[5]});

  std::printf("\nResonances and levels over %.2f-%.0f Hz (chirp: whole-record FFT estimate)\n", fmin, fmax);
  std::printf("%-22s %10s %10s %10s %10s %11s %11s\n", "variant", "chirp peak", "at [Hz]", "lin. peak", "at [Hz]",
              "max|dB| lin", "chirp-lin");
  for (const Run& r : runs) {
    const auto pc = peak(r.chirp), pl = peak(r.linear);
    std::printf("%-22s %10.3f %10.3f %10.3f %10.3f %11.4f %11.4f\n", r.name.c_str(), pc.second, pc.first,
                pl.second, pl.first, r.linear.maxAbsDb(), r.chirp.maxDbDifference(r.linear));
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

  deliverable(opt.out, plant, chirp, opt.number("--current-limit"), {&runs[3], &runs[5]});
  return 0;
}
