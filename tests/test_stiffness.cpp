// External tip forces and the dynamic stiffness at the TCP (issue "Beyond the paper"):
// the force signals, the beam's compliance against its closed form, the controlled
// loops' static stiffness against the observer's analysis.
#include <cablestiff/analysis/stiffness.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

using namespace cablestiff;

namespace {

const Parameters<double> P;

// The beam's compliance 1 / (k - m w^2 + j b w) at f [Hz].
std::complex<double> beamCompliance(double f) {
  const double w = 2 * M_PI * f;
  return 1.0 / std::complex<double>(P.k - P.m * w * w, P.b * w);
}

}  // namespace

TEST(TipForce, StepHarmonicAndFollowingAreWhatTheySay) {
  const TipForce none;
  EXPECT_FALSE(none.active());
  EXPECT_EQ(none(1.0), 0.0);
  const TipForce step = stepForce(5.0, 0.3);
  EXPECT_EQ(step(0.2999), 0.0);
  EXPECT_EQ(step(0.3), 5.0);
  ASSERT_EQ(step.breakpoints().size(), 1u);
  EXPECT_EQ(step.breakpoints()[0], 0.3);
  const TipForce h = harmonicForce(2.0, 10.0);
  EXPECT_NEAR(h(0.025), 2.0, 1e-12);  // a quarter period
  SweepSettings s;
  s.amplitude = 3.0;
  const LogChirp chirp{s};
  const TipForce c = TipForce::following(chirp);
  EXPECT_EQ(c(12.3), chirp.evaluate(12.3).x);
  EXPECT_EQ(c.breakpoints(), chirp.breakpoints());
}

TEST(TipForce, RandomForceHasItsRmsBandAndSeed) {
  RandomForceSettings s;
  s.rms = 4.0;
  s.bandwidth = 30.0;
  s.period = 8.0;
  const TipForce f = randomForce(s);
  // RMS over one period, sampled finer than the interpolation grid.
  const int n = 64000;
  std::vector<double> v(n), t(n);
  double sum2 = 0;
  for (int i = 0; i < n; ++i) {
    t[i] = i * s.period / n;
    v[i] = f(t[i]);
    sum2 += v[i] * v[i];
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 4.0, 0.02);
  EXPECT_NEAR(f(1.234), f(1.234 + s.period), 1e-9);  // periodic
  // Band: spectral power above 1.2 x bandwidth is interpolation residue only.
  const std::vector<std::complex<double>> X = detail::dft(std::vector<std::complex<double>>(v.begin(), v.end()));
  double in = 0, out = 0;
  for (int k = 1; k < n / 2; ++k) (k / s.period <= s.bandwidth ? in : k / s.period > 1.2 * s.bandwidth ? out : in) += std::norm(X[k]);
  EXPECT_LT(out, 1e-4 * in);
  // Seeded: the same seed, the same force; another seed, another.
  EXPECT_EQ(randomForce(s)(0.77), f(0.77));
  RandomForceSettings other = s;
  other.seed = 2;
  EXPECT_NE(randomForce(other)(0.77), f(0.77));
  RandomForceSettings bad = s;
  bad.bandwidth = -1;
  EXPECT_THROW(randomForce(bad), std::invalid_argument);
  bad = s;
  bad.rms = std::nan("");
  EXPECT_THROW(randomForce(bad), std::invalid_argument);
}

TEST(Compliance, BeamAloneIsOneOverTheSpringDamperMass) {
  const LinearModel m = complianceModel(Variant::beam_alone, P);
  EXPECT_NEAR(m.dcGain(), 1 / P.k, 1e-12 / P.k);
  for (double f : {0.01, 1.0, 10.81, 30.0})
    EXPECT_LT(std::abs(m.at(f) - beamCompliance(f)), 1e-9 * std::abs(beamCompliance(f))) << f << " Hz";
  const StiffnessFigures s = stiffnessFigures(m, 50.0, 20000);
  const double zeta = P.b / (2 * std::sqrt(P.k * P.m));
  // Peak compliance 1 / (2 zeta k sqrt(1 - zeta^2)) at f sqrt(1 - 2 zeta^2); the grid is
  // 0.05 % apart near the peak.
  EXPECT_NEAR(1 / s.min_dynamic_stiffness, 1 / (2 * zeta * P.k * std::sqrt(1 - zeta * zeta)),
              2e-4 / (2 * zeta * P.k));
  EXPECT_NEAR(s.min_at_hz, 10.81, 0.01);
  EXPECT_NEAR(s.static_stiffness, P.k, 1e-9 * P.k);
}

