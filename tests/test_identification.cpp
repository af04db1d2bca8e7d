// Identification (paper section 2.1): the signal tools against known signals, the beam
// identification on the library's own records of the paper's beam.
#include <cablestiff/identification/beam.hpp>
#include <cablestiff/identification/drives.hpp>
#include <cablestiff/identification/experiments.hpp>
#include <cablestiff/identification/static_stiffness.hpp>
#include <cablestiff/mechanism/cantilever.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/error_message.hpp"

using namespace cablestiff;

namespace {
const double kPi = 3.14159265358979323846;

std::vector<double> sampled(double f, double dt, int n, double phase = 0.3) {
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back(std::sin(2 * kPi * f * i * dt + phase));
  return x;
}
}  // namespace

TEST(Signal, ButterworthHasItsCutOffAndZeroPhaseForwardBackward) {
  const ButterworthLowPass lp(4, 40.0, 1000.0);
  EXPECT_NEAR(lp.gain(40.0), 1 / std::sqrt(2.0), 1e-12);  // -3 dB at the designed cut-off
  EXPECT_NEAR(lp.gain(0.0), 1.0, 1e-12);
  // Butterworth: |H|^2 = 1 / (1 + (tan(pi f/fs) / tan(pi fc/fs))^(2 n)) after the bilinear map.
  for (double f : {10.0, 25.0, 80.0, 200.0}) {
    const double r = std::tan(kPi * f / 1000) / std::tan(kPi * 40.0 / 1000);
    EXPECT_NEAR(lp.gain(f), 1 / std::sqrt(1 + std::pow(r, 8)), 1e-12) << f;
  }
  // A 15 Hz sine through filtfilt: scaled by |H|^2 and not delayed at all, edges included.
  const std::vector<double> x = sampled(15.0, 1e-3, 3000);
  const std::vector<double> y = filtfilt(lp, x);
  const double g2 = lp.gain(15.0) * lp.gain(15.0);
  double worst_inside = 0, worst_edge = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double e = std::abs(y[i] - g2 * x[i]);
    double& worst = i < 200 || i + 200 >= x.size() ? worst_edge : worst_inside;
    worst = std::max(worst, e);
  }
  // Without the reflection (steady-state start only) the edges are worse.
  const std::vector<double> y0 = filtfilt(lp, x, 0);
  double worst_unpadded = 0;
  for (std::size_t i = 0; i < x.size(); ++i) worst_unpadded = std::max(worst_unpadded, std::abs(y0[i] - g2 * x[i]));
  std::printf("filtfilt of a 15 Hz sine: worst error inside %.2e, within 0.2 s of the ends %.2e (unpadded %.2e)\n",
              worst_inside, worst_edge, worst_unpadded);
  EXPECT_LT(worst_inside, 1e-6);
  EXPECT_LT(worst_edge, 0.02);
  EXPECT_LT(worst_edge, 0.5 * worst_unpadded);
  // At the cut-off the forward-backward gain is |H|^2 = 1/2.
  const std::vector<double> yc = filtfilt(lp, sampled(40.0, 1e-3, 4000));
  double peak = 0;
  for (std::size_t i = 1000; i < 3000; ++i) peak = std::max(peak, std::abs(yc[i]));
  EXPECT_NEAR(peak, 0.5, 2e-3);
  EXPECT_THROW(ButterworthLowPass(3, 40, 1000), std::invalid_argument);
  EXPECT_THROW(ButterworthLowPass(4, 600, 1000), std::invalid_argument);
}

