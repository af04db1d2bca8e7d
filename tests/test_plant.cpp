// Equations of motion, the pre-loaded rest and the linearisation (docs/model.md).
#include <cablestiff/cablestiff.hpp>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace cablestiff;

namespace {

const Parameters<double> P;
const CartInput<double> noCart{};

// Central finite-difference Jacobian of f at x (independent check of the AD Jacobians).
template <int N, class F>
Eigen::Matrix<double, Eigen::Dynamic, N> centralDifferences(F f, const Eigen::Matrix<double, N, 1>& x,
                                                           double h) {
  const auto f0 = f(x);
  Eigen::Matrix<double, Eigen::Dynamic, N> J(f0.size(), N);
  for (int j = 0; j < N; ++j) {
    Eigen::Matrix<double, N, 1> xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    J.col(j) = (f(xp) - f(xm)) / (2 * h);
  }
  return J;
}

// Each entry within `rel` of the AD value, relative to the entry (or to its row's scale
// for entries that are zero by structure).
template <class A, class B>
void expectJacobianNear(const A& ad, const B& fd, double rel) {
  ASSERT_EQ(ad.rows(), fd.rows());
  ASSERT_EQ(ad.cols(), fd.cols());
  for (Eigen::Index i = 0; i < ad.rows(); ++i) {
    const double row_scale = ad.row(i).cwiseAbs().maxCoeff();
    for (Eigen::Index j = 0; j < ad.cols(); ++j)
      EXPECT_LE(std::abs(ad(i, j) - fd(i, j)), rel * std::max(std::abs(ad(i, j)), 1e-6 * row_scale))
          << "entry (" << i << ", " << j << "): AD " << ad(i, j) << ", FD " << fd(i, j);
  }
}

}  // namespace

TEST(PreloadedRest, HoldsThePreloadAndBalancesTheTip) {
  const auto rest = preloadedRest(P, 30.0);
  const auto f = plantForces(P, rest.state, noCart);
  EXPECT_NEAR(f.right.force, 30.0, 1e-9);
  EXPECT_NEAR(f.left.force, rest.F1, 1e-9);
  // x_n equation: -F + F2 cos a2 - F1 cos a1 = 0.
  EXPECT_NEAR(P.m * tipAcceleration(P, f, noCart), 0.0, 1e-9);
  EXPECT_LT(rest.state[idx::phi2], 0.0);  // drive 2 winds cable 2 in
  EXPECT_GT(rest.state[idx::phi1], 0.0);
}

TEST(PreloadedRest, IsAnEquilibriumOfTheTorqueModePlantWithTheHoldingCurrents) {
  for (double xn : {0.0, 0.004, -0.02}) {
    const auto rest = preloadedRest(P, 30.0, xn);
    const CartInput<double> cart{xn, 0.0, 0.0};
    const PlantState<double> d = torqueModeRhs(P, rest.state, cart, rest.holding);
    EXPECT_LT(d.cwiseAbs().maxCoeff(), 1e-9) << "x_n = " << xn << ": " << d.transpose();
    EXPECT_NEAR(rest.holding.i2, -30.0 * P.r2 / P.kt2, 1e-12);
    EXPECT_NEAR(plantForces(P, rest.state, cart).right.force, 30.0, 1e-9);
  }
}

