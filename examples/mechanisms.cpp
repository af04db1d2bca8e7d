// The three mechanism presets side by side (docs/mechanisms.md): the paper's stand
// (paperStand), the same stand on a three-mode cantilever (paperStandModal(3)) under the
// stand's one-mode cascade and under a cascade that knows its three modes, and the
// four-cable quill held in x and z (quill4). Each runs
// its continuous loop under the generic cascade (full-state measurement) along the
// paper's C3 moves (the quill: along x and, half as far, backwards along z; then a 1 mm
// circle at 2 Hz), and is linearised at its pre-loaded rest for the reference-to-TCP
// response and the TCP compliance, 0.1-200 Hz. Prints, per preset, the peak TCP error,
// the cable-force range, the slowest pole and the static tip stiffness with the drives
// held (structure, cables' elastic and geometric terms). Writes
// mechanisms_frf.csv, mechanisms_summary.csv, mechanisms_tracking_<preset>.csv,
// mechanisms_frf.png and mechanisms_tracking.png into --out (default results/). Then the
// same presets under their sampled controllers at 1 kHz, with the observer's estimate
// (mechanisms_sampled_<preset>.csv), the presets' mechanism files
// (mechanism_<preset>.json) and, with --mechanism FILE, one's own mechanism under its
// sampled controller (mechanisms_sampled_file.csv). The sampled loops' frequency
// responses at the samples, each loop's one-sample map linearised at its rest
// (mechanisms_sampled_frf.csv and .png, the largest response in 30-200 Hz printed: the
// second mode's). Last the
// zero-order milling lobes on the quill's two-direction TCP compliance
// (milling_lobes_quill4.csv), and the wrench-feasible workspaces and least stiffness of
// the stand and the quill: workspace_stand.csv, workspace_quill4.csv and workspace.png.
#include <cablestiff/analysis/linear.hpp>
#include <cablestiff/analysis/milling.hpp>
#include <cablestiff/analysis/spillover.hpp>
#include <cablestiff/analysis/workspace.hpp>
#include <cablestiff/io/csv.hpp>
#include <cablestiff/io/mechanism_json.hpp>
#include <cablestiff/mechanism.hpp>
#include <cablestiff/mechanism/loop_linearization.hpp>
#include <cablestiff/mechanism/sampled_loop.hpp>
#include <cablestiff/mechanism/tip_paths.hpp>
#include <cablestiff/sim/mechanism_loop.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "support/cli.hpp"
#include "support/gnuplot.hpp"

namespace {

using namespace cablestiff;

/// What the example reports of one preset.
struct PresetResult {
  std::string name, title;
  int cables = 0, directions = 0;
  MechanismRunFigures moves{};
  double slowest = 0;           ///< max Re(eig A) [1/s]
  Eigen::MatrixXd stiffness;    ///< static tip stiffness at the rest, drives held, d x d [N/m]
  MechanismLoopLinearization linear;
};

/// A figure of two panels, `path`.png from `path`.gp: each panel's gnuplot settings and
/// plot list (CSV with a header line).
void twoPanelFigure(const std::string& path, const std::string& top, const std::string& top_plots,
                    const std::string& bottom, const std::string& bottom_plots) {
  const std::string png = path + ".png";
  const std::string script = "set terminal pngcairo size 1000,900 font ',10'\nset output '" + png +
                             "'\nset datafile separator ','\nset multiplot layout 2,1\nset grid\n" + top + "plot " +
                             top_plots + "\n" + bottom + "plot " + bottom_plots + "\nunset multiplot\n";
  if (examples::plot(path + ".gp", script)) std::printf("wrote %s\n", png.c_str());
}

/// The presets' line colours, in order.
const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};

