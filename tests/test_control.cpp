// Control laws, gains and the observer (spec section 2).
#include <cablestiff/control/cascade.hpp>
#include <cablestiff/control/observer.hpp>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <complex>
#include <string>
#include <vector>

using namespace cablestiff;

namespace {

const Parameters<double> P;

// Sorted eigenvalues for comparison.
template <class Mat>
std::vector<std::complex<double>> sortedEigenvalues(const Mat& A) {
  const Eigen::VectorXcd ev = Eigen::MatrixXd(A).eigenvalues();
  std::vector<std::complex<double>> v(ev.data(), ev.data() + ev.size());
  std::sort(v.begin(), v.end(), [](auto a, auto b) {
    return a.imag() != b.imag() ? a.imag() < b.imag() : a.real() < b.real();
  });
  return v;
}

std::vector<std::complex<double>> specifiedPoles(const std::vector<double>& w, double zeta, double Ts) {
  std::vector<std::complex<double>> v;
  for (double wi : w)
    for (double sg : {-1.0, 1.0}) {
      const std::complex<double> s(-zeta * wi, sg * wi * std::sqrt(1 - zeta * zeta));
      v.push_back(Ts > 0 ? std::exp(s * Ts) : s);
    }
  std::sort(v.begin(), v.end(), [](auto a, auto b) {
    return a.imag() != b.imag() ? a.imag() < b.imag() : a.real() < b.real();
  });
  return v;
}

void expectPolesAt(const std::vector<std::complex<double>>& got,
                   const std::vector<std::complex<double>>& want, double rel) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i)
    EXPECT_LE(std::abs(got[i] - want[i]), rel * std::abs(want[i]))
        << "pole " << i << ": got " << got[i] << ", want " << want[i];
}

}  // namespace

TEST(Gains, PolePlacement) {
  const ControlGains g;
  EXPECT_DOUBLE_EQ(g.preload.kp(), 900.0);
  EXPECT_DOUBLE_EQ(g.preload.kd(), 42.0);
  EXPECT_DOUBLE_EQ(g.tcp.kp(), 3600.0);
  EXPECT_DOUBLE_EQ(g.tcp.kd(), 60.0);
  EXPECT_DOUBLE_EQ(g.drive1.kp(), 32400.0);
  EXPECT_DOUBLE_EQ(g.drive1.kd(), 252.0);
  EXPECT_DOUBLE_EQ(g.ki, 1e4);
  EXPECT_NO_THROW(validate(g));
}

TEST(Gains, BadGainsThrowNamingTheLoop) {
  ControlGains g;
  g.tcp.omega = 0.0;
  try {
    validate(g);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'tcp'"), std::string::npos) << e.what();
  }
  g = ControlGains{};
  g.drive1.zeta = -0.1;
  EXPECT_THROW(validate(g), std::invalid_argument);
  g = ControlGains{};
  g.preload.omega = std::nan("");
  EXPECT_THROW(validate(g), std::invalid_argument);
  g = ControlGains{};
  g.ki = -1;
  EXPECT_THROW(validate(g), std::invalid_argument);
}

