// Cable kinematics and forces (docs/model.md): time derivatives against finite
// differences, the corrected wrap term by automatic differentiation, float and AD scalars.
#include <cablestiff/cable.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using cablestiff::AutoDiff;
using cablestiff::Cable;
using cablestiff::CableState;
using cablestiff::Parameters;

namespace {

// A moving tip and drives: x_n(t), phi1(t), phi2(t) and their rates.
struct Motion {
  double xn(double t) const { return 0.004 * std::sin(2 * M_PI * 3 * t) + 0.01 * t; }
  double dxn(double t) const { return 0.004 * 2 * M_PI * 3 * std::cos(2 * M_PI * 3 * t) + 0.01; }
  double phi(double t) const { return 0.3 * std::sin(2 * M_PI * 1.7 * t) - 0.1; }
  double dphi(double t) const { return 0.3 * 2 * M_PI * 1.7 * std::cos(2 * M_PI * 1.7 * t); }
};

CableState<double> stateAt(const Parameters<double>& p, Cable c, double t) {
  const Motion m;
  return cablestiff::cableState(p, c, m.xn(t), m.dxn(t), m.phi(t), m.dphi(t));
}

void expectRelNear(double expected, double actual, double rel, const char* what) {
  EXPECT_LE(std::abs(expected - actual), rel * std::abs(expected))
      << what << ": expected " << expected << ", got " << actual;
}

}  // namespace

TEST(CableKinematics, RatesEqualFiniteDifferencesAlongAMotion) {
  const Parameters<double> p;
  const double h = 1e-5;
  for (Cable c : {Cable::left, Cable::right}) {
    for (double t : {0.013, 0.11, 0.29, 0.47}) {
      const auto s = stateAt(p, c, t);
      const auto sp = stateAt(p, c, t + h);
      const auto sm = stateAt(p, c, t - h);
      expectRelNear((sp.L - sm.L) / (2 * h), s.dL, 1e-7, "L'");
      const Motion m;
      const double ap = cablestiff::cableGeometry(p, c, m.xn(t + h)).a;
      const double am = cablestiff::cableGeometry(p, c, m.xn(t - h)).a;
      expectRelNear((ap - am) / (2 * h), s.da, 1e-7, "a'");
      expectRelNear((sp.xi - sm.xi) / (2 * h), s.dxi, 1e-7, "xi'");
      expectRelNear((sp.chi - sm.chi) / (2 * h), s.dchi, 1e-7, "chi'");
    }
  }
}

TEST(CableKinematics, WrapTermMakesStretchGradientEqualCosine) {
  // With (r_i - r), d xi_1/d x_n = cos a1 and d xi_2/d x_n = -cos a2 exactly.
  const Parameters<double> p;
  const auto pa = p.cast<AutoDiff<1>>();
  for (double xn : {-0.05, -0.001, 0.0, 0.002, 0.08}) {
    const AutoDiff<1> x = AutoDiff<1>::variable(xn, 0), zero(0.0), phi(0.2);
    const auto c1 = cablestiff::cableState(pa, Cable::left, x, zero, phi, zero);
    const auto c2 = cablestiff::cableState(pa, Cable::right, x, zero, phi, zero);
    // cos a from the angle itself (atan of eq. 4), not from the algebraic direction.
    EXPECT_NEAR(c1.xi.derivatives()[0], std::cos(cablestiff::cableGeometry(p, Cable::left, xn).a), 1e-12)
        << "x_n = " << xn;
    EXPECT_NEAR(c2.xi.derivatives()[0], -std::cos(cablestiff::cableGeometry(p, Cable::right, xn).a), 1e-12)
        << "x_n = " << xn;
  }
}