TEST(PreloadedRest, BadPreloadThrowsNamingIt) {
  try {
    preloadedRest(P, -3.0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("F2d"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(preloadedRest(P, std::nan("")), std::invalid_argument);
  Parameters<double> bad;
  bad.kt2 = 0.0;
  EXPECT_THROW(preloadedRest(bad, 30.0), std::invalid_argument);
}

TEST(Linearisation, TorqueModeJacobiansEqualCentralDifferences) {
  const auto rest = preloadedRest(P, 30.0);
  PlantState<double> s = rest.state;
  s += (PlantState<double>() << 0.05, -0.03, 4e-4, 1.2, -0.7, 0.03).finished();  // off rest
  const CartInput<double> cart{2e-4, 0.01, 0.5};
  const DriveCurrents<double> u{rest.holding.i1 + 0.3, rest.holding.i2 - 0.2};
  const auto lin = linearizeTorqueMode(P, s, cart, u);
  const auto fx = [&](const PlantState<double>& x) { return torqueModeRhs(P, x, cart, u); };
  expectJacobianNear(lin.A, centralDifferences<6>(fx, s, 1e-7), 1e-6);
  Eigen::Matrix<double, 5, 1> u0;
  u0 << cart.x, cart.dx, cart.f_tip, u.i1, u.i2;
  const auto fu = [&](const Eigen::Matrix<double, 5, 1>& v) {
    return torqueModeRhs(P, s, CartInput<double>{v[0], v[1], v[2]}, DriveCurrents<double>{v[3], v[4]});
  };
  expectJacobianNear(lin.B, centralDifferences<5>(fu, u0, 1e-7), 1e-6);
}

TEST(Linearisation, PositionModeJacobiansEqualCentralDifferences) {
  const auto rest = preloadedRest(P, 30.0);
  const TipState<double> s(3e-4, -0.02);
  const CartInput<double> cart{1e-4, 0.01, 0.0};
  const DriveMotion<double> d{rest.state[idx::phi1] + 0.01, 0.3, rest.state[idx::phi2] - 0.02, -0.1};
  const auto lin = linearizePositionMode(P, s, cart, d);
  const auto fx = [&](const TipState<double>& x) { return positionModeRhs(P, x, cart, d); };
  expectJacobianNear(lin.A, centralDifferences<2>(fx, s, 1e-7), 1e-6);
  Eigen::Matrix<double, 7, 1> u0;
  u0 << cart.x, cart.dx, cart.f_tip, d.phi1, d.dphi1, d.phi2, d.dphi2;
  const auto fu = [&](const Eigen::Matrix<double, 7, 1>& v) {
    return positionModeRhs(P, s, CartInput<double>{v[0], v[1], v[2]},
                           DriveMotion<double>{v[3], v[4], v[5], v[6]});
  };
  expectJacobianNear(lin.B, centralDifferences<7>(fu, u0, 1e-7), 1e-6);
}

TEST(Linearisation, BeamAloneIsTheSpringDamper) {
  const auto lin = linearizeBeamAlone(P, TipState<double>::Zero());
  EXPECT_DOUBLE_EQ(lin.A(1, 0), -P.k / P.m);
  EXPECT_DOUBLE_EQ(lin.A(1, 1), -P.b / P.m);
  EXPECT_DOUBLE_EQ(lin.B(1, 0), P.k / P.m);   // cart position
  EXPECT_DOUBLE_EQ(lin.B(1, 1), P.b / P.m);   // cart velocity
  EXPECT_DOUBLE_EQ(lin.B(1, 2), 1.0 / P.m);   // tip force
}

TEST(Linearisation, LockedCablesStiffenTheTipByTheCablesContribution) {
  const auto rest = preloadedRest(P, 30.0);
  const double phi1 = rest.state[idx::phi1], phi2 = rest.state[idx::phi2];
  const auto beam = linearizeBeamAlone(P, TipState<double>::Zero());
  const auto locked = linearizeLockedCables(P, TipState<double>::Zero(), phi1, phi2);
  const double K_cables = -P.m * (locked.A(1, 0) - beam.A(1, 0));
  // Second method: the taut-string stiffness of each cable, (kL cos^2 a + F sin^2 a) / L,
  // which neglects the pulley wrap (here 0.2 % of the total).
  double K_string = 0;
  for (Cable c : {Cable::left, Cable::right}) {
    const auto s = cableState(P, c, 0.0, 0.0, c == Cable::left ? phi1 : phi2, 0.0);
    K_string += (P.kL * s.cos_a * s.cos_a + s.force * s.sin_a * s.sin_a) / s.L;
  }
  EXPECT_NEAR(K_cables, K_string, 5e-3 * K_string);
  EXPECT_GT(K_cables, 10 * P.k);  // the frame is far stiffer than the quill
  // The eigenfrequency rises accordingly: w^2 = (k + K_cables)/m.
  const Eigen::Vector2cd ev = locked.A.eigenvalues();
  EXPECT_NEAR(std::abs(ev[0]), std::sqrt((P.k + K_cables) / P.m), 1e-6 * std::abs(ev[0]));
}

TEST(Plant, FloatAndAutoDiffInstantiationsAgreeWithDouble) {
  const auto rest = preloadedRest(P, 30.0);
  PlantState<double> s = rest.state;
  s[idx::xn] = 5e-4;
  s[idx::dxn] = 0.02;
  const CartInput<double> cart{1e-4, 0.0, 0.0};
  const PlantState<double> d = torqueModeRhs(P, s, cart, rest.holding);
  const PlantState<float> df = torqueModeRhs(P.cast<float>(), PlantState<float>(s.cast<float>()),
                                             CartInput<float>{1e-4f, 0.0f, 0.0f},
                                             DriveCurrents<float>{float(rest.holding.i1), float(rest.holding.i2)});
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(df[i], d[i], 2e-3 * d.cwiseAbs().maxCoeff()) << i;
  using AD = AutoDiff<6>;
  PlantState<AD> sa;
  for (int i = 0; i < 6; ++i) sa[i] = AD::variable(s[i], i);
  const auto da = torqueModeRhs(P.cast<AD>(), sa, CartInput<AD>{AD(1e-4), AD(0), AD(0)},
                                DriveCurrents<AD>{AD(rest.holding.i1), AD(rest.holding.i2)});
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(da[i].value(), d[i]);
}

TEST(Plant, TensionOnlyCableDoesNotPushTheTip) {
  Parameters<double> p;
  p.cable_law = CableLaw::tensionOnly;
  // Drives at zero: the cables are unstretched at x_n = 0; moving the tip right slackens
  // cable 2 (xi2 < 0) while cable 1 stretches.
  const auto f = plantForces(p, 1e-3, 0.0, DriveMotion<double>{}, noCart);
  EXPECT_EQ(f.right.force, 0.0);
  EXPECT_GT(f.left.force, 0.0);
  EXPECT_LT(f.right.xi, 0.0);
}