TEST(Signal, FiltfiltPaddingsAgainstSciPy) {
  // SciPy 1.10 (Debian python3-scipy), signal.sosfiltfilt(signal.butter(4, 40, fs=1000,
  // output='sos'), x) with its default padding 3 (2 x 2 sections + 1) = 15 samples, and with
  // padlen=75, this filter's default (three periods of the 40 Hz cut-off), on
  // x_i = sin(2 pi 15 i / 1000) + 0.3 cos(2 pi 70 i / 1000) + 0.01 i, i = 0..199.
  const double pi = 3.14159265358979323846;
  std::vector<double> x(200);
  for (int i = 0; i < 200; ++i)
    x[i] = std::sin(2 * pi * 15 * i / 1000) + 0.3 * std::cos(2 * pi * 70 * i / 1000) + 0.01 * i;
  const ButterworthLowPass lp(4, 40, 1000);
  EXPECT_EQ(filtfiltPadding(lp), 75);
  const int at[] = {0, 1, 2, 5, 10, 20, 50, 100, 150, 190, 195, 197, 198, 199};
  const double scipy15[] = {0.31228874149271979, 0.35448029820853705, 0.39772487627357561, 0.54350153995091111,
                            0.84504985170864821, 1.1551305933678149,  -0.50132727035681313, 1.0030792315592729,
                            2.4967320610413903,  1.0788972613906578,  1.6406924980808657,  1.9134709648298678,
                            2.0494381635803922,  2.1808467180644127};
  const double scipy75[] = {0.30007417430910771, 0.34545442476239596, 0.39186399162665547, 0.5453526860079575,
                            0.85052053564356334, 1.1538676528065928,  -0.50144868181073388, 1.0030872042493326,
                            2.4975140205594437,  1.0461612977802988,  1.5740584325632556,  1.8602707992362058,
                            2.0125744731084505,  2.1676211219308223};
  const std::vector<double> y15 = filtfilt(lp, x, 3 * (lp.order() + 1)), y75 = filtfilt(lp, x);
  // The same filter up to the sections' rounding (SciPy puts the gain in the first
  // section, this filter normalises each): within 1e-13 of values of order 1.
  double worst = 0;
  for (std::size_t j = 0; j < std::size(at); ++j) {
    EXPECT_NEAR(y15[at[j]], scipy15[j], 1e-13) << at[j];
    EXPECT_NEAR(y75[at[j]], scipy75[j], 1e-13) << at[j];
    worst = std::max({worst, std::abs(y15[at[j]] - scipy15[j]), std::abs(y75[at[j]] - scipy75[j])});
  }
  std::printf("filtfilt against SciPy's sosfiltfilt: largest difference %.2g\n", worst);
  // The paddings part by up to 0.067 at the ends (x_199 = 2.2), by 1e-5 inside.
  EXPECT_NEAR(y15[195] - y75[195], 0.066634065517610, 1e-12);
  EXPECT_LT(std::abs(y15[100] - y75[100]), 1e-5);
}

TEST(Signal, DerivativeErrorWithinItsBound) {
  // sin(w t): fourth-order stencils, error <= dt^4 w^5 / 30 inside, <= dt^4 w^5 / 5 at the ends.
  const double f = 10.0, w = 2 * kPi * f, dt = 1e-3;
  const std::vector<double> x = sampled(f, dt, 1000, 0.0);
  const std::vector<double> d = derivative(x, dt);
  const double bound = std::pow(dt, 4) * std::pow(w, 5) / 30;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double exact = w * std::cos(w * i * dt);
    EXPECT_NEAR(d[i], exact, (i < 2 || i + 2 >= x.size() ? 6 : 1) * bound) << i;
  }
  const std::vector<double> dd = derivative(d, dt);
  for (std::size_t i = 4; i + 4 < x.size(); ++i) EXPECT_NEAR(dd[i], -w * w * x[i], 2 * w * bound) << i;
  EXPECT_THROW(derivative({1, 2, 3}, dt), std::invalid_argument);
}

TEST(BeamIdentification, PaperBeamToThePrintedDigits) {
  const Parameters<double> P;
  const FreeVibrationRecord rec = beamRelease(P);
  for (bool accel : {false, true}) {
    const BeamIdentification id = identifyBeam(accel ? rec.a_n : rec.x_n, 1e-3);
    std::printf("%s: f_d %.6f Hz, zeta %.6e (spread %.2e over %d periods), f %.6f Hz, k %.3f, m %.6f, b %.6f\n",
                accel ? "acceleration" : "displacement", id.f_damped, id.zeta, id.zeta_spread, id.periods,
                id.f_undamped, id.beam.k, id.beam.m, id.beam.b);
    EXPECT_NEAR(id.f_damped, 10.8108, 5e-5);
    EXPECT_NEAR(id.zeta, 4.635e-3, 5e-7);
    EXPECT_NEAR(id.f_undamped, 10.8109, 5e-5);
    EXPECT_NEAR(id.beam.k, 4604.75, 5e-3);
    EXPECT_NEAR(id.beam.m, 0.998, 5e-4);
    EXPECT_NEAR(id.beam.b, 0.63, 5e-3);
    EXPECT_GT(id.periods, 50);
  }
}

