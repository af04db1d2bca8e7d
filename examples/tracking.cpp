// Trajectory tracking (paper Figs. 10 and 12, scenario "Trajectory tracking" of
// docs/model.md): the default C1 moves in position mode and torque mode, the stand's
// sampled 1 kHz loop with the observer, recorded every 0.1 ms so that what happens between
// the samples shows (the cable-force ripple). Writes tracking_<mode>.csv and
// tracking_<mode>.png into --out (default results/) and prints a summary table, with
// position mode's other servo reading, the continuous loop and the beam alone beside it.
#include <cablestiff/analysis/feasibility.hpp>
#include <cablestiff/analysis/variants.hpp>
#include <cablestiff/sim/closed_loop.hpp>
#include <cablestiff/io/csv.hpp>

#include <cstdio>
#include <string>

#include "support/cli.hpp"
#include "support/gnuplot.hpp"

namespace {

using namespace cablestiff;

void row(const char* name, const ClosedLoopResult& r) {
  const bool torque = r.mode == DriveMode::torque;
  std::printf("%-26s %12.4e %12.4e %9.3f %9.3f %9.3f %9.3f", name, r.peakError(), r.rmsError(),
              ClosedLoopResult::minOf(r.F1), ClosedLoopResult::maxOf(r.F1), ClosedLoopResult::minOf(r.F2),
              ClosedLoopResult::maxOf(r.F2));
  if (torque)
    std::printf(" %9.3f %9.3f\n", feasibility(r).i1_peak.value, feasibility(r).i2_peak.value);
  else
    std::printf(" %9s %9s\n", "-", "-");
}

void figure(const std::string& out, const std::string& name, const std::string& title) {
  const std::string csv = out + "/" + name + ".csv", png = out + "/" + name + ".png";
  const std::string script =
      "set terminal pngcairo size 1000,700 font ',10'\n"
      "set output '" + png + "'\n"
      "set datafile separator ','\n"
      "set multiplot layout 2,1 title '" + title + "'\n"
      "set grid\nset ylabel 'x [mm]'\nset key top right\n"
      "plot '" + csv + "' using 1:($4*1e3) skip 1 with lines lw 1.5 title 'TCP x_n', "
      "'' using 1:($3*1e3) skip 1 with lines dt 2 lw 1.5 title 'desired x_{nd}'\n"
      "set xlabel 't [s]'\nset ylabel 'x_{nd} - x_n [{/Symbol m}m]'\n"
      "plot '" + csv + "' using 1:($5*1e6) skip 1 with lines lw 1.2 title 'tracking error'\n"
      "unset multiplot\n";
  if (examples::plot(out + "/" + name + ".gp", script)) std::printf("wrote %s\n", png.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const auto opt = examples::parseOptions(
      argc, argv,
      "The default moves in torque and position mode (paper Figs. 10, 12): "
      "tracking_{torque,position}.csv/.png.");
  const Parameters<double> plant = opt.params;
  const MoveSequence traj = defaultMoves();

  ClosedLoopOptions o;
  o.record_period = o.controller.sample_period / 10;
  o.mode = DriveMode::torque;
  const ClosedLoopResult torque = simulate(plant, traj, o);
  o.mode = DriveMode::position;
  const ClosedLoopResult position = simulate(plant, traj, o);
  o.controller.servo_reading = ServoReading::rampEnd;
  const ClosedLoopResult position_ramp_end = simulate(plant, traj, o);
  o.controller.servo_reading = ServoReading::command;
  o.continuous = true;
  const ClosedLoopResult position_c = simulate(plant, traj, o);
  o.mode = DriveMode::torque;
  const ClosedLoopResult torque_c = simulate(plant, traj, o);

  // The beam alone, its cart following the same trajectory.
  const Series beam = excite(Variant::beam_alone, plant, traj);
  double beam_peak = 0;
  for (std::size_t i = 0; i < beam["t"].size(); ++i)
    beam_peak = std::max(beam_peak, std::abs(beam["x_nd"][i] - beam["x_n"][i]));

  for (const auto* r : {&torque, &position}) {
    const std::string name = r->mode == DriveMode::torque ? "tracking_torque" : "tracking_position";
    writeCsv(r->series(), opt.out + "/" + name + ".csv");
    std::printf("wrote %s/%s.csv\n", opt.out.c_str(), name.c_str());
    figure(opt.out, name,
           std::string("Tracking, drives in ") + (r->mode == DriveMode::torque ? "torque" : "position") +
               " mode (sampled 1 kHz loop with observer)");
  }

  std::printf("\nDefault C1 trajectory (docs/model.md), F2d = 30 N\n");
  std::printf("%-26s %12s %12s %9s %9s %9s %9s %9s %9s\n", "loop", "peak err [m]", "rms err [m]",
              "F1 min", "F1 max", "F2 min", "F2 max", "|i1| max", "|i2| max");
  row("sampled, torque mode", torque);
  row("sampled, position mode", position);
  row("  drives seen at ramp end", position_ramp_end);
  row("continuous, torque mode", torque_c);
  row("continuous, position mode", position_c);
  std::printf("%-26s %12.4e\n", "beam alone (no cables)", beam_peak);
  std::printf("records every %.1f ms; position mode sees the drives at the command just issued "
              "(ServoReading::command) or, one sample old, at the end of the previous ramp (rampEnd)\n",
              o.record_period * 1e3);
  std::printf("paper (section 4.2.2): torque mode peak error about 5e-5 m\n");
  return 0;
}