TEST(Compliance, BeamAloneBySimulationMatchesTheLinearisedResponse) {
  // A 1 N log chirp on the tip, 0.1-50 Hz in 60 s, then 20 s at rest; whole-record FFT.
  SweepSettings s;
  s.amplitude = 1.0;
  s.sweep = 60.0;
  const LogChirp chirp{s};
  const Series rec = exciteByForce(Variant::beam_alone, P, TipForce::following(chirp), chirp.duration());
  const FrequencyResponse H = estimateFrfWholeRecord(rec["t"], rec["f_tip"], rec["x_n"], 0.5, 40.0);
  double worst = 0, peak = 0, peak_hz = 0;
  for (std::size_t i = 0; i < H.f.size(); ++i) {
    worst = std::max(worst, std::abs(FrequencyResponse::db(H.H[i]) - FrequencyResponse::db(beamCompliance(H.f[i]))));
    if (std::abs(H.H[i]) > peak) peak = std::abs(H.H[i]), peak_hz = H.f[i];
  }
  const double zeta = P.b / (2 * std::sqrt(P.k * P.m));
  std::printf("beam alone, force chirp: largest difference to 1/(k - m w^2 + j b w) %.2e dB; peak %.4e m/N at "
              "%.4f Hz (1/(2 zeta k) = %.4e)\n", worst, peak, peak_hz, 1 / (2 * zeta * P.k));
  EXPECT_LT(worst, 0.05);
  EXPECT_NEAR(peak_hz, 10.81, 0.02);
  EXPECT_NEAR(FrequencyResponse::db(peak), FrequencyResponse::db(1 / (2 * zeta * P.k)), 0.1);
}

TEST(Compliance, ControlledStaticStiffnessIsTheObserversLimit) {
  // A constant unmodelled tip force F leaves the plain observer's x_n estimate off by
  // F / (m w^2) (w = 529 rad/s, its x_n pole); the integral holds the estimate, so the
  // static stiffness is m w^2. With ideal measurement the integral holds the true tip.
  const double mw2 = P.m * 529.0 * 529.0;
  for (Variant v : {Variant::torque_mode, Variant::position_mode}) {
    ClosedLoopOptions o;
    const StiffnessFigures plain = stiffnessFigures(complianceModel(v, P, o));
    o.ideal_measurement = true;
    const StiffnessFigures ideal = stiffnessFigures(complianceModel(v, P, o));
    std::printf("%s: static stiffness / k: observer %.4f (m w^2/k %.4f), ideal %.3g; at 0.01 Hz: observer "
                "%.2f, ideal %.2f\n", variantName(v), plain.static_stiffness / P.k, mw2 / P.k,
                ideal.static_stiffness / P.k, plain.quasi_static_stiffness / P.k, ideal.quasi_static_stiffness / P.k);
    EXPECT_NEAR(plain.static_stiffness, mw2, 1e-3 * mw2) << variantName(v);
    EXPECT_GT(ideal.static_stiffness, 1e6 * P.k) << variantName(v);  // integral action: unbounded
    o.ideal_measurement = false;
    const StiffnessFigures dob = stiffnessFigures(complianceModel<DisturbanceObserver>(v, P, o));
    std::printf("%s: disturbance observer: static stiffness / k %.3g, at 0.01 Hz %.2f; minimum dynamic "
                "stiffness %.4g N/m at %.2f Hz (plain observer %.4g N/m at %.2f Hz)\n", variantName(v),
                dob.static_stiffness / P.k, dob.quasi_static_stiffness / P.k, dob.min_dynamic_stiffness,
                dob.min_at_hz, plain.min_dynamic_stiffness, plain.min_at_hz);
    EXPECT_GT(dob.static_stiffness, 1e6 * P.k) << variantName(v);  // the integral holds the true tip
  }
}

TEST(Compliance, DisturbanceObserverHoldsTheTrueTipUnderAStepForce) {
  // The sampled loops at rest, a 5 N step force at 0.1 s: after 10 s the plain observer
  // leaves the tip at its estimate error, about F / (m w^2) (the sampled observer's static
  // gain is 5 % below the continuous one's, test_control), the disturbance observer
  // returns it to the reference and estimates the force.
  const double F = 5.0, offset = F / (P.m * 529.0 * 529.0);
  for (DriveMode mode : {DriveMode::torque, DriveMode::position}) {
    ClosedLoopOptions o;
    o.mode = mode;
    o.tip_force = stepForce(F, 0.1);
    o.duration = 10.0;
    const ClosedLoopResult plain = simulate(P, restingReference(), o);
    const ClosedLoopResult dob = simulate<DisturbanceObserver>(P, restingReference(), o);
    std::printf("%s: x_n after 10 s under %g N: plain %.5e m (F/(m w^2) %.5e), disturbance observer %.3e m, "
                "force estimate %.9f N\n", mode == DriveMode::torque ? "torque" : "position", F,
                plain.x_n.back(), offset, dob.x_n.back(), dob.f_tip_estimate.back());
    EXPECT_NEAR(plain.x_n.back(), offset, 0.06 * offset);
    EXPECT_LT(std::abs(dob.x_n.back()), 1e-12);
    EXPECT_NEAR(dob.f_tip_estimate.back(), F, 1e-6 * F);
    EXPECT_TRUE(std::isnan(plain.f_tip_estimate.back()));
  }
}