TEST(BeamIdentification, NoiseOfOnePercentOfTheAmplitude) {
  const Parameters<double> P;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const FreeVibrationRecord rec = beamRelease(P, 1e-3, 10.0, 1e-3, 1e-5, seed);
    const BeamIdentification id = identifyBeam(rec.x_n, 1e-3);
    EXPECT_NEAR(id.f_damped, 10.8108, 1e-3) << seed;
    EXPECT_NEAR(id.zeta, 4.635e-3, 0.02 * 4.635e-3) << seed;
    std::printf("seed %u: f_d %.5f Hz, zeta %.5e (%+.2f %%)\n", seed, id.f_damped, id.zeta,
                100 * (id.zeta / 4.635e-3 - 1));
  }
}

TEST(BeamIdentification, BadRecordsGiveClearErrors) {
  EXPECT_THROW(identifyBeam(std::vector<double>(100, 0.0), 1e-3), std::invalid_argument);
  std::vector<double> x = sampled(10, 1e-3, 2000);
  x[700] = std::nan("");
  try {
    identifyBeam(x, 1e-3);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 700"), std::string::npos) << e.what();
  }
  EXPECT_THROW(identifyBeam(sampled(10, 1e-3, 2000), 0.0), std::invalid_argument);
}

namespace {

// A valid free decay of the paper's beam: 400 rows at 5 ms, 10.8 Hz.
std::vector<double> freeDecay() {
  std::vector<double> x(400);
  const double w = 2 * kPi * 10.8, z = 4.635e-3;
  for (int i = 0; i < 400; ++i)
    x[i] = 1e-3 * std::exp(-z * w * i * 5e-3) * std::cos(w * std::sqrt(1 - z * z) * i * 5e-3);
  return x;
}
}  // namespace

// A spike must not overflow the filter (a wrong frequency, NaN damping): the
// identification works on the record scaled by a power of two, so a spike of any size
// is an error that names it (docs/verification.md).
TEST(BeamIdentification, ASpikeIsNamedNotReturnedAsNaN) {
  const BeamIdentification clean = identifyBeam(freeDecay(), 5e-3);
  EXPECT_NEAR(clean.f_damped, 10.8, 1e-3);
  for (double spike : {1e100, 1e200, 1e300}) {
    std::vector<double> x = freeDecay();
    x[50] = spike;
    const std::string m = messageOf([&] { identifyBeam(x, 5e-3); });
    std::ostringstream named;
    named << "the largest sample is " << spike << " at row 50";
    EXPECT_NE(m.find(named.str()), std::string::npos) << m;
  }
  // The record in another unit (scaled by 2^10: every step scales exactly): the same figures.
  std::vector<double> other_unit = freeDecay();
  for (double& v : other_unit) v *= 1024;
  const BeamIdentification scaled = identifyBeam(other_unit, 5e-3);
  EXPECT_EQ(scaled.f_damped, clean.f_damped);
  EXPECT_EQ(scaled.zeta, clean.zeta);
}

// A step far from any stand (a fuzz_beam_identification finding, docs/verification.md)
// gives a mass k / (2 pi f)^2 beyond the range of double: named, not returned; the
// crossing times are kept in samples, so no step overflows them into an index.
TEST(BeamIdentification, AStepFarFromAnyStandIsNamedNotReturnedAsInfinity) {
  for (const char* step : {"3.9e+202", "9e+305"}) {
    const std::string m = messageOf([&] { identifyBeam(freeDecay(), std::stod(step)); });
    EXPECT_NE(m.find("at a step of " + std::string(step) +
                     " s) gives a beam model out of range: m = inf kg"),
              std::string::npos)
        << m;
  }
}

namespace {
DriveSweepRecord sweepRecord(double dt, std::size_t rows = 100) {
  DriveSweepRecord r;
  for (std::size_t i = 0; i < rows; ++i) r.t.push_back(i == 0 ? 0.0 : static_cast<double>(i) * dt);
  for (auto* c : {&r.x, &r.x_n, &r.phi1, &r.phi2, &r.i1, &r.i2}) c->assign(rows, 0.0);
  return r;
}
}  // namespace

// The record's time is checked before it becomes a row index, so that a tiny step cannot
// overflow lround(trim / dt); a decreasing time column is named as such, not as
// non-uniform sampling (docs/verification.md).
TEST(CableDriveIdentification, RecordTimeIsCheckedBeforeItIndexesRows) {
  const RegressionOptions o;
  const std::string tiny = messageOf([&] { processRecord(sweepRecord(1e-20), o); });
  EXPECT_NE(tiny.find("too short for the trim of 0.5 s at each end: 100 rows at a step of 1e-20 s"),
            std::string::npos)
      << tiny;
  const std::string back = messageOf([&] { processRecord(sweepRecord(-1e-3), o); });
  EXPECT_NE(back.find("time must increase: it runs from 0 s to -0.099 s"), std::string::npos)
      << back;
  DriveSweepRecord gap = sweepRecord(1e-3, 2000);
  gap.t[700] += 0.5e-3;
  const std::string uneven = messageOf([&] { processRecord(gap, o); });
  EXPECT_NE(uneven.find("not uniform at row 700 (t = 0.7005 s after 0.699 s"), std::string::npos)
      << uneven;
  RegressionOptions bad_trim;
  bad_trim.trim = -1;
  EXPECT_NE(messageOf([&] {
              processRecord(sweepRecord(1e-3, 2000), bad_trim);
            }).find("trim must be >= 0 s"),
            std::string::npos);
}