TEST(CableKinematics, AlgebraicDirectionEqualsTheTrigonometricAngle) {
  // cableState's (cos a, sin a) come without trigonometry; cableGeometry's angle from atan2.
  const Parameters<double> p;
  for (Cable c : {Cable::left, Cable::right})
    for (double xn : {-0.3, -0.02, 0.0, 0.004, 0.25}) {
      const double a = cablestiff::cableGeometry(p, c, xn).a;
      const double ref = std::atan(0.15 / (c == Cable::left ? 0.6 + xn : 0.6 - xn));
      const auto s = cablestiff::cableState(p, c, xn, 0.0, 0.0, 0.0);
      EXPECT_NEAR(a - ref, std::atan(0.005 / s.L), 1e-15) << "x_n = " << xn;  // eq. 4
      EXPECT_NEAR(s.cos_a, std::cos(a), 1e-15) << "x_n = " << xn;
      EXPECT_NEAR(s.sin_a, std::sin(a), 1e-15) << "x_n = " << xn;
    }
}

TEST(CableKinematics, RestGeometryMatchesEquation4) {
  const Parameters<double> p;
  const auto g1 = cablestiff::cableGeometry(p, Cable::left, 0.0);
  const double L1 = std::sqrt(0.6 * 0.6 + 0.15 * 0.15 - 0.005 * 0.005);
  EXPECT_NEAR(g1.L, L1, 1e-15);
  EXPECT_NEAR(g1.a, std::atan(0.15 / 0.6) + std::atan(0.005 / L1), 1e-15);
  const auto s = cablestiff::cableState(p, Cable::right, 0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(s.xi, 0.0);  // unstretched at x_n = 0, phi = 0
  EXPECT_EQ(s.force, 0.0);
}

TEST(CableKinematics, FloatAndAutoDiffAgreeWithDouble) {
  const Parameters<double> p;
  const auto d = cablestiff::cableState(p, Cable::left, 0.003, 0.02, -0.4, 1.5);
  const auto f = cablestiff::cableState(p.cast<float>(), Cable::left, 0.003f, 0.02f, -0.4f, 1.5f);
  using AD = AutoDiff<2>;
  const auto a = cablestiff::cableState(p.cast<AD>(), Cable::left, AD::variable(0.003, 0), AD(0.02),
                                        AD::variable(-0.4, 1), AD(1.5));
  EXPECT_NEAR(f.force, d.force, 1e-4 * std::abs(d.force));
  EXPECT_NEAR(f.cos_a, d.cos_a, 1e-6);
  EXPECT_NEAR(f.sin_a, d.sin_a, 1e-6);
  EXPECT_DOUBLE_EQ(a.force.value(), d.force);
  // dF1/dphi1 = kL r1 / L1 at zero rates.
  EXPECT_NEAR(a.force.derivatives()[1], p.kL * p.r1 / d.L, 1e-9);
}

TEST(CableForces, TensionOnlyLawNeverPushes) {
  Parameters<double> p;
  const double L = 0.6;
  EXPECT_NEAR(cablestiff::cableForce(p, L, -1e-3, 0.0), -p.kL * 1e-3 / L, 1e-12);
  p.cable_law = cablestiff::CableLaw::tensionOnly;
  EXPECT_EQ(cablestiff::cableForce(p, L, -1e-3, 0.0), 0.0);
  EXPECT_NEAR(cablestiff::cableForce(p, L, 1e-3, 1e-4), (p.kL * 1e-3 + p.bL * 1e-4) / L, 1e-12);
}

TEST(CableForces, BeamSpringDamperAndDriveTorque) {
  const Parameters<double> p;
  EXPECT_NEAR(cablestiff::beamForce(p, 1e-3, 0.2, 4e-4, 0.05),
              p.k * 6e-4 + p.b * 0.15, 1e-12);
  EXPECT_DOUBLE_EQ(cablestiff::driveTorque(p, Cable::left, 2.0), 0.30);
  EXPECT_DOUBLE_EQ(cablestiff::driveTorque(p, Cable::right, 2.0), 0.40);
}

TEST(CableKinematics, TipBeyondADriveThrowsNamingThePosition) {
  const Parameters<double> p;
  try {
    cablestiff::cableGeometry(p, Cable::left, -0.7);
    FAIL() << "no exception";
  } catch (const std::domain_error& e) {
    EXPECT_NE(std::string(e.what()).find("cable 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("x_n = -0.7"), std::string::npos) << e.what();
  }
  EXPECT_THROW(cablestiff::cableGeometry(p, Cable::right, 0.6), std::domain_error);
}
