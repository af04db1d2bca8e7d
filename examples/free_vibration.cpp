// Free vibration of the quill tip (paper Fig. 5, scenario "Free vibration" of docs/model.md):
// the cart fixed, the tip released from x_n = 1 mm, once without cables (the paper's
// identification experiment) and once with the cables pre-stressed to 30 N and the drives
// locked. Writes free_vibration.csv and free_vibration.png into --out (default results/).
#include <cablestiff/cablestiff.hpp>
#include <cablestiff/io/csv.hpp>
#include <cablestiff/sim/integrator.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <vector>

#include "support/cli.hpp"
#include "support/gnuplot.hpp"

namespace {

// Damped eigenfrequency [Hz] and damping ratio of the oscillatory pole pair of A.
void modalData(const Eigen::Matrix2d& A, double& f_damped, double& zeta) {
  const std::complex<double> s = A.eigenvalues()[0];
  f_damped = std::abs(s.imag()) / (2 * M_PI);
  zeta = -s.real() / std::abs(s);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cablestiff;
  const auto opt = examples::parseOptions(
      argc, argv,
      "The tip released from 1 mm, without and with the pre-stressed cables (paper Fig. 5): "
      "free_vibration.csv/.png.");

  const Parameters<double> p = opt.params;
  const auto rest = preloadedRest(p, 30.0);
  const double x0 = 1e-3;  // release from 1 mm [m]

  std::vector<double> times;
  for (int i = 0; i <= 3000; ++i) times.push_back(i * 1e-3);  // 3 s at 1 kHz

  IntegratorOptions cv;
  cv.method = IntegratorMethod::adams;
  cv.rtol = 1e-10;
  cv.atol = 1e-14;
  const auto beam = integrate(BeamAloneSystem<>{p}, 0.0, Eigen::Vector2d(x0, 0.0), times, {}, cv);
  const LockedCablesSystem<> locked_sys{p, rest.state[idx::phi1], rest.state[idx::phi2]};
  const auto locked = integrate(locked_sys, 0.0, Eigen::Vector2d(x0, 0.0), times, {}, cv);

  // Exact damped oscillator for the beam alone.
  const double w = std::sqrt(p.k / p.m), z = p.b / (2 * std::sqrt(p.k * p.m));
  const double wd = w * std::sqrt(1 - z * z);
  std::vector<double> xb, xe, xl;
  double max_err = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double t = times[i];
    xe.push_back(x0 * std::exp(-z * w * t) * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t)));
    xb.push_back(beam.x[i][0]);
    xl.push_back(locked.x[i][0]);
    max_err = std::max(max_err, std::abs(xb.back() - xe.back()));
  }
  const std::string csv = opt.out + "/free_vibration.csv";
  writeCsv(Series()
               .add("t [s]", times)
               .add("x_n beam alone [m]", xb)
               .add("x_n exact [m]", xe)
               .add("x_n locked cables [m]", xl),
           csv);

  double fb, zb, fl, zl;
  modalData(linearizeBeamAlone(p, TipState<double>::Zero()).A, fb, zb);
  modalData(linearizeLockedCables(p, TipState<double>::Zero(), rest.state[idx::phi1],
                                  rest.state[idx::phi2]).A, fl, zl);

  std::printf("Pre-loaded rest (F2d = 30 N): phi1 = %.6f rad, phi2 = %.6f rad, F1 = %.4f N, "
              "F2 = %.4f N, holding currents i1 = %.4f A, i2 = %.4f A\n",
              rest.state[idx::phi1], rest.state[idx::phi2], rest.F1, rest.F2, rest.holding.i1,
              rest.holding.i2);
  std::printf("%-28s %14s %12s\n", "variant", "f_damped [Hz]", "zeta [-]");
  std::printf("%-28s %14.4f %12.4e\n", "beam alone (paper Fig. 5)", fb, zb);
  std::printf("%-28s %14.4f %12.4e\n", "pre-stressed cables, locked", fl, zl);
  std::printf("beam alone: CVODE against the exact solution, max |error| = %.3e m over 3 s\n", max_err);
  std::printf("wrote %s\n", csv.c_str());

  const std::string png = opt.out + "/free_vibration.png";
  const std::string script =
      "set terminal pngcairo size 1000,700 font ',10'\n"
      "set output '" + png + "'\n"
      "set datafile separator ','\n"
      "set key autotitle columnhead\n"
      "set multiplot layout 2,1 title 'Free vibration from x_n = 1 mm, cart fixed'\n"
      "set ylabel 'x_n [mm]'\nset grid\n"
      "plot '" + csv + "' using 1:($2*1e3) with lines lw 1.5 title 'beam alone (CVODE)', "
      "'' using 1:($3*1e3) with lines dt 2 lw 1.5 title 'beam alone (exact)'\n"
      "set xlabel 't [s]'\nset xrange [0:0.1]\n"
      "plot '" + csv + "' using 1:($4*1e3) with lines lw 1.5 title 'pre-stressed cables, drives locked'\n"
      "unset multiplot\n";
  if (examples::plot(opt.out + "/free_vibration.gp", script)) std::printf("wrote %s\n", png.c_str());
  return 0;
}