// Samples near the range of double (a fuzz_drive_identification finding,
// docs/verification.md): the column norms are overflow-safe, so the estimates and their
// standard errors are finite, or an error names the samples.
TEST(CableDriveIdentification, HugeSamplesGiveFiniteEstimatesOrAnErrorNamingThem) {
  const Parameters<double> P;
  CurrentSweep c;
  c.duration = 1.2, c.f0 = 2, c.f1 = 20;
  DriveSweepRecord one = currentSweep(P, c, {}, 8e-3);
  c.drive = 2;
  DriveSweepRecord two = currentSweep(P, c, {}, 8e-3);
  RegressionOptions o;
  o.trim = 0.1, o.block = 0.1, o.replicates = 20;
  two.i1[100] = 1.75e159;
  const CableDriveIdentification id = identifyCableAndDrives(P, one, two, o);
  for (const Estimate& e : id.regression.unknowns) {
    EXPECT_TRUE(std::isfinite(e.value) && std::isfinite(e.ls_std_error) &&
                std::isfinite(e.ci_low) && std::isfinite(e.ci_high))
        << e.name;
  }
  // solveRegression alone: a non-finite row, columns that do not determine the unknowns,
  // an estimate beyond the range of double, a resample that does not determine them.
  const std::vector<std::string> names = {"a", "b"};
  Eigen::MatrixXd A(40, 2);
  for (int i = 0; i < 40; ++i) A.row(i) << std::cos(i), std::sin(i);
  const Eigen::VectorXd y = Eigen::VectorXd::Constant(40, 1.0);
  Eigen::MatrixXd inf_row = A;
  inf_row(2, 1) = INFINITY;
  EXPECT_NE(messageOf([&] {
              solveRegression(inf_row, y, names, 1, 10, 1);
            }).find("regression row 2 is not finite"),
            std::string::npos);
  Eigen::MatrixXd collinear = A;
  collinear.col(1) = 3 * A.col(0);
  const std::string m = messageOf([&] { solveRegression(collinear, y, names, 1, 10, 1); });
  EXPECT_NE(
      m.find(
          "the records do not determine the unknowns: the scaled regression's condition number is"),
      std::string::npos)
      << m;
  const std::string big =
      messageOf([&] { solveRegression(A * 1e-10, y * 1e300, names, 1, 10, 1); });
  EXPECT_NE(big.find("regression estimate 'a' is out of range: inf"), std::string::npos) << big;
  // Two blocks, each exciting one unknown: a resample of one block twice fixes only one.
  Eigen::MatrixXd halves(4, 2);
  halves << 1, 0, 2, 0, 0, 1, 0, 2;
  const std::string few = messageOf([&] { solveRegression(halves, y.head(4), names, 2, 10, 1); });
  EXPECT_NE(few.find("of 2 blocks of 2 rows does not determine the unknowns: shorten the blocks"),
            std::string::npos)
      << few;
}

namespace {

struct Sweeps {
  DriveSweepRecord one, two;
};

Sweeps sweeps(const SensorModel& s1, const SensorModel& s2) {
  const Parameters<double> P;
  CurrentSweep c;
  c.drive = 1;
  Sweeps s{currentSweep(P, c, s1), {}};
  c.drive = 2;
  s.two = currentSweep(P, c, s2);
  return s;
}

void report(const char* label, const Regression& r) {
  std::printf("%s: %ld rows, condition %.3g, residual rms %.3g of %.3g\n", label, r.rows, r.condition,
              r.residual_rms, r.y_rms);
  for (const Estimate& e : r.unknowns)
    std::printf("  %-16s %14.7g   ls se %10.3g   95%% bootstrap [%.7g, %.7g]   inflation %.3g\n", e.name.c_str(),
                e.value, e.ls_std_error, e.ci_low, e.ci_high, e.inflation);
}

// (name, true value) of the identified cable and drive parameters: the paper's printed
// values (section 2.1), which the records' plant (Parameters' defaults) must carry, so
// that a changed default is caught here and not identified back.
std::vector<std::pair<std::string, double>> truth() {
  return {{"kL", 16432}, {"bL", 131},   {"I1", 7.98e-4}, {"bM1", 0.035}, {"kt1", 0.15},
          {"I2", 8.74e-4}, {"bM2", 0.005}, {"kt2", 0.20}};
}

const Estimate& find(const CableDriveIdentification& id, const std::string& name) { return id.regression[name]; }

}  // namespace

