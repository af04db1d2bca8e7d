// Frequency-response estimation and the linearised responses (analysis/frf.hpp, linear.hpp).
#include <cablestiff/analysis/linear.hpp>
#include <cablestiff/sim/closed_loop.hpp>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <string>
#include <vector>

using namespace cablestiff;

namespace {

const Parameters<double> P;

// m x'' + b x' + k x = b u' + k u (base excitation), integrated exactly enough by CVODE.
template <class Excitation>
struct Sdof {
  static constexpr int size = 2;
  double m, b, k;
  Excitation u;
  template <class S>
  void rhs(double t, const Eigen::Matrix<S, 2, 1>& x, Eigen::Matrix<S, 2, 1>& dx) const {
    const Reference r = u.evaluate(t);
    dx << x[1], (b * (r.dx - x[1]) + k * (r.x - x[0])) / m;
  }
  std::complex<double> exact(double f) const {
    const std::complex<double> s(0, 2 * M_PI * f);
    return (b * s + k) / (m * s * s + b * s + k);
  }
};

struct Record {
  std::vector<double> t, u, y;
};

template <class Excitation>
Record simulateSdof(const Sdof<Excitation>& sys) {
  Record r;
  const int n = static_cast<int>(std::llround(sys.u.duration() * 1000));
  for (int i = 0; i < n; ++i) r.t.push_back(i * 1e-3);
  IntegratorOptions o;
  o.method = IntegratorMethod::adams;
  o.rtol = 1e-11;
  o.atol = 1e-14;
  const auto out = integrate(sys, 0.0, Eigen::Vector2d::Zero(), r.t, sys.u.breakpoints(), o);
  for (int i = 0; i < n; ++i) {
    r.u.push_back(sys.u.evaluate(r.t[i]).x);
    r.y.push_back(out.x[i][0]);
  }
  return r;
}

}  // namespace

TEST(LinearResponse, BeamAloneIsTheBaseExcitationTransferFunction) {
  const LinearModel beam = beamAloneModel(P);
  double peak_db = -1e9, peak_f = 0;
  for (double f : logGrid(0.1, 50, 2001)) {
    const std::complex<double> s(0, 2 * M_PI * f);
    const std::complex<double> exact = (P.b * s + P.k) / (P.m * s * s + P.b * s + P.k);
    EXPECT_NEAR(FrequencyResponse::db(beam.at(f)), FrequencyResponse::db(exact), 1e-6) << f;
  }
  for (double f = 10.0; f < 11.5; f += 1e-5) {
    const double d = FrequencyResponse::db(beam.at(f));
    if (d > peak_db) peak_db = d, peak_f = f;
  }
  EXPECT_NEAR(peak_f, 10.81, 0.01);
  EXPECT_NEAR(peak_db, 20 * std::log10(1 / (2 * 4.635e-3)), 0.05);  // 40.66 dB
  const auto md = modes(beam.A);
  ASSERT_EQ(md.size(), 2u);
  EXPECT_NEAR(md[0].frequency_hz, 10.8109, 1e-4);
  EXPECT_NEAR(md[0].zeta, 4.635e-3, 1e-9);
}

TEST(Estimator, DftEqualsTheDefinitionForLargePrimeFactors) {
  // Bluestein (N with a prime factor above 7) and kissfft (7-smooth N) against the sum.
  std::mt19937 gen(3);
  std::normal_distribution<double> noise;
  for (std::size_t N : {1009u, 2 * 3 * 167u, 7 * 7 * 31u, 1000u, 5u}) {
    std::vector<double> x(N), y(N);
    for (double& v : x) v = noise(gen);
    for (double& v : y) v = noise(gen);
    const auto [X, Y] = detail::dft(x, y);  // both from one complex DFT
    ASSERT_EQ(X.size(), N);
    double err = 0, scale = 0;
    for (std::size_t k = 0; k < N; ++k) {
      std::complex<double> sx = 0, sy = 0;
      for (std::size_t n = 0; n < N; ++n) {
        const std::complex<double> w = std::polar(1.0, -2 * M_PI * static_cast<double>((n * k) % N) / static_cast<double>(N));
        sx += x[n] * w;
        sy += y[n] * w;
      }
      err = std::max({err, std::abs(X[k] - sx), std::abs(Y[k] - sy)});
      scale = std::max({scale, std::abs(sx), std::abs(sy)});
    }
    EXPECT_LT(err, 1e-12 * scale) << "N = " << N;
  }
  EXPECT_EQ(detail::largestPrimeFactor(120001), 79u);
  EXPECT_EQ(detail::largestPrimeFactor(120000), 5u);
  EXPECT_EQ(detail::largestPrimeFactor(1), 1u);
}

