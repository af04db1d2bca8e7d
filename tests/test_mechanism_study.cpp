// The design study over mechanisms (include/cablestiff/analysis/mechanism_study.hpp): the
// paper's stand as a design against the stand's own sampled loop, the same table on any
// number of threads, a failing design reported.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "cablestiff/analysis/mechanism_study.hpp"
#include "cablestiff/analysis/sampled_loop.hpp"
#include "cablestiff/mechanism/presets.hpp"
#include "cablestiff/sim/closed_loop.hpp"

namespace cs = cablestiff;

namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The stand as a design against the stand's own implementation (plant.hpp,
// control/controller.hpp): the spectral radius of its sampled loop's map
// (analysis/sampled_loop.hpp), and the peak error of its sampled loop along the C3 moves
// (sim/closed_loop.hpp, the plant by the default integrator, not RK4).
TEST(MechanismStudy, TheStandAsADesign) {
  const cs::MechanismDesign stand{cs::paperStand(), cs::paperStand(), {}};
  const cs::MechanismDesignResult r = cs::evaluateMechanismDesign(stand, {});
  const cs::MoveSequence stand_moves = cs::MechanismStudySettings{}.moves;
  ASSERT_TRUE(r.ok) << r.error;
  const double own = cs::sampledLoopRest(cs::Parameters<double>{}, cs::LoopSettings{}).spectral_radius;
  std::printf("the stand as a design: spectral radius %.12f (the stand's own %.12f), peak error %.4e m, forces "
              "%.4f..%.4f N, least stiffness %.6g N/m\n",
              r.spectral_radius, own, r.tracking.peak_error, r.tracking.force_min, r.tracking.force_max,
              r.least_stiffness);
  EXPECT_NEAR(r.spectral_radius, own, 2e-8);  // two central-difference Jacobians, ~5e-9 each
  cs::ClosedLoopOptions o;
  const double stand_peak = cs::simulate(cs::Parameters<double>{}, stand_moves, o).peakError();
  std::printf("  the stand's own sampled loop: peak error %.6e m (difference %.2e m)\n", stand_peak, r.tracking.peak_error - stand_peak);
  EXPECT_NEAR(r.tracking.peak_error, stand_peak, 2e-11);  // the two integrators: 5.6e-12 m measured
  // The stand's least stiffness is its only one: 54 328.3 N/m (docs/mechanisms.md, Statics).
  EXPECT_NEAR(r.least_stiffness, 54328.3, 0.05);
}

// Monte Carlo quills: the same results bit for bit on one and on two threads; the spread
// of the cables' stiffness moves the figures.
TEST(MechanismStudy, TheSameTableOnAnyNumberOfThreads) {
  cs::MechanismControllerSettings improved;
  improved.cascade.method = cs::TensionMethod::improved;
  const cs::MechanismDesign nominal{cs::quill4(), cs::quill4(), improved};
  const std::vector<cs::MechanismDesign> designs = cs::monteCarloMechanisms(
      nominal, {{"cable1.kL", 0.1}, {"cable2.kL", 0.1}, {"cable3.kL", 0.1}, {"cable4.kL", 0.1}, {"drive1.inertia", 0.1}},
      3, 11);
  cs::MechanismStudySettings one, two;
  one.threads = 1, two.threads = 2;
  one.steps = two.steps = 32;
  const std::vector<cs::MechanismDesignResult> a = cs::runMechanismStudy(designs, one), b = cs::runMechanismStudy(designs, two);
  for (std::size_t i = 0; i < designs.size(); ++i) {
    ASSERT_TRUE(a[i].ok) << a[i].error;
    std::printf("quill %zu: kL1 %.1f N, spectral radius %.9f, peak error %.4e m, least stiffness %.6g N/m\n", i,
                designs[i].plant.cables[0].kL, a[i].spectral_radius, a[i].tracking.peak_error, a[i].least_stiffness);
    EXPECT_TRUE(sameBits(a[i].spectral_radius, b[i].spectral_radius)) << i;
    EXPECT_TRUE(sameBits(a[i].tracking.peak_error, b[i].tracking.peak_error)) << i;
    EXPECT_TRUE(sameBits(a[i].least_stiffness, b[i].least_stiffness)) << i;
    EXPECT_LT(a[i].spectral_radius, 1.0);
  }
  EXPECT_NE(a[0].least_stiffness, a[1].least_stiffness);
  const cs::Series t = cs::mechanismStudyTable(designs, a, {"cable1.kL"});
  EXPECT_EQ(t["cable1.kL"][2], designs[2].plant.cables[0].kL);
  EXPECT_EQ(t["spectral radius"][1], a[1].spectral_radius);
}

// A design that cannot be evaluated is reported, not thrown, and its figures are NaN in
// the table.
TEST(MechanismStudy, AFailingDesignIsReported) {
  cs::MechanismDesign bad{cs::paperStand(), cs::paperStand(), {}};
  bad.plant.cables[0].kL = -1;
  const std::vector<cs::MechanismDesignResult> r = cs::runMechanismStudy({bad}, {});
  EXPECT_FALSE(r[0].ok);
  EXPECT_NE(r[0].error.find("cable 1 stiffness kL [N] must be > 0, got -1"), std::string::npos) << r[0].error;
  const cs::Series t = cs::mechanismStudyTable({bad}, r);
  EXPECT_EQ(t["ok"][0], 0.0);
  EXPECT_TRUE(std::isnan(t["peak error"][0]));
  cs::MechanismStudySettings s;
  s.threads = -1;
  EXPECT_THROW(cs::runMechanismStudy({bad}, s), std::invalid_argument);
}

}  // namespace
