// The cable and drive identification (paper 2.1.2-3) under model mismatch
// (docs/identification.md, "Under model mismatch"): records from a stand that the
// identifier's model does not describe, over 20 seeds, and per parameter the bias of the
// estimates and the share of seeds whose 95 % interval holds the true value, without and
// with the regression's Coulomb friction unknowns.
#include <cablestiff/identification/drives.hpp>
#include <cablestiff/identification/experiments.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

using namespace cablestiff;

namespace {

#if defined(__GLIBC__)
// Each seed's regressions build and free matrices of several MB (90,000 rows). glibc
// gives such blocks back to the system at every free and faults their pages in again at
// the next allocation; keeping them (thresholds of 256 MB and 1 GB, a 128 MB top pad)
// runs the study in 40 % of the time, with the same figures (docs/performance.md).
const bool kept_heap = mallopt(M_MMAP_THRESHOLD, 256 << 20) && mallopt(M_TRIM_THRESHOLD, 1 << 30) &&
                       mallopt(M_TOP_PAD, 128 << 20);
#endif

// The stand as the study models it: the realistic sensors of test_identification.cpp
// (10 um laser noise, 17-bit encoders, unknown zeros), and what the identifier does not
// assume: Coulomb friction of 8 and 6 mN m on the drives (5 % and 3 % of their torque at
// 0.5 A), current sensors with 10 mA noise and offsets of +5 and -4 mA, and the cart
// moving 1 mm at 0.7 Hz.
SweepMismatch standMismatch(unsigned seed) {
  SweepMismatch m;
  m.coulomb1 = 0.008, m.coulomb2 = 0.006, m.coulomb_velocity = 0.01;
  m.current_noise = 0.01, m.current_offset1 = 0.005, m.current_offset2 = -0.004;
  m.cart_amplitude = 1e-3, m.cart_frequency = 0.7;
  m.seed = seed;
  return m;
}

struct Tally {
  double sum = 0, sum2 = 0;  // of the relative error
  int covered = 0, seeds = 0;
  void add(const Estimate& e, double truth) {
    const double r = e.value / truth - 1;
    sum += r, sum2 += r * r, ++seeds;
    covered += e.ci_low <= truth && truth <= e.ci_high;
  }
  double bias() const { return sum / seeds; }
  double spread() const { return std::sqrt((sum2 - sum * sum / seeds) / (seeds - 1)); }
};

using Study = std::map<std::string, Tally>;

// (name, true value): the paper's printed values (section 2.1), which Parameters carries,
// and the study's friction.
const std::vector<std::pair<std::string, double>>& truth() {
  static const std::vector<std::pair<std::string, double>> t = {
      {"kL", 16432}, {"bL", 131},   {"I1", 7.98e-4}, {"bM1", 0.035},  {"kt1", 0.15},   {"I2", 8.74e-4},
      {"bM2", 0.005}, {"kt2", 0.20}, {"tauC1", 0.008}, {"tauC2", 0.006}};
  return t;
}

RegressionOptions withCoulomb() {
  RegressionOptions o;
  o.coulomb = true;
  return o;
}

// One Study per identification option, all on the same 20 pairs of records; the stand's
// beam has beam_modes cantilever modes (0: the identifier's own lumped beam).
std::vector<Study> runStudy(int beam_modes, const std::vector<RegressionOptions>& identifications) {
  const Parameters<double> P;
  std::vector<Study> studies(identifications.size());
  for (unsigned seed = 1; seed <= 20; ++seed) {
    SensorModel s;
    s.position_noise = 10e-6, s.encoder_counts = 131072, s.encoder_zero1 = 0.7, s.encoder_zero2 = -1.3;
    CurrentSweep c;
    SweepMismatch m = standMismatch(100 + 2 * seed);
    m.beam_modes = beam_modes;
    s.seed = 2 * seed, c.drive = 1;
    const DriveSweepRecord one = currentSweep(P, c, s, 1e-3, m);
    s.seed = 2 * seed + 1, c.drive = 2, m.seed = 101 + 2 * seed;
    const DriveSweepRecord two = currentSweep(P, c, s, 1e-3, m);
    for (std::size_t k = 0; k < identifications.size(); ++k) {
      const CableDriveIdentification a = identifyCableAndDrives(P, one, two, identifications[k]);
      for (const auto& [name, value] : truth())
        if (identifications[k].coulomb || name.rfind("tauC", 0) != 0) studies[k][name].add(a.regression[name], value);
    }
  }
  return studies;
}

void print(const char* label, const Study& s) {
  std::printf("%s: parameter, bias [%%], spread over seeds [%%], 95 %% intervals holding the truth\n", label);
  for (const auto& [name, value] : truth()) {
    const auto it = s.find(name);
    if (it == s.end()) continue;
    const Tally& t = it->second;
    std::printf("  %-6s %+9.4f %9.4f   %2d of %d\n", name.c_str(), 100 * t.bias(), 100 * t.spread(),
                t.covered, t.seeds);
  }
}

struct Figure {
  const char* name;
  double bias_percent;
  int covered;
};

// Each bias within 2 % of its spread over the seeds, each count within one seed.
void check(const Study& study, const Figure& f, const char* label) {
  const Tally& t = study.at(f.name);
  EXPECT_NEAR(100 * t.bias(), f.bias_percent, 0.02 * 100 * t.spread()) << label << " " << f.name;
  EXPECT_NEAR(t.covered, f.covered, 1) << label << " " << f.name;
}

}  // namespace

