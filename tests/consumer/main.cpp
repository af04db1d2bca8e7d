// Releases the beam from 1 mm with the cart fixed and prints x_n after one damped period.
#include <cablestiff/cablestiff.hpp>
#include <cablestiff/sim/integrator.hpp>

#include <cmath>
#include <cstdio>

int main() {
  const cablestiff::BeamAloneSystem<> beam{};
  const double period = 1.0 / 10.8108;  // damped period [s] (paper Fig. 5)
  const auto out = cablestiff::integrate(beam, 0.0, Eigen::Vector2d(1e-3, 0.0), {period});
  std::printf("cablestiff %s: x_n(T_d) = %.6e m\n", CABLESTIFF_VERSION_STRING, out.x[0][0]);
  // One period of log decrement: exp(-2 pi zeta / sqrt(1 - zeta^2)) of 1 mm.
  return std::abs(out.x[0][0] - 1e-3 * std::exp(-2.0 * M_PI * 4.635e-3)) < 1e-7 ? 0 : 1;
}