/// The two-panel frequency-response figure `path`.png of the CSV `csv` (f, then |H_xx|
/// [dB] and |G_xx| [m/N] per preset, in order), its panels titled `reference_title` and
/// `compliance_title`; `more_compliance` is appended to the compliance panel's plots.
void frfFigure(const std::string& path, const std::string& csv, const std::vector<PresetResult>& presets,
               const std::string& reference_title, const std::string& compliance_title,
               const std::string& more_compliance = "") {
  const std::string q = "'" + csv + "'";
  std::string h_plots, g_plots;
  for (std::size_t k = 0; k < presets.size(); ++k) {
    const std::string lc = std::string(" lc rgb '") + kColours[k] + "' title '" + presets[k].title + "'";
    h_plots += (k ? ", " : "") + q + " using 1:" + std::to_string(2 + 2 * k) + " skip 1 with lines lw 1.6" + lc;
    g_plots += (k ? ", " : "") + q + " using 1:" + std::to_string(3 + 2 * k) + " skip 1 with lines lw 1.6" + lc;
  }
  twoPanelFigure(path,
                 "set logscale x\nset xrange [0.1:200]\nset xlabel 'f [Hz]'\nset ylabel '|x_n / x_d| [dB]'\n"
                 "set key bottom left\nset title '" + reference_title + "'\n",
                 h_plots,
                 "set logscale y\nset format y '10^{%L}'\nset ylabel '|x_n / f_{tip}| [m/N]'\nset key top right\n"
                 "set title '" + compliance_title + "'\n",
                 g_plots + more_compliance);
}