TEST(CableDriveIdentification, NoiseFreeRecordsWithUnknownEncoderZeros) {
  SensorModel s1, s2;
  s1.encoder_zero1 = 0.7, s1.encoder_zero2 = -1.3;  // the log does not start at the model's zero
  s2.encoder_zero1 = 0.7, s2.encoder_zero2 = -1.3;
  const Sweeps s = sweeps(s1, s2);
  const CableDriveIdentification id = identifyCableAndDrives(Parameters<double>{}, s.one, s.two);
  report("cable and drives", id.regression);
  // Achieved: within 7.4e-7 of each value, the regression's model error on records
  // sampled at 1 kHz. Bound 3e-6 relative.
  double worst = 0;
  for (const auto& [name, value] : truth()) {
    EXPECT_NEAR(find(id, name).value, value, 3e-6 * value) << name;
    worst = std::max(worst, std::abs(find(id, name).value / value - 1));
  }
  std::printf("noise-free records: largest relative error %.3g\n", worst);
  EXPECT_NEAR(id.parameters.kL, 16432, 3e-6 * 16432);
}

TEST(CableDriveIdentification, RealisticNoiseWithinOnePercentAndCoveredByTheIntervals) {
  // Laser tracker 10 um white noise on x_n, 17-bit encoders (4.8e-5 rad), unknown zeros.
  // Over seeds 10-17 the errors stay below 0.41 % (here, seeds 3 and 4: below 0.15 %), so
  // the bound is 1 %; the SIMEX-corrected block-bootstrap intervals missed 5 of 64 true
  // values (10 of 64 without the correction), the plain least-squares +-1.96 se intervals
  // 48 of 64.
  SensorModel s1;
  s1.position_noise = 10e-6, s1.encoder_counts = 131072, s1.encoder_zero1 = 0.7, s1.encoder_zero2 = -1.3, s1.seed = 3;
  SensorModel s2 = s1;
  s2.seed = 4;
  const Sweeps s = sweeps(s1, s2);
  const CableDriveIdentification id = identifyCableAndDrives(Parameters<double>{}, s.one, s.two);
  report("cable and drives", id.regression);
  // The noise level is found from the records' content above the sweep.
  EXPECT_NEAR(id.x_n_noise[0], 10e-6, 0.5e-6);
  EXPECT_NEAR(id.x_n_noise[1], 10e-6, 0.5e-6);
  for (const auto& [name, value] : truth()) {
    const Estimate& e = find(id, name);
    EXPECT_NEAR(e.value, value, 0.01 * value) << name;
    EXPECT_LE(e.ci_low, value) << name;
    EXPECT_GE(e.ci_high, value) << name;
  }
}