TEST(Compliance, ControlLowersTheCompliancePeak) {
  const StiffnessFigures beam = stiffnessFigures(complianceModel(Variant::beam_alone, P));
  for (Variant v : {Variant::prestressed, Variant::position_mode, Variant::torque_mode}) {
    const StiffnessFigures s = stiffnessFigures(complianceModel(v, P));
    std::printf("%s: minimum dynamic stiffness %.4g N/m at %.3f Hz, %.1fx the beam alone's\n", variantName(v),
                s.min_dynamic_stiffness, s.min_at_hz, s.min_dynamic_stiffness / beam.min_dynamic_stiffness);
    EXPECT_GT(s.min_dynamic_stiffness, 10 * beam.min_dynamic_stiffness) << variantName(v);
  }
}

TEST(Compliance, ContinuousTorqueLoopBySimulationMatchesItsLinearisation) {
  // A 10 N tip-force chirp on the continuous torque loop with the observer: the
  // simulated compliance against the AD linearisation's (its force column).
  SweepSettings s;
  s.amplitude = 10.0;
  s.sweep = 60.0;
  const LogChirp chirp{s};
  ClosedLoopOptions o;
  o.continuous = true;
  const Series rec = exciteByForce(Variant::torque_mode, P, TipForce::following(chirp), chirp.duration(), o);
  const FrequencyResponse H = estimateFrfWholeRecord(rec["t"], rec["f_tip"], rec["x_n"], 0.5, 40.0);
  const LinearModel lin = complianceModel(Variant::torque_mode, P, o);
  double worst = 0;
  for (std::size_t i = 0; i < H.f.size(); ++i)
    worst = std::max(worst, std::abs(FrequencyResponse::db(H.H[i]) - FrequencyResponse::db(lin.at(H.f[i]))));
  std::printf("torque loop, force chirp: largest difference to the linearised compliance %.2e dB\n", worst);
  EXPECT_LT(worst, 0.05);
}

TEST(DisturbanceRejection, RandomForceDeviationFollowsTheCompliance) {
  // A seeded 5 N RMS random force, equal power on every line from 0.1 to 40 Hz: the TCP's
  // RMS deviation is the force spectrum through the compliance (Parseval), for the beam
  // alone and the continuous torque loop; control cuts it by the reported factor.
  RandomForceSettings rs;
  rs.rms = 5.0;
  rs.bandwidth = 40.0;
  rs.period = 10.0;
  const TipForce force = randomForce(rs);
  ClosedLoopOptions o;
  o.continuous = true;
  double rms[2];
  int i = 0;
  for (Variant v : {Variant::beam_alone, Variant::torque_mode}) {
    const Series rec = exciteByForce(v, P, force, 30.0, o);
    // One period after 20 s (transients decayed): compare with the linear prediction.
    const DisturbanceResponse d = disturbanceResponse(rec, 20.0);
    const LinearModel lin = complianceModel(v, P, o);
    double var = 0;
    const double a2 = rs.rms * rs.rms / (rs.bandwidth * rs.period);  // power per line
    for (int k = 1; k <= static_cast<int>(rs.bandwidth * rs.period); ++k) var += a2 * std::norm(lin.at(k / rs.period));
    std::printf("%s: random force %.3f N RMS -> x_n %.4e m RMS (linear prediction %.4e), peak %.4e m\n",
                variantName(v), d.rms_force, d.rms_deviation, std::sqrt(var), d.peak_deviation);
    EXPECT_NEAR(d.rms_force, rs.rms, 0.02 * rs.rms);
    EXPECT_NEAR(d.rms_deviation, std::sqrt(var), 0.02 * std::sqrt(var)) << variantName(v);
    rms[i++] = d.rms_deviation;
  }
  std::printf("control reduces the RMS deviation %.1fx\n", rms[0] / rms[1]);
  EXPECT_GT(rms[0] / rms[1], 10.0);
}