TEST(Estimator, WholeRecordRecoversAKnownSystemUnderAChirp) {
  // A record that starts and ends at rest: Y/X of the whole record is exact for a linear
  // system, whatever the sweep.
  // The log chirp and a linear chirp over the same band.
  const auto check = [](auto sys) {
    sys.u.amplitude = 1e-3;
    sys.u.sweep = 60;
    sys.u.rest = 10;
    const Record r = simulateSdof(sys);
    const FrequencyResponse est = estimateFrfWholeRecord(r.t, r.u, r.y, 0.5, 40);
    ASSERT_GT(est.f.size(), 2000u);
    for (std::size_t i = 0; i < est.f.size(); ++i) {
      const std::complex<double> h = sys.exact(est.f[i]);
      EXPECT_NEAR(FrequencyResponse::db(est.H[i]), FrequencyResponse::db(h), 0.05) << est.f[i] << " Hz";
      EXPECT_NEAR(FrequencyResponse::degrees(est.H[i] / h), 0.0, 0.5) << est.f[i] << " Hz";
    }
  };
  const double b = 2 * 0.05 * 2 * M_PI * 10, k = std::pow(2 * M_PI * 10, 2);
  check(Sdof<LogChirp>{1.0, b, k, LogChirp{}});
  check(Sdof<LinearChirp>{1.0, b, k, LinearChirp{}});
}

TEST(Estimator, SteppedSineRecoversAKnownSystem) {
  // zeta = 0.05 at 10 Hz: transients decay with 1/(zeta wn) = 0.32 s, gone after the
  // 2 s settling (e^-6).
  const SteppedSine u = SteppedSine::logarithmic(0.5, 40, 12, SteppedSineSettings{1e-3});
  const Sdof<SteppedSine> sys{1.0, 2 * 0.05 * 2 * M_PI * 10, std::pow(2 * M_PI * 10, 2), u};
  const Record r = simulateSdof(sys);
  const FrequencyResponse est = estimateFrfSteppedSine(r.t, r.u, r.y, u);
  ASSERT_EQ(est.f.size(), 12u);
  for (std::size_t i = 0; i < est.f.size(); ++i) {
    const std::complex<double> h = sys.exact(est.f[i]);
    EXPECT_NEAR(FrequencyResponse::db(est.H[i]), FrequencyResponse::db(h), 0.01) << est.f[i] << " Hz";
    EXPECT_NEAR(FrequencyResponse::degrees(est.H[i] / h), 0.0, 0.1) << est.f[i] << " Hz";
  }
  // A record that stops before the last step is measured.
  std::vector<double> t(r.t.begin(), r.t.end() - 2000), x(r.u.begin(), r.u.end() - 2000);
  EXPECT_THROW(estimateFrfSteppedSine(t, x, x, u), std::invalid_argument);
}

namespace {

// A record-periodic test pair: seeded white input x and y = IFFT(H X), the exact
// steady-state response of H to the periodic input, plus optional output noise.
struct PeriodicPair {
  std::vector<double> t, x, y;
};

template <class H>
PeriodicPair periodicPair(H h, int n, double dt, double noise) {
  std::mt19937 rng(42);
  std::normal_distribution<double> g(0.0, 1.0);
  PeriodicPair p;
  for (int i = 0; i < n; ++i) p.t.push_back(i * dt), p.x.push_back(g(rng));
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> X, Y(n);
  fft.fwd(X, p.x);
  for (int k = 0; k < n; ++k) {
    const int kk = k <= n / 2 ? k : k - n;  // signed bin
    Y[k] = X[k] * h(kk / (n * dt));  // H(-f) = conj H(f): y is real
  }
  fft.inv(p.y, Y);
  for (double& v : p.y) v += noise * g(rng);
  return p;
}

// 1 / (s^2 + 2 zeta wn s + wn^2), f_n = 10 Hz, zeta = 0.2: its impulse response decays
// with tau = 1/(zeta wn) = 0.08 s, short against the 20 s segments (H1's leakage bias
// grows with tau / T: with zeta = 0.05 it reaches 0.07 dB).
std::complex<double> oscillator(double f) {
  const double wn = 2 * M_PI * 10;
  const std::complex<double> s(0, 2 * M_PI * f);
  return 1.0 / (s * s + 2 * 0.2 * wn * s + wn * wn);
}

}  // namespace

TEST(Estimator, WelchRecoversAKnownSystemUnderStationaryExcitation) {
  const PeriodicPair r = periodicPair(oscillator, 200000, 1e-3, 0.0);
  const FrequencyResponse est = estimateFrfWelch(r.t, r.x, r.y, 0.5, 40);
  ASSERT_GT(est.f.size(), 700u);
  for (std::size_t i = 0; i < est.f.size(); ++i) {
    const std::complex<double> h = oscillator(est.f[i]);
    EXPECT_NEAR(FrequencyResponse::db(est.H[i]), FrequencyResponse::db(h), 0.05) << est.f[i] << " Hz";
    EXPECT_NEAR(FrequencyResponse::degrees(est.H[i] / h), 0.0, 0.5) << est.f[i] << " Hz";
    EXPECT_GT(est.coherence[i], 0.99) << est.f[i] << " Hz";
  }
}

