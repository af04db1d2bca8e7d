// Algebraic work on the closed loop with Eigen alone: the loop's equilibrium and exact
// Jacobian, its compliance at the TCP, a loop's margins and the sampled loop's one-sample
// map with its fixed point and spectral radius. tests/check_without_sundials.cmake
// compiles this file with the include paths of cablestiff and Eigen only, links no
// library, checks that no SUNDIALS header was reached and runs it.
#include <cablestiff/analysis/compliance.hpp>
#include <cablestiff/analysis/linear.hpp>
#include <cablestiff/analysis/loop_linearization.hpp>
#include <cablestiff/analysis/sampled_loop.hpp>

#include <cmath>
#include <cstdio>

using namespace cablestiff;

int main() {
  const Parameters<double> plant{};
  LoopSettings o;  // torque mode, the cascade of docs/control.md with its observer
  const Eigen::VectorXd x = loopEquilibrium(plant, o);
  const Eigen::MatrixXd A = linearizeLoop(plant, o, x);

  // The exact Jacobian against central differences of the loop's right-hand side. With a
  // step h of 1e-6 relative to the state the truncation error is ~ h^2 and the rounding
  // ~ eps / h = 2e-10 of the rates; 2e-9 of a column is achieved, 1e-8 allowed.
  double worst = 0;
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    const Eigen::VectorXd fd = (loopRate(plant, o, xp) - loopRate(plant, o, xm)) / (2 * h);
    worst = std::max(worst, (fd - A.col(j)).lpNorm<Eigen::Infinity>() / std::max(1.0, A.col(j).lpNorm<Eigen::Infinity>()));
  }

  const LinearModel beam = complianceModel(Variant::beam_alone, plant);
  const double beam_static = beam.dcGain() * plant.k;  // 1 / k exactly: (x_n / f) k = 1
  const StiffnessFigures loop = stiffnessFigures(complianceModel(Variant::torque_mode, plant, o));
  const Margins m = margins(loopTransfer(plant, o, x, Actuator::current1));
  // The sampled loop at its rest with the controller's cable stiffness 10% high (so that
  // its rest is 2e-2 from the continuous loop's): the map's fixed point maps to itself to
  // the map's rounding (1e-13 of the state); the spectral radius there is the one the
  // SUNDIALS-based test finds (test_scenarios, SampledLoopMap: 0.996852250187 with CVODE
  // at rtol 1e-13 as the flow), to the 1e-9 the two agree to there.
  LoopSettings stiff = o;
  stiff.controller_model = plant;
  stiff.controller_model->kL *= 1.1;
  const Eigen::VectorXd z = sampledLoopRest(plant, stiff).state;
  const double moved = (z - loopEquilibrium(plant, stiff)).lpNorm<Eigen::Infinity>();
  const double fixed = (sampledLoopMap(plant, stiff, z) - z).lpNorm<Eigen::Infinity>();
  const double rho = sampledLoopMapJacobian(plant, stiff, z).eigenvalues().cwiseAbs().maxCoeff();
  const double rho_sundials = 0.996852250187;
  std::printf("sampled loop, kL +10%%: fixed point %.3g from the continuous rest, |map(z*) - z*| %.3g, "
              "spectral radius %.12f (SUNDIALS-based %.12f)\n", moved, fixed, rho, rho_sundials);

  std::printf("Jacobian vs central differences: %.3g (relative to the column)\n", worst);
  std::printf("beam alone: static compliance x k = %.17g\n", beam_static);
  std::printf("torque loop: min dynamic stiffness %.6g N/m at %.4g Hz\n", loop.min_dynamic_stiffness,
              loop.min_at_hz);
  std::printf("loop 3 (i1): gain margin %.4g dB, phase margin %.4g deg\n", m.gainMarginDb(),
              m.phase_margin_deg);
  const bool ok = worst < 1e-8 && std::abs(beam_static - 1) < 1e-14 &&
                  std::isfinite(loop.min_dynamic_stiffness) && std::isfinite(m.phase_margin_deg) &&
                  moved > 1e-3 && fixed < 1e-12 && std::abs(rho - rho_sundials) < 1e-9;
  return ok ? 0 : 1;
}