// Records of drives with Coulomb friction, noise-free, shortened to 10 s sweeps: with the
// Coulomb unknowns in the law that made the records, the regression finds the friction and
// every other value as it does without friction; with a velocity scale far above the
// drives' speeds, where the law is a second viscous term, it says that it cannot separate
// them.
TEST(CableDriveIdentification, CoulombFrictionIsFoundOrSaidToBeInseparable) {
  const Parameters<double> P;
  SweepMismatch m;
  m.coulomb1 = 0.008, m.coulomb2 = 0.006, m.coulomb_velocity = 0.01;
  CurrentSweep c;
  c.duration = 10;
  c.drive = 1;
  const DriveSweepRecord one = currentSweep(P, c, {}, 1e-3, m);
  c.drive = 2;
  const DriveSweepRecord two = currentSweep(P, c, {}, 1e-3, m);
  RegressionOptions o;
  o.coulomb = true;
  o.replicates = 50;
  const CableDriveIdentification id = identifyCableAndDrives(P, one, two, o);
  report("cable, drives and Coulomb friction", id.regression);
  // Achieved: tauC within 3.6e-4 relative, the others within 1.9e-3 (I1; kL 3.7e-6). The
  // friction's law is formed from the velocity below 100 Hz and then low-passed, where the
  // records' friction acts on the true velocity: the two differ near each reversal, which
  // leaves more than the 7.4e-7 of records without friction. Bounds 1e-3 and 5e-3.
  EXPECT_NEAR(id.coulomb[0], 0.008, 1e-3 * 0.008);
  EXPECT_NEAR(id.coulomb[1], 0.006, 1e-3 * 0.006);
  for (const auto& [name, value] : truth()) EXPECT_NEAR(find(id, name).value, value, 5e-3 * value) << name;
  // The drives' speeds in these sweeps: the friction's column is about this far from the
  // viscous one (inflation 1 for orthogonal columns).
  EXPECT_GT(find(id, "tauC1").inflation, 1.0);
  EXPECT_LT(find(id, "tauC1").inflation, detail::maxCoulombInflation);
  RegressionOptions slow = o;
  slow.coulomb_velocity = 100;  // tanh(phi' / 100) = phi' / 100 to 1e-4 at these speeds
  const std::string said = messageOf([&] { identifyCableAndDrives(P, one, two, slow); });
  EXPECT_NE(said.find("the records cannot separate drive 1's Coulomb friction from its other unknowns: variance "
                      "inflation "),
            std::string::npos)
      << said;
  EXPECT_NE(said.find("velocity scale of 100 rad/s"), std::string::npos) << said;
  RegressionOptions zero = o;
  zero.coulomb_velocity = 0;
  EXPECT_NE(messageOf([&] { identifyCableAndDrives(P, one, two, zero); })
                .find("Coulomb friction's velocity scale must be > 0 rad/s and finite, got 0"),
            std::string::npos);
}

TEST(CableDriveIdentification, BadMismatchSettingsAreNamed) {
  const Parameters<double> P;
  const auto said = [&](SweepMismatch m) { return messageOf([&] { currentSweep(P, {}, {}, 1e-3, m); }); };
  SweepMismatch m;
  m.coulomb2 = -0.1;
  EXPECT_NE(said(m).find("sweep mismatch coulomb2 [N m] must be >= 0 and finite, got -0.1"), std::string::npos);
  m = {}, m.coulomb_velocity = 0;
  EXPECT_NE(said(m).find("coulomb_velocity [rad/s] must be > 0 and finite, got 0"), std::string::npos);
  m = {}, m.current_noise = std::nan("");
  EXPECT_NE(said(m).find("current_noise [A] must be >= 0 and finite, got nan"), std::string::npos);
  m = {}, m.cart_frequency = -1;
  EXPECT_NE(said(m).find("cart_frequency [Hz] must be > 0 and finite, got -1"), std::string::npos);
  m = {}, m.current_offset1 = INFINITY;
  EXPECT_NE(said(m).find("current offsets must be finite, got inf A and 0 A"), std::string::npos);
  for (int modes : {4, -1}) {
    m = {}, m.beam_modes = modes;
    EXPECT_NE(said(m).find("beam_modes must be 0 (the lumped beam) or 1 to 3 cantilever modes, got " +
                           std::to_string(modes)),
              std::string::npos);
  }
  m = {}, m.beam_modes = 2, m.beam.length = -1;
  EXPECT_EQ(said(m), "cablestiff: sweep mismatch beam: parameter length (cantilever length [m]) must be > 0, got -1");
}

// The cart's motion that both plants are driven by: its rate and acceleration are the
// position's and the rate's central differences (step 1e-4 s: a truncation of h^2/6 times
// the next derivative, 3.2e-8 of the amplitude at 0.7 Hz; achieved 3.2e-8 and 2.9e-8).
// Bound 4e-8: a wrong sign or factor would be of order 1.
TEST(CableDriveIdentification, SweepCartRateAndAccelerationAreItsPositionsDerivatives) {
  SweepMismatch m;
  m.cart_amplitude = 1e-3, m.cart_frequency = 0.7;
  const double h = 1e-4, w = 2 * kPi * 0.7;
  double rate = 0, acceleration = 0;
  for (double t : {0.1, 0.4, 0.9, 1.3}) {
    const auto c = m.cart(t), before = m.cart(t - h), after = m.cart(t + h);
    rate = std::max(rate, std::abs((after[0] - before[0]) / (2 * h) - c[1]));
    acceleration = std::max(acceleration, std::abs((after[1] - before[1]) / (2 * h) - c[2]));
  }
  rate /= 5e-4 * w, acceleration /= 5e-4 * w * w;  // of their amplitudes A w / 2, A w^2 / 2
  std::printf("cart: rate within %.2g, acceleration within %.2g of their amplitudes\n", rate, acceleration);
  EXPECT_LT(rate, 4e-8);
  EXPECT_LT(acceleration, 4e-8);
  EXPECT_EQ(m.cart(0)[0], 0.0);  // at rest at t = 0
  EXPECT_EQ(m.cart(0)[1], 0.0);
}