/// Runs plant + cascade(model, method) along `reference` and linearises it at its rest.
template <int PlantSize, int FilterSize, class Reference>
PresetResult runPreset(std::string name, std::string title, const Mechanism<double>& plant,
                       const Mechanism<double>& model, TensionMethod method, Reference reference, double duration,
                       std::vector<double> breakpoints, const std::string& out) {
  MechanismCascadeSettings settings;
  settings.method = method;
  PresetResult r;
  r.name = std::move(name), r.title = std::move(title);
  r.cables = plant.cableCount(), r.directions = plant.directionCount();
  MechanismLoop<PlantSize, FilterSize, Reference> loop(plant, MechanismCascade(model, settings), reference);
  const Series run = simulateMechanismLoop(loop, duration, std::move(breakpoints), 1e-3);
  writeCsv(run, out + "/mechanisms_tracking_" + r.name + ".csv");
  r.moves = mechanismRunFigures(run, plant);

  MechanismData<double> data(plant);
  const Eigen::Matrix<double, PlantSize, 1> rest = loop.restState().template head<PlantSize>();
  computeCables(plant, data, rest, MechanismInput<double>(plant));
  r.stiffness = tipStiffness(plant, data).total();
  r.linear = linearizeMechanismLoop<PlantSize, FilterSize>(plant, MechanismCascade(model, settings));
  r.slowest = largestRealPart(r.linear);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const auto opt = examples::parseOptions(
      argc, argv,
      "The paper's stand, the stand on a three-mode cantilever and the four-cable quill under the generic cascade: "
      "tracking, cable forces, frequency responses and static stiffness side by side.",
      {},
      {{"--mechanism", "",
        "a mechanism file of your own (JSON, as this program writes mechanism_<preset>.json): run under its sampled "
        "controller too"}});
  const Parameters<double>& p = opt.params;
  const MoveSequence c3 = defaultMoves(MoveProfile::c3);
  const Mechanism<double> stand = paperStand(p), cantilever = paperStandModal(3, {}, p), quill = quill4(p);
  const MovesAlong along_x{c3, Eigen::VectorXd::Ones(1)};
  const MovesAlong diagonal{c3, Eigen::Vector2d(1.0, -0.5)};

  // The loops' sizes from the presets' layouts.
  constexpr DriveMode T = DriveMode::torque;
  constexpr MechanismLayout S = paperStandLayout, C = paperStandModalLayout(3), Q = quill4Layout;
  std::vector<PresetResult> presets;
  presets.push_back(runPreset<S.plantStates(T), S.filters()>("stand", "paper stand", stand, stand,
                                                              TensionMethod::preload, along_x, c3.duration(),
                                                              c3.breakpoints(), opt.out));
  presets.push_back(runPreset<C.plantStates(T), C.filters()>("cantilever3", "stand on the 3-mode cantilever",
                                                              cantilever, stand, TensionMethod::preload, along_x,
                                                              c3.duration(), c3.breakpoints(), opt.out));
  presets.push_back(runPreset<Q.plantStates(T), Q.filters()>("quill4", "four-cable quill", quill, quill,
                                                              TensionMethod::improved, diagonal, c3.duration(),
                                                              c3.breakpoints(), opt.out));
  presets.push_back(runPreset<C.plantStates(T), C.filters()>("cantilever3_modal", "3-mode cantilever, modal cascade",
                                                              cantilever, cantilever, TensionMethod::preload, along_x,
                                                              c3.duration(), c3.breakpoints(), opt.out));

  // The quill's circle (C3 fade-in over 0.5 s, then 1 mm radius at 2 Hz).
  MechanismCascadeSettings improved;
  improved.method = TensionMethod::improved;
  const Series circle =
      simulateMechanismLoop(MechanismLoop<Q.plantStates(T), Q.filters(), FadedCircle>(
                                quill, MechanismCascade(quill, improved), FadedCircle{}),
                            2.0, {}, 1e-3);
  writeCsv(circle, opt.out + "/mechanisms_tracking_quill4_circle.csv");
  const MechanismRunFigures circle_figures = mechanismRunFigures(circle, quill);

  std::printf("continuous loops under the generic cascade, full-state measurement, the C3 moves (%.1f s)\n",
              c3.duration());
  std::printf("%-32s %14s %22s %14s %18s\n", "preset", "peak |e| [m]", "cable forces [N]", "slowest [1/s]",
              "K held [N/m]");
  std::vector<double> index, peak, f_min, f_max, slowest, k_xx, k_zz;
  for (std::size_t k = 0; k < presets.size(); ++k) {
    const PresetResult& r = presets[k];
    std::printf("%-32s %14.3e %10.4f..%10.4f %14.4f %18.6g\n", r.title.c_str(), r.moves.peak_error,
                r.moves.force_min, r.moves.force_max, r.slowest, r.stiffness(0, 0));
    index.push_back(static_cast<double>(k)), peak.push_back(r.moves.peak_error);
    f_min.push_back(r.moves.force_min), f_max.push_back(r.moves.force_max), slowest.push_back(r.slowest);
    k_xx.push_back(r.stiffness(0, 0)), k_zz.push_back(r.stiffness(r.stiffness.rows() - 1, r.stiffness.cols() - 1));
  }
  const Eigen::MatrixXd& Kq = presets[2].stiffness;
  std::printf("quill static stiffness, drives held [N/m]: [[%.6g, %.3g], [%.3g, %.6g]]\n", Kq(0, 0), Kq(0, 1), Kq(1, 0), Kq(1, 1));
  std::printf("quill, 1 mm circle at 2 Hz: peak |e| %.3e m, cable forces %.4f..%.4f N\n", circle_figures.peak_error,
              circle_figures.force_min, circle_figures.force_max);
  std::printf("(the stand, the quill and the modal cascade: the cascade's model is the plant, so the error is the\n"
              " integrator's; the cantilever: the cascade's lumped beam misses the second and third modes)\n");
  Series summary;
  summary.add("preset (0 stand, 1 cantilever3, 2 quill4, 3 cantilever3_modal)", index).add("peak |e| C3 moves [m]", peak);
  summary.add("F_min [N]", f_min).add("F_max [N]", f_max).add("slowest pole [1/s]", slowest);
  summary.add("K_xx drives held [N/m]", k_xx).add("K_zz drives held (quill; else K_xx) [N/m]", k_zz);
  writeCsv(summary, opt.out + "/mechanisms_summary.csv");

  // The same presets under their sampled controllers at 1 kHz (mechanism/controller.hpp):
  // the observer estimates the state from the drive angles and the TCP.
  std::printf("\nsampled loops at 1 kHz, the observer's estimate from the drives and the TCP, the C3 moves\n");
  std::printf("%-32s %14s %22s\n", "preset", "peak |e| [m]", "cable forces [N]");
  const auto sampled = [&](const PresetResult& r, const Mechanism<double>& plant, const Mechanism<double>& model,
                           TensionMethod method, const auto& reference) {
    MechanismControllerSettings s;
    s.cascade.method = method;
    const Series run = runSampledMechanismLoop(plant, MechanismController(model, s), reference, c3.duration());
    writeCsv(run, opt.out + "/mechanisms_sampled_" + r.name + ".csv");
    const MechanismRunFigures fig = mechanismRunFigures(run, plant);
    std::printf("%-32s %14.3e %10.4f..%10.4f\n", r.title.c_str(), fig.peak_error, fig.force_min, fig.force_max);
  };
  sampled(presets[0], stand, stand, TensionMethod::preload, along_x);
  sampled(presets[1], cantilever, stand, TensionMethod::preload, along_x);
  sampled(presets[2], quill, quill, TensionMethod::improved, diagonal);
  sampled(presets[3], cantilever, cantilever, TensionMethod::preload, along_x);
  std::printf("wrote %s/mechanisms_sampled_*.csv\n", opt.out.c_str());

  // The presets' mechanism files (io/mechanism_json.hpp), templates for one's own; and one's
  // own, if given, under its sampled controller along the C3 moves in its first direction.
  for (const auto& [name, m] : {std::pair<const char*, const Mechanism<double>*>{"stand", &stand},
                                {"cantilever3", &cantilever}, {"quill4", &quill}}) {
    std::ofstream file(opt.out + "/mechanism_" + name + ".json");
    writeMechanismJson(file, *m);
    file << "\n";
  }
  std::printf("wrote %s/mechanism_stand.json, mechanism_cantilever3.json and mechanism_quill4.json\n",
              opt.out.c_str());
  if (!opt.text("--mechanism").empty()) {
    Mechanism<double> mine;
    try {
      mine = readMechanismJson(opt.text("--mechanism"));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "--mechanism: %s\n", e.what());
      return 2;
    }
    const MechanismLayout l(mine);
    const TensionMethod method = l.cables == l.directions + 1 ? TensionMethod::preload : TensionMethod::improved;
    PresetResult r;
    r.name = "file", r.title = mine.name;
    const MovesAlong along_first{c3, Eigen::VectorXd::Unit(l.directions, 0)};
    sampled(r, mine, mine, method, along_first);
    MechanismControllerSettings settings;
    settings.cascade.method = method;
    MechanismData<double> data(mine);
    computeCables(mine, data, mechanismRest(mine, MechanismController(mine, settings).restTensions()).state,
                  MechanismInput<double>(mine));
    const Eigen::MatrixXd K = tipStiffness(mine, data).total();
    std::printf("'%s': %d cables, %d directions, %d modes; tip stiffness at rest, drives held, K_00 = %.6g N/m\n",
                mine.name.c_str(), l.cables, l.directions, l.modes, K(0, 0));
  }

  // Frequency responses of the linearised loops: the reference-to-TCP response (x to x;
  // the quill's x to z too) and the compliance at the TCP.
  const std::vector<double> f = logGrid(0.1, 200.0, 400);
  Series frf;
  frf.add("f [Hz]", f);
  for (const PresetResult& r : presets) {
    std::vector<double> h, g;
    for (double fk : f) {
      h.push_back(FrequencyResponse::db(referenceToTcp(r.linear, fk)(0, 0)));
      g.push_back(std::abs(tcpCompliance(r.linear, fk)(0, 0)));
    }
    frf.add("|H_xx| " + r.name + " [dB]", h).add("|G_xx| " + r.name + " [m/N]", g);
  }
  std::vector<double> h_zx, g_zz;
  for (double fk : f) {
    h_zx.push_back(std::abs(referenceToTcp(presets[2].linear, fk)(1, 0)));
    g_zz.push_back(std::abs(tcpCompliance(presets[2].linear, fk)(1, 1)));
  }
  frf.add("|H_zx| quill4 [-]", h_zx).add("|G_zz| quill4 [m/N]", g_zz);
  writeCsv(frf, opt.out + "/mechanisms_frf.csv");
  double worst_diagonal = 0;
  const std::vector<double>& quill_h = frf["|H_xx| quill4"];
  for (std::size_t k = 0; k < f.size() && f[k] <= 20.0; ++k) worst_diagonal = std::max(worst_diagonal, std::abs(quill_h[k]));
  std::printf("quill reference to TCP, 0.1-20 Hz: |H_xx| within %.2e dB of 0 dB\n", worst_diagonal);
  std::printf("wrote %s/mechanisms_frf.csv, mechanisms_summary.csv and mechanisms_tracking_*.csv\n", opt.out.c_str());

  const std::string dir = opt.out, fcsv = "'" + dir + "/mechanisms_frf.csv'";
  const std::string g_zz_column = std::to_string(3 + 2 * presets.size());  // after f and (H, G) per preset, H_zx
  frfFigure(dir + "/mechanisms_frf", dir + "/mechanisms_frf.csv", presets,
            "Reference to TCP, continuous loops linearised at the rest", "Compliance at the TCP",
            ", " + fcsv + " using 1:" + g_zz_column +
                " skip 1 with lines lw 1.2 dt 2 lc rgb '#2ca02c' title 'four-cable quill, z'");

  // The sampled loops at the samples (analysis/spillover.hpp): the reference-to-TCP
  // response and the compliance in x, from each loop's one-sample map at its rest.
  std::printf("\nsampled loops at 1 kHz, frequency responses at the samples: the highest peak in 30-200 Hz\n");
  std::printf("%-32s %24s %28s\n", "preset", "|H_xx| [dB] at [Hz]", "|G_xx| [m/N] at [Hz]");
  Series sampled_frf;
  sampled_frf.add("f [Hz]", f);
  const auto sampledResponse = [&](const PresetResult& r, const Mechanism<double>& plant, const Mechanism<double>& model,
                                   TensionMethod method) {
    MechanismControllerSettings s;
    s.cascade.method = method;
    const SampledMechanismLoop loop(plant, MechanismController(model, s));
    const SampledLoopRest rest = sampledMechanismLoopRest(loop);
    std::vector<double> h, g;
    for (double fk : f) {
      const SampledMechanismResponse q = sampledMechanismResponse(loop, rest, fk);
      h.push_back(FrequencyResponse::db(q.reference_to_tcp(0, 0)));
      g.push_back(std::abs(q.compliance(0, 0)));
    }
    // The highest local maximum of v in 30-200 Hz (a mode's peak), and where; NaN if none.
    const auto peak = [&](const std::vector<double>& v) {
      std::pair<double, double> best{NAN, NAN};
      for (std::size_t k = 1; k + 1 < f.size(); ++k)
        if (f[k] >= 30 && v[k] > v[k - 1] && v[k] > v[k + 1] && !(v[k] <= best.first)) best = {v[k], f[k]};
      return best;
    };
    const auto [h_peak, f_h] = peak(h);
    const auto [g_peak, f_g] = peak(g);
    sampled_frf.add("|H_xx| " + r.name + " [dB]", h).add("|G_xx| " + r.name + " [m/N]", g);
    if (std::isnan(h_peak) && std::isnan(g_peak))
      std::printf("%-32s %24s %28s\n", r.title.c_str(), "no peak", "no peak");
    else
      std::printf("%-32s %12.2f at %8.2f %16.3e at %8.2f\n", r.title.c_str(), h_peak, f_h, g_peak, f_g);
  };
  sampledResponse(presets[0], stand, stand, TensionMethod::preload);
  sampledResponse(presets[1], cantilever, stand, TensionMethod::preload);
  sampledResponse(presets[2], quill, quill, TensionMethod::improved);
  sampledResponse(presets[3], cantilever, cantilever, TensionMethod::preload);
  writeCsv(sampled_frf, opt.out + "/mechanisms_sampled_frf.csv");
  frfFigure(dir + "/mechanisms_sampled_frf", dir + "/mechanisms_sampled_frf.csv", presets,
            "Reference to TCP, sampled loops at the samples, 1 kHz", "Compliance at the TCP, sampled");
  std::printf("wrote %s/mechanisms_sampled_frf.csv\n", opt.out.c_str());

  std::string e_plots, force_plots;
  for (std::size_t k = 0; k < presets.size(); ++k) {
    const std::string csv = "'" + dir + "/mechanisms_tracking_" + presets[k].name + ".csv'";
    const std::string lc = std::string(" lc rgb '") + kColours[k] + "'";
    e_plots += (k ? ", " : "") + csv + " using 1:(abs($3)+1e-16) skip 1 with lines lw 1.4" + lc + " title '" +
               presets[k].title + ", x'";
    for (int i = 0; i < presets[k].cables; ++i) {
      const int column = 2 + 2 * presets[k].directions + 2 * i;  // t, (x_d, e) per direction, (F, i) per cable
      force_plots += std::string(force_plots.empty() ? "" : ", ") + csv + " using 1:" + std::to_string(column) +
                     " skip 1 with lines lw 1.2" + lc + (i ? " notitle" : " title '" + presets[k].title + "'");
    }
  }
  twoPanelFigure(dir + "/mechanisms_tracking",
                 "set xlabel 't [s]'\nset logscale y\nset format y '10^{%L}'\nset ylabel '|e| [m]'\n"
                 "set key bottom right\nset title 'TCP error along the C3 moves (full-state measurement)'\n",
                 e_plots,
                 "unset logscale y\nset format y '%g'\nset ylabel 'cable force [N]'\nset key top right\n"
                 "set title 'Cable forces'\n",
                 force_plots);

  // Milling on the quill's two-direction compliance at the TCP (analysis/milling.hpp): feed
  // along x, normal along z; a four-tooth cutter in an aluminium alloy (K_t 796 MPa, K_r
  // 0.212), slotting and half-immersion down milling.
  ComplianceMatrix quill_g;
  quill_g.f = logGrid(0.1, 200.0, 4000);
  for (double fk : quill_g.f) quill_g.G.push_back(tcpCompliance(presets[2].linear, fk));
  std::printf("\nmilling on the quill's compliance, 4 teeth, K_t 796 MPa, K_r 0.212:\n");
  for (double immersion : {1.0, 0.5}) {
    MillingCut cut;
    cut.radial_immersion = immersion;
    const StabilityLobes ml = millingLobes(quill_g, cut);
    std::printf("  %s: absolute limiting depth %.5g m at %.3f Hz\n", immersion == 1 ? "slotting" : "half immersion, down",
                ml.b_lim_abs_m, ml.f_abs_hz);
    if (immersion == 1) writeCsv(lobeSeries(ml), opt.out + "/milling_lobes_quill4.csv");
  }

  // Wrench-feasible workspaces (analysis/workspace.hpp), tensions within 10-100 N: the
  // stand over cart position and tip deflection against |F| <= 5 N, the quill over its
  // cart's x and z (tip undeflected) against |F_x|, |F_z| <= 10 N.
  const TensionBounds window{10, 100, 30};
  const std::vector<WorkspacePoint> ws = wrenchFeasibleWorkspace(
      stand, workspaceGrid(stand, {linearGrid(-0.5, 0.5, 101)}, {linearGrid(-0.025, 0.025, 101)}),
      forceBox(Eigen::VectorXd::Constant(1, 5.0)), window);
  const std::vector<WorkspacePoint> wq = wrenchFeasibleWorkspace(
      quill, workspaceGrid(quill, {linearGrid(-0.4, 0.4, 41), linearGrid(-0.4, 0.4, 41)}, {}),
      forceBox(Eigen::Vector2d(10.0, 10.0)), window);
  writeCsv(workspaceSeries(stand, ws), opt.out + "/workspace_stand.csv");
  writeCsv(workspaceSeries(quill, wq), opt.out + "/workspace_quill4.csv");
  const auto report = [](const char* title, const std::vector<WorkspacePoint>& w) {
    std::size_t feasible = 0;
    double k_lo = INFINITY, k_hi = -INFINITY;
    for (const WorkspacePoint& p : w)
      if (p.feasible) ++feasible, k_lo = std::min(k_lo, p.least_stiffness), k_hi = std::max(k_hi, p.least_stiffness);
    std::printf("%s: %zu of %zu poses feasible; least stiffness there %.6g to %.6g N/m\n", title, feasible, w.size(),
                k_lo, k_hi);
  };
  std::printf("\nwrench-feasible workspaces, tensions within 10-100 N:\n");
  report("  stand, cart -0.5..0.5 m x deflection -25..25 mm, |F| <= 5 N", ws);
  report("  quill, cart x, z -0.4..0.4 m, |F_x|, |F_z| <= 10 N", wq);
  double w_lo = INFINITY, w_hi = -INFINITY;
  for (const WorkspacePoint& p : ws)
    if (p.feasible && p.pose.cart[0] == 0.0)
      w_lo = std::min(w_lo, p.pose.deflection[0]), w_hi = std::max(w_hi, p.pose.deflection[0]);
  std::printf("  stand at cart 0: deflections %.1f to %.1f mm can be held\n", 1e3 * w_lo, 1e3 * w_hi);
  std::printf("wrote %s/workspace_stand.csv and workspace_quill4.csv\n", opt.out.c_str());
  const std::string map = "set view map\nset palette rgb 33,13,10\nset cblabel 'least stiffness [N/m]'\n";
  twoPanelFigure(dir + "/workspace",
                 map + "set xlabel 'cart x [m]'\nset ylabel 'tip deflection [mm]'\n"
                       "set title 'Stand: where the cables hold the tip against |F| <= 5 N (10-100 N)'\n",
                 "'" + dir + "/workspace_stand.csv' using 1:($2*1e3):($4 > 0 ? $7 : 1/0) skip 1 with image notitle",
                 map + "set xlabel 'cart x [m]'\nset ylabel 'cart z [m]'\n"
                       "set title 'Four-cable quill: against |F_x|, |F_z| <= 10 N, tip undeflected'\n",
                 "'" + dir + "/workspace_quill4.csv' using 1:2:($6 > 0 ? $9 : 1/0) skip 1 with image notitle");
  return 0;
}
