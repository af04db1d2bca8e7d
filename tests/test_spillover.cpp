// Spillover: the stand's sampled cascade, built on its lumped beam, on the M-mode
// cantilever (analysis/spillover.hpp). On the stand itself the map is the stand's own
// one-sample map (analysis/sampled_loop.hpp), an independent implementation of the plant.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cablestiff/analysis/spillover.hpp"
#include "cablestiff/mechanism/loop_linearization.hpp"
#include "cablestiff/mechanism/presets.hpp"

namespace cs = cablestiff;

namespace {

TEST(Spillover, OnTheStandItIsTheStandsSampledLoop) {
  const cs::Parameters<double> P;
  const cs::SampledLoopRest stand = cs::sampledLoopRest(P, cs::LoopSettings{});
  const cs::SampledLoopRest generic = cs::sampledCascadeRestOnMechanism<6>(cs::paperStand(P), P);
  std::printf("stand's sampled loop: spectral radius %.12f, on the generic plant %.12f\n", stand.spectral_radius,
              generic.spectral_radius);
  // Both Jacobians by central differences, each within ~5e-9 of a column.
  EXPECT_NEAR(generic.spectral_radius, stand.spectral_radius, 2e-8);
  // The same rest: the drives, the TCP (the stand's x_n is the generic deflection with the
  // cart at 0), the filters and the estimate.
  for (int k = 0; k < 15; ++k) EXPECT_NEAR(generic.state[k], stand.state[k], 1e-12 * (1 + std::abs(stand.state[k]))) << k;
}

// Stable on the two- and three-mode beam, as the continuous loop is: the slowest pole,
// the integral's, is sampled at exp(s Ts) (the continuous loop from the generic cascade
// of mechanism/cascade.hpp, a second implementation of the same laws).
TEST(Spillover, TheStandsCascadeOnTheModalBeam) {
  const cs::Parameters<double> P;
  const cs::SampledLoopRest two = cs::sampledCascadeRestOnMechanism<8>(cs::paperStandModal(2), P);
  const cs::SampledLoopRest three = cs::sampledCascadeRestOnMechanism<10>(cs::paperStandModal(3), P);
  const cs::MechanismCascade cascade(cs::paperStand(P));
  const double s2 = cs::largestRealPart(cs::linearizeMechanismLoop<8, 3>(cs::paperStandModal(2), cascade));
  const double s3 = cs::largestRealPart(cs::linearizeMechanismLoop<10, 3>(cs::paperStandModal(3), cascade));
  std::printf("spillover, sampled: spectral radius M=2 %.9f (continuous exp(s Ts) %.9f), M=3 %.9f (%.9f)\n",
              two.spectral_radius, std::exp(s2 * 1e-3), three.spectral_radius, std::exp(s3 * 1e-3));
  // The sampled loop's pole moves from exp(s Ts) by O(Ts^2 |s|^2): 8e-7 measured.
  EXPECT_NEAR(two.spectral_radius, std::exp(s2 * 1e-3), 3e-6);
  EXPECT_NEAR(three.spectral_radius, std::exp(s3 * 1e-3), 3e-6);
  EXPECT_LT(two.spectral_radius, 1.0);
  EXPECT_LT(three.spectral_radius, 1.0);
}

}  // namespace