// The sweep on the stand's mechanism with one cantilever mode (paperStandModal(1), the
// cart's frame, the drives' friction on its layout) against the paper's plant (eq. 1,
// absolute x_n) whose lumped beam is that mode: the same equations written twice. The
// cart is fixed, so the mode's participation (Gamma_1 = 1.57 m_1, not m_1) plays no part.
TEST(CableDriveIdentification, OneCantileverModeSweepsAsItsLumpedBeam) {
  SweepMismatch m;
  m.coulomb1 = 0.008, m.coulomb2 = 0.006;
  m.current_noise = 0.01, m.current_offset1 = 0.005;  // the same sensor stream on both paths
  m.beam_modes = 1;
  const StructureMode<double> mode = cantileverModes(m.beam, 1)[0];
  Parameters<double> P;
  P.m = mode.mass, P.k = mode.stiffness, P.b = mode.damping;
  CurrentSweep c;
  c.duration = 5;
  const DriveSweepRecord modal = currentSweep(P, c, {}, 1e-3, m);
  m.beam_modes = 0;
  const DriveSweepRecord lumped = currentSweep(P, c, {}, 1e-3, m);
  ASSERT_EQ(modal.t.size(), lumped.t.size());
  const auto furthest = [](const std::vector<double>& a, const std::vector<double>& b) {
    double d = 0, range = 0;
    for (std::size_t j = 0; j < a.size(); ++j) d = std::max(d, std::abs(a[j] - b[j])), range = std::max(range, std::abs(b[j]));
    std::printf("  largest difference %.3g of a largest value %.3g\n", d, range);
    return d;
  };
  // Achieved: 1.2e-12 m of 1.2e-3 m, 1.2e-10 and 1.6e-10 rad of 0.25 rad: each
  // integration's error at rtol 1e-10. Bounds about four times that.
  EXPECT_LT(furthest(modal.x_n, lumped.x_n), 5e-12);
  EXPECT_LT(furthest(modal.phi1, lumped.phi1), 5e-10);
  EXPECT_LT(furthest(modal.phi2, lumped.phi2), 7e-10);
  EXPECT_EQ(modal.i1, lumped.i1);
}

TEST(StaticStiffness, StudentQuantilesAgainstClosedFormsAndSciPy) {
  // nu = 1 and 2 in closed form: tan(0.475 pi) and 0.95 / sqrt(2 0.975 0.025).
  EXPECT_NEAR(studentTQuantile(0.95, 1), std::tan(0.475 * 3.14159265358979323846), 2e-15 * 12.7);
  EXPECT_NEAR(studentTQuantile(0.95, 2), 0.95 / std::sqrt(2 * 0.975 * 0.025), 2e-15 * 4.3);
  // Others: the root of SciPy 1.10's t.sf(t, nu) = 0.025 (its t.ppf refined by Newton
  // steps on t.sf; t.ppf alone is off by up to 4e-11 relative), and of t.sf = 0.25.
  const std::pair<int, double> table[] = {{3, 3.1824463052837091},  {4, 2.7764451051977939},   {5, 2.5705818356363146},
                                          {7, 2.3646242515927849},  {10, 2.2281388519862744},  {30, 2.0422724563012382},
                                          {101, 1.9837310029556059}, {1000, 1.9623390808264083}};
  // Within 4e-15 relative; for nu = 1000 the series' 500 terms leave 3.7e-14.
  for (const auto& [nu, t] : table) EXPECT_NEAR(studentTQuantile(0.95, nu), t, (nu > 200 ? 1e-13 : 4e-15) * t) << nu;
  EXPECT_NEAR(studentTQuantile(0.5, 3), 0.76489232840434529, 4e-16);
  EXPECT_EQ(messageOf([] { studentTQuantile(0.95, 0); }),
            "cablestiff: Student's t needs at least 1 degree of freedom, got 0");
  EXPECT_EQ(messageOf([] { studentTQuantile(1.0, 3); }), "cablestiff: a confidence level lies in (0, 1), got 1");
}

namespace {
// Weights of 0 to 5 kg on the tip (g = 9.81 m/s^2), the gauge reading 0.2 mm at no load.
StaticRecord weights(double k, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauge(0.0, noise);
  StaticRecord r;
  for (int kg = 0; kg <= 5; ++kg) {
    r.load.push_back(9.81 * kg);
    r.deflection.push_back(2e-4 + r.load.back() / k + (noise > 0 ? gauge(rng) : 0.0));
  }
  return r;
}
}  // namespace