TEST(Estimator, CoherenceIsTheSignalToNoiseRatio) {
  // White input of unit variance, white output noise of standard deviation sn: per bin
  // gamma^2 = |H|^2 / (|H|^2 + sn^2). Averaging is what gives coherence its meaning.
  const double sn = 3e-5;
  const PeriodicPair r = periodicPair(oscillator, 2000000, 1e-3, sn);  // 199 averages
  const FrequencyResponse est = estimateFrfWelch(r.t, r.x, r.y, 0.5, 40);
  // Means over 1 Hz bands (20 bins), where the estimate's scatter is small.
  for (double f0 = 1; f0 < 40; f0 += 1) {
    double sum = 0, theory = 0;
    int n = 0;
    for (std::size_t i = 0; i < est.f.size(); ++i)
      if (est.f[i] >= f0 && est.f[i] < f0 + 1) {
        const double h2 = std::norm(oscillator(est.f[i]));
        sum += est.coherence[i];
        theory += h2 / (h2 + sn * sn);
        ++n;
      }
    EXPECT_NEAR(sum / n, theory / n, 0.03) << f0 << "-" << f0 + 1 << " Hz";
  }
}

TEST(Estimator, BadRecordsGiveClearErrors) {
  std::vector<double> t, x;
  for (int i = 0; i < 1000; ++i) t.push_back(i * 1e-3), x.push_back(std::sin(i * 0.1));
  const auto expectMessage = [](auto&& call, const std::string& needle) {
    try {
      call();
      ADD_FAILURE() << "no exception for " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  std::vector<double> shorter(x.begin(), x.end() - 1);
  expectMessage([&] { estimateFrfWholeRecord(t, x, shorter, 5, 40); }, "unequal length");
  std::vector<double> bent = t;
  bent[500] += 3e-4;
  expectMessage([&] { estimateFrfWholeRecord(bent, x, x, 5, 40); }, "non-uniform sampling");
  expectMessage([&] { estimateFrfWholeRecord(t, x, x, 0.1, 40); }, "too short for the band");
  expectMessage([&] { estimateFrfWelch(t, x, x, 5, 40, WelchOptions{20, 0.5}); }, "does not fit the record");
  const std::vector<double> zero(t.size(), 0.0);
  expectMessage([&] { estimateFrfWholeRecord(t, zero, x, 5, 40); }, "input spectrum is zero");
  expectMessage([&] { estimateFrfWholeRecord(t, x, x, 5, 600); }, "Nyquist");
}

TEST(Margins, RaisingALoopByItsGainMarginPutsAnEigenvalueOnTheImaginaryAxis) {
  for (DriveMode mode : {DriveMode::torque, DriveMode::position}) {
    ClosedLoopOptions o;
    o.mode = mode;
    const Eigen::VectorXd x = loopEquilibrium(P, o);
    const std::vector<Actuator> acts = mode == DriveMode::torque
                                           ? std::vector<Actuator>{Actuator::current2, Actuator::phi1d, Actuator::current1}
                                           : std::vector<Actuator>{Actuator::servo2, Actuator::servo1};
    int finite = 0;
    for (Actuator a : acts) {
      const Margins m = margins(loopTransfer(P, o, x, a));
      std::printf("mode %s, actuator %d: gain margin %.4f (%.2f dB) at %.3f Hz, phase margin %.2f deg at %.3f Hz\n",
                  mode == DriveMode::torque ? "torque" : "position", static_cast<int>(a), m.gain_margin,
                  m.gainMarginDb(), m.phase_crossover_hz, m.phase_margin_deg, m.gain_crossover_hz);
      if (!std::isfinite(m.gain_margin)) continue;
      ++finite;
      const Eigen::VectorXcd ev = scaledLoop(P, o, x, a, m.gain_margin).eigenvalues();
      const Eigen::VectorXcd ev_nominal = scaledLoop(P, o, x, a, 1.0).eigenvalues();
      EXPECT_LT(ev_nominal.real().maxCoeff(), -1.0);
      EXPECT_NEAR(ev.real().maxCoeff(), 0.0, 1e-3);
      // And slightly below the margin the loop is still stable, slightly above it is not.
      EXPECT_LT(scaledLoop(P, o, x, a, 0.99 * m.gain_margin).eigenvalues().real().maxCoeff(), 0.0);
      EXPECT_GT(scaledLoop(P, o, x, a, 1.01 * m.gain_margin).eigenvalues().real().maxCoeff(), 0.0);
    }
    EXPECT_GE(finite, 1);
  }
}

TEST(FrequencyResponse, LevelsAndDifferencesInDecibels) {
  FrequencyResponse a, b;
  a.f = b.f = {1.0, 2.0, 3.0};
  a.H = {1.0, std::complex<double>(0.0, 10.0), 0.5};  // 0, +20, -6.02 dB
  b.H = {2.0, std::complex<double>(0.0, 10.0), 0.5};  // +6.02 dB at 1 Hz
  EXPECT_NEAR(a.maxAbsDb(), 20.0, 1e-12);
  EXPECT_NEAR(a.maxDbDifference(b), 20 * std::log10(2.0), 1e-12);
  EXPECT_EQ(a.maxDbDifference(a), 0.0);
  b.H.pop_back();
  EXPECT_THROW(a.maxDbDifference(b), std::invalid_argument);
}
