// Control laws, gains and the observer (docs/control.md).
#include <cablestiff/control/cascade.hpp>
#include <cablestiff/control/observer.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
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
  const LuenbergerObserver<DriveMode::torque> obs(P, ObserverPoles{}, 30.0);
  expectPolesAt(sortedEigenvalues(obs.errorDynamics()), specifiedPoles({378, 454, 529}, 0.5, 0), 1e-6);
}

TEST(Observer, ContinuousPositionModeErrorPolesAreTheSpecified) {
  const LuenbergerObserver<DriveMode::position> obs(P, ObserverPoles{}, 30.0);
  expectPolesAt(sortedEigenvalues(obs.errorDynamics()), specifiedPoles({529}, 0.5, 0), 1e-6);
}

TEST(Observer, SampledErrorPolesAreTheImagesOfTheContinuous) {
  const double Ts = 1e-3;
  const LuenbergerObserver<DriveMode::torque> obs(P, ObserverPoles{}, 30.0, Ts);
  expectPolesAt(sortedEigenvalues(obs.errorDynamics()), specifiedPoles({378, 454, 529}, 0.5, Ts), 1e-6);
  const LuenbergerObserver<DriveMode::position> pos(P, ObserverPoles{}, 30.0, Ts);
  expectPolesAt(sortedEigenvalues(pos.errorDynamics()), specifiedPoles({529}, 0.5, Ts), 1e-6);
}

// The disturbance observer's error poles: the plain observer's and the tip-force pole -w_force
// (sampled: their images exp(s Ts)).
std::vector<std::complex<double>> disturbancePoles(const std::vector<double>& w, double w_force, double Ts) {
  std::vector<std::complex<double>> v = specifiedPoles(w, 0.5, Ts);
  v.push_back(Ts > 0 ? std::exp(-w_force * Ts) : -w_force);
  std::sort(v.begin(), v.end(), [](auto a, auto b) {
    return a.imag() != b.imag() ? a.imag() < b.imag() : a.real() < b.real();
  });
  return v;
}

TEST(Observer, DisturbanceObserverErrorPolesAddTheForcePole) {
  ObserverPoles poles;
  for (double w_force : {300.0, 80.0}) {
    poles.w_force = w_force;
    for (double Ts : {0.0, 1e-3}) {
      const DisturbanceObserver<DriveMode::torque> obs(P, poles, 30.0, Ts);
      expectPolesAt(sortedEigenvalues(obs.errorDynamics()), disturbancePoles({378, 454, 529}, w_force, Ts), 1e-6);
      const DisturbanceObserver<DriveMode::position> pos(P, poles, 30.0, Ts);
      expectPolesAt(sortedEigenvalues(pos.errorDynamics()), disturbancePoles({529}, w_force, Ts), 1e-6);
    }
  }
}