TEST(Cascade, AtThePreloadedRestCommandsTheHoldingCurrents) {
  const auto rest = preloadedRest(P, 30.0);
  const CascadeModel<double> model(P, ControlGains{}, 30.0);
  const FilterState<double> c(rest.state[idx::phi1], rest.state[idx::phi2], 0.0);
  const auto out = evaluateCascade(model, c, rest.state, ReferenceOf<double>{0, 0, 0, 0},
                                   DriveMode::torque, false);
  EXPECT_LT(out.rates.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(out.currents.i1, rest.holding.i1, 1e-10);
  EXPECT_NEAR(out.currents.i2, rest.holding.i2, 1e-10);
  EXPECT_NEAR(out.ddphi1d, 0.0, 1e-10);
  EXPECT_NEAR(out.ddphi2d, 0.0, 1e-10);
}

TEST(Cascade, FilterSlopesEqualTheDerivativesOfTheFilterLaws) {
  // The sampled filters' trapezoidal step solves with these slopes; compare them with
  // automatic differentiation of the filter laws at a state away from the rest.
  using AD = AutoDiff<3>;
  const ControlGains g;
  const auto rest = preloadedRest(P, 30.0);
  PlantState<double> m = rest.state;
  m[idx::xn] = 2e-3, m[idx::dxn] = -0.04, m[idx::phi1] += 0.3, m[idx::dphi2] = 1.5;
  const ReferenceOf<double> r{1e-3, 0.02, -0.5, 3.0};
  const Parameters<AD> pa = P.cast<AD>();
  const PlantState<AD> ma = m.cast<AD>();
  const ReferenceOf<AD> ra{AD(r.x), AD(r.dx), AD(r.ddx), AD(r.dddx)};
  const AD phi1d = AD::variable(rest.state[idx::phi1] + 0.1, 0), z = AD::variable(-2e-4, 1);
  const AD phi2d = AD::variable(rest.state[idx::phi2] - 0.05, 2);
  const Eigen::Matrix<AD, 2, 1> f1 = tcpFilterRates(pa, g, phi1d, z, ma, ra);
  const AD f2 = preloadFilterRate(pa, AD(30.0), phi2d, ma);
  const CableState<double> c1 = cableState(P, Cable::left, m[idx::xn], m[idx::dxn], m[idx::phi1], m[idx::dphi1]);
  const Eigen::Matrix2d G = tcpFilterJacobian(P, g, c1);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      EXPECT_NEAR(G(i, j), f1[i].derivatives()[j], 1e-9 * std::max(1.0, std::abs(G(i, j)))) << i << "," << j;
  EXPECT_NEAR(preloadFilterSlope(P), f2.derivatives()[2], 1e-12 * std::abs(preloadFilterSlope(P)));
  // Affine: the rates at a shifted state are the rates plus the slopes times the shift.
  const Eigen::Vector2d c0(phi1d.value(), z.value()), dc(0.7, -3e-3);
  const Eigen::Vector2d lhs = tcpFilterRates(P, g, c0[0] + dc[0], c0[1] + dc[1], m, r);
  const Eigen::Vector2d rhs = tcpFilterRates(P, g, c0[0], c0[1], m, r) + G * dc;
  EXPECT_LT((lhs - rhs).norm(), 1e-9 * lhs.norm());
}

TEST(Observer, ContinuousTorqueModeErrorPolesAreTheSpecified) {
  const Observer<DriveMode::torque> obs(P, ObserverPoles{}, 30.0);
  expectPolesAt(sortedEigenvalues(obs.errorDynamics()), specifiedPoles({378, 454, 529}, 0.5, 0), 1e-6);
}

TEST(Observer, ContinuousPositionModeErrorPolesAreTheSpecified) {
  const Observer<DriveMode::position> obs(P, ObserverPoles{}, 30.0);
  expectPolesAt(sortedEigenvalues(obs.errorDynamics()), specifiedPoles({529}, 0.5, 0), 1e-6);
}

TEST(Observer, SampledErrorPolesAreTheImagesOfTheContinuous) {
  const double Ts = 1e-3;
  const Observer<DriveMode::torque> obs(P, ObserverPoles{}, 30.0, Ts);
  expectPolesAt(sortedEigenvalues(obs.errorDynamics()), specifiedPoles({378, 454, 529}, 0.5, Ts), 1e-6);
  const Observer<DriveMode::position> pos(P, ObserverPoles{}, 30.0, Ts);
  expectPolesAt(sortedEigenvalues(pos.errorDynamics()), specifiedPoles({529}, 0.5, Ts), 1e-6);
}

TEST(Observer, BadArgumentsThrow) {
  ObserverPoles w;
  w.w_xn = -1;
  EXPECT_THROW(Observer<DriveMode::torque>(P, w, 30.0), std::invalid_argument);
  EXPECT_THROW(Observer<DriveMode::torque>(P, ObserverPoles{}, 30.0, -1e-3), std::invalid_argument);
  EXPECT_THROW(Observer<DriveMode::torque>(P, ObserverPoles{}, 30.0, std::nan("")), std::invalid_argument);
}