TEST(StaticStiffness, NoiseFreeWeightsGiveTheStiffnessAndTheGaugeZero) {
  const double k = 4604.75;
  const StaticStiffness s = identifyStaticStiffness(weights(k, 0, 1));
  EXPECT_NEAR(s.k, k, 1e-11 * k);
  EXPECT_NEAR(s.offset, 2e-4, 1e-16);
  EXPECT_NEAR(s.ci_low, k, 1e-9 * k);
  EXPECT_NEAR(s.ci_high, k, 1e-9 * k);
  EXPECT_EQ(s.rows, 6);
}

TEST(StaticStiffness, IntervalsCoverTheTrueStiffnessAtTheirLevel) {
  // A 1 um gauge on 0-5 kg (deflections up to 10.7 mm): over 1000 seeds the 95 %
  // intervals must cover k in 95 % of them (binomial spread 0.7 %: bound three spreads;
  // 948 achieved), and the estimate carry no bias beyond its spread (its relative spread
  // is 1.1e-4 here, the mean's over 1000 seeds 3.6e-6; 2.6e-6 achieved).
  const double k = 4604.75;
  int covered = 0;
  double mean = 0, sq = 0;
  const int seeds = 1000;
  for (int seed = 0; seed < seeds; ++seed) {
    const StaticStiffness s = identifyStaticStiffness(weights(k, 1e-6, seed));
    covered += s.ci_low <= k && k <= s.ci_high;
    mean += s.k / k - 1, sq += (s.k / k - 1) * (s.k / k - 1);
  }
  mean /= seeds;
  const double spread = std::sqrt(sq / seeds - mean * mean);
  std::printf("static stiffness, 1 um gauge: coverage %d of %d, bias %.3g, spread %.3g (relative)\n", covered,
              seeds, mean, spread);
  EXPECT_NEAR(covered / double(seeds), 0.95, 3 * std::sqrt(0.95 * 0.05 / seeds));
  EXPECT_LT(std::abs(mean), 3 * spread / std::sqrt(double(seeds)));
}

TEST(StaticStiffness, ThreeNoisyRowsCanLeaveTheIntervalOpenAbove) {
  // One degree of freedom (t = 12.7): with 0, 1 and 2 N on the beam and a 0.2 mm gauge
  // error the compliance's interval reaches 0, so k is bounded below only.
  const StaticRecord r{{0.0, 1.0, 2.0}, {0.0, 1.0 / 4604.75 + 2e-4, 2.0 / 4604.75}};
  const StaticStiffness s = identifyStaticStiffness(r);
  EXPECT_NEAR(s.k, 4604.75, 1e-9 * 4604.75);  // the middle row has no lever on the slope
  EXPECT_TRUE(std::isinf(s.ci_high));
  EXPECT_GT(s.ci_low, 0.0);
  EXPECT_LT(s.ci_low, s.k);
}

TEST(StaticStiffness, BadRecordsAreNamed) {
  StaticRecord r = weights(4604.75, 0, 1);
  r.deflection.pop_back();
  EXPECT_EQ(messageOf([&] { identifyStaticStiffness(r); }),
            "cablestiff: static stiffness: 6 loads but 5 deflections");
  r = weights(4604.75, 0, 1);
  r.load.resize(2), r.deflection.resize(2);
  EXPECT_EQ(messageOf([&] { identifyStaticStiffness(r); }),
            "cablestiff: static stiffness: the line x0 + F / k has two unknowns and its interval needs a third "
            "row, got 2");
  r = weights(4604.75, 0, 1);
  r.deflection[3] = std::nan("");
  EXPECT_EQ(messageOf([&] { identifyStaticStiffness(r); }),
            "cablestiff: static stiffness: row 3 is not finite: load 29.43 N, deflection nan m");
  r = weights(4604.75, 0, 1);
  for (double& f : r.load) f = 0.1;  // their mean is not exactly 0.1: the check must not rest on it
  EXPECT_EQ(messageOf([&] { identifyStaticStiffness(r); }),
            "cablestiff: static stiffness: the loads do not differ (all 0.1 N)");
  r = weights(-4604.75, 0, 1);
  EXPECT_EQ(messageOf([&] { identifyStaticStiffness(r); }).substr(0, 77),
            "cablestiff: static stiffness: the deflection does not grow with the load (com");
}