TEST(Observer, DisturbanceObserverEstimatesAConstantTipForce) {
  // The sampled observer fed the measurements of the plant held at rest under a tip force
  // F by constant currents: the estimate converges to the force and to the true state.
  // The plain observer, fed the same, keeps the x_n error F / (m w^2) of its static gain.
  const double F = 5.0, Ts = 1e-3;
  const auto rest = preloadedRest(P, 30.0);
  // The equilibrium under F: unknowns (x_n, i1, i2) with phi1'' = phi2'' = x_n'' = 0.
  const auto accelerations = [&](const auto& y) {
    using S = typename std::decay_t<decltype(y)>::Scalar;
    PlantState<S> s = rest.state.cast<S>();
    s[idx::xn] = y[0];
    const PlantState<S> d = torqueModeRhs(P.cast<S>(), s, CartInput<S>{S(0), S(0), S(F)}, DriveCurrents<S>{y[1], y[2]});
    return Eigen::Matrix<S, 3, 1>(d[idx::dphi1], d[idx::dphi2], d[idx::dxn]);
  };
  Eigen::Vector3d y(0.0, rest.holding.i1, rest.holding.i2);
  for (int it = 0; it < 20; ++it) y -= jacobian<3>(accelerations, y).lu().solve(accelerations(y));
  ASSERT_LT(accelerations(y).norm(), 1e-9);
  PlantState<double> held = rest.state;
  held[idx::xn] = y[0];
  const DriveCurrents<double> holding{y[1], y[2]};
  IntervalInputs<DriveMode::torque> in;
  for (int i = 0; i < 3; ++i) in.cart[i] = CartInput<double>{}, in.drive[i] = holding;
  const Eigen::Vector3d q = held.head<3>();
  DisturbanceObserver<DriveMode::torque> dob(P, ObserverPoles{}, 30.0, Ts);
  LuenbergerObserver<DriveMode::torque> plain(P, ObserverPoles{}, 30.0, Ts);
  for (int k = 0; k < 300; ++k) dob.step(q, in), plain.step(q, in);
  EXPECT_NEAR(dob.estimate()[6], F, 1e-9 * F);
  EXPECT_NEAR(dob.estimate()[idx::xn], held[idx::xn], 1e-12);
  const double bias = plain.estimate()[idx::xn] - held[idx::xn];
  // The continuous observers' steady state under the same measurement: rate = 0.
  const LuenbergerObserver<DriveMode::torque> plain_c(P, ObserverPoles{}, 30.0);
  const DisturbanceObserver<DriveMode::torque> dob_c(P, ObserverPoles{}, 30.0);
  const auto steady = [&](const auto& obs, auto x) {
    const auto rate = [&](const auto& z) {
      using S = typename std::decay_t<decltype(z)>::Scalar;
      using V = Eigen::Matrix<S, std::decay_t<decltype(x)>::RowsAtCompileTime, 1>;
      return obs.rate(P.cast<S>(), V(z), Eigen::Matrix<S, 3, 1>(q.cast<S>()), CartInput<S>{},
                      DriveCurrents<S>{S(holding.i1), S(holding.i2)});
    };
    for (int it = 0; it < 20; ++it) x -= jacobian<decltype(x)::RowsAtCompileTime>(rate, x).lu().solve(rate(x));
    return x;
  };
  const Eigen::Matrix<double, 6, 1> xs_plain = steady(plain_c, plain_c.restState());
  const Eigen::Matrix<double, 7, 1> xs_dob = steady(dob_c, dob_c.restState());
  const double bias_c = xs_plain[idx::xn] - held[idx::xn], expected = F / (P.m * 529.0 * 529.0);
  std::printf("x_n estimate error under %g N: plain continuous %.6e m, sampled %.6e m (F/(m w^2) = %.6e); "
              "disturbance sampled %.3e m, continuous %.3e m, force estimate %.12f N\n",
              F, bias_c, bias, expected, dob.estimate()[idx::xn] - held[idx::xn], xs_dob[idx::xn] - held[idx::xn],
              xs_dob[6]);
  EXPECT_NEAR(std::abs(bias_c), expected, 1e-3 * expected);
  EXPECT_NEAR(xs_dob[6], F, 1e-9 * F);
  EXPECT_NEAR(xs_dob[idx::xn], held[idx::xn], 1e-12);
  EXPECT_GT(std::abs(bias), 0.5 * expected);  // the sampled plain observer is biased as well
}

TEST(Observer, BadArgumentsThrow) {
  ObserverPoles w;
  w.w_xn = -1;
  EXPECT_THROW(LuenbergerObserver<DriveMode::torque>(P, w, 30.0), std::invalid_argument);
  EXPECT_THROW(LuenbergerObserver<DriveMode::torque>(P, ObserverPoles{}, 30.0, -1e-3), std::invalid_argument);
  EXPECT_THROW(LuenbergerObserver<DriveMode::torque>(P, ObserverPoles{}, 30.0, std::nan("")), std::invalid_argument);
  ObserverPoles f;
  f.w_force = 0;
  EXPECT_THROW((DisturbanceObserver<DriveMode::torque>(P, f, 30.0)), std::invalid_argument);
}