// The figures are deterministic (seeded records, one standard library's normal
// distribution): each bias is held within 2 % of its spread over the seeds of the value
// measured (2026-12-19), far below what a changed model or identifier moves it, and each
// count of intervals holding the truth within one seed of it.
TEST(IdentificationUnderMismatch, BiasAndCoverageOverTwentySeeds) {
  const std::vector<Study> studies = runStudy(0, {RegressionOptions{}, withCoulomb()});
  const Study &plain = studies[0], &coulomb = studies[1];
  print("without Coulomb unknowns", plain);
  print("with Coulomb unknowns", coulomb);
  // Without the Coulomb unknowns the friction goes into the viscous damping (bM2 +77 %,
  // bM1 +17 %) and drags the rest by 1-4 %; the intervals hold almost none of the truths.
  const Figure without[] = {{"kL", -1.6572, 0},  {"bL", -3.7218, 0}, {"I1", -0.8207, 13}, {"bM1", 17.1551, 0},
                            {"kt1", -2.2038, 0}, {"I2", -1.0140, 0}, {"bM2", 76.5519, 0}, {"kt2", -2.1963, 0}};
  // With them every bias is below 0.7 %, within about 1.5 spreads; the intervals hold
  // 10-19 of 20 truths (95 %: 19), fewer for the inertias, whose bias under the cart's
  // motion and the current noise is larger than the bootstrap's width.
  const Figure with[] = {{"kL", -0.0102, 18},  {"bL", -0.0986, 18}, {"I1", 0.1594, 10},   {"bM1", -0.1056, 15},
                         {"kt1", -0.0165, 18}, {"I2", 0.0605, 14},  {"bM2", -0.6824, 15}, {"kt2", -0.0283, 18},
                         {"tauC1", 0.1205, 19}, {"tauC2", 0.5393, 17}};
  for (const Figure& f : without) check(plain, f, "without Coulomb unknowns");
  for (const Figure& f : with) check(coulomb, f, "with Coulomb unknowns");
}

// The same mismatch and seeds, but the stand's beam is the uniform cantilever's first two
// modes (10.8 and 67.8 Hz) where the identifier's tip equation (eq. 9) has the lumped beam
// k = 3 E J / L^3. Against the lumped beam's figures above, every unknown moves by -0.539
// to -0.552 %: one scale. The two modes' static tip compliance, 1/k_1 + 1/k_2 = 0.9954 / k,
// makes the beam 0.46 % stiffer than k, and k is the regression's only force scale
// (docs/identification.md). Most intervals then hold none of the truths.
TEST(IdentificationUnderMismatch, TwoModeBeamOverTwentySeeds) {
  const Study study = runStudy(2, {withCoulomb()})[0];
  print("two-mode beam, with Coulomb unknowns", study);
  const Figure two_modes[] = {{"kL", -0.5550, 0},   {"bL", -0.6416, 0},    {"I1", -0.3796, 0},
                              {"bM1", -0.6506, 0},  {"kt1", -0.5633, 0},   {"I2", -0.4858, 0},
                              {"bM2", -1.2341, 7},  {"kt2", -0.5751, 0},   {"tauC1", -0.4221, 14},
                              {"tauC2", -0.0106, 20}};
  for (const Figure& f : two_modes) check(study, f, "two-mode beam");
}
