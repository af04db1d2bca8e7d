// The automatic-differentiation jet against derivatives worked out by hand, nested jets
// against second derivatives, and jets inside Eigen matrices.
#include <cablestiff/scalar.hpp>

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Dense>

using cablestiff::Jet;

namespace {
using J2 = Jet<double, 2>;
}

TEST(Jet, ArithmeticFollowsTheProductAndQuotientRules) {
  const J2 x = J2::variable(1.3, 0), y = J2::variable(-0.7, 1);
  const J2 f = (x * y + 2.0) / (x - y) - 3 * x + y / 4.0 - 1.0 / y;
  // f = (x y + 2) / (x - y) - 3 x + y / 4 - 1 / y
  const double X = 1.3, Y = -0.7, D = X - Y;
  EXPECT_DOUBLE_EQ(f.value(), (X * Y + 2) / D - 3 * X + Y / 4 - 1 / Y);
  EXPECT_NEAR(f.derivatives()[0], (Y * D - (X * Y + 2)) / (D * D) - 3, 1e-14);
  EXPECT_NEAR(f.derivatives()[1], (X * D + (X * Y + 2)) / (D * D) + 0.25 + 1 / (Y * Y), 1e-14);
}

TEST(Jet, ElementaryFunctionsHaveTheirDerivatives) {
  const double a = 0.37, b = -1.9;
  const J2 x = J2::variable(a, 0), y = J2::variable(b, 1);
  EXPECT_NEAR(sqrt(x).derivatives()[0], 0.5 / std::sqrt(a), 1e-15);
  EXPECT_NEAR(sin(x).derivatives()[0], std::cos(a), 1e-15);
  EXPECT_NEAR(cos(x).derivatives()[0], -std::sin(a), 1e-15);
  EXPECT_NEAR(exp(x).derivatives()[0], std::exp(a), 1e-15);
  EXPECT_NEAR(log(x).derivatives()[0], 1 / a, 1e-15);
  EXPECT_NEAR(atan(y).derivatives()[1], 1 / (1 + b * b), 1e-15);
  EXPECT_NEAR(tanh(y).derivatives()[1], 1 / (std::cosh(b) * std::cosh(b)), 1e-15);
  EXPECT_DOUBLE_EQ(tanh(y).value(), std::tanh(b));
  EXPECT_DOUBLE_EQ(abs(y).value(), -b);
  EXPECT_DOUBLE_EQ(abs(y).derivatives()[1], -1.0);
  // atan2 in all four quadrants, against central differences of std::atan2.
  for (const auto& p : {std::pair{0.4, 0.9}, std::pair{0.4, -0.9}, std::pair{-0.4, -0.9}, std::pair{-0.4, 0.9}}) {
    const J2 g = atan2(J2::variable(p.first, 0), J2::variable(p.second, 1));
    const double h = 1e-6;
    EXPECT_DOUBLE_EQ(g.value(), std::atan2(p.first, p.second));
    EXPECT_NEAR(g.derivatives()[0], (std::atan2(p.first + h, p.second) - std::atan2(p.first - h, p.second)) / (2 * h),
                1e-9);
    EXPECT_NEAR(g.derivatives()[1], (std::atan2(p.first, p.second + h) - std::atan2(p.first, p.second - h)) / (2 * h),
                1e-9);
  }
  EXPECT_NEAR(atan2(0.5, J2::variable(2.0, 1)).derivatives()[1], -0.5 / 4.25, 1e-15);
}

TEST(Jet, NestedJetsGiveSecondDerivatives) {
  // f(x) = sin(x) sqrt(x): the inner jet differentiates in x, the outer along x' = 1.
  using Inner = Jet<double, 1>;
  using Outer = Jet<Inner, 1>;
  const double a = 0.8;
  const Outer x(Inner::variable(a, 0), Outer::Derivatives::Constant(Inner(1.0)));
  const Outer f = sin(x) * sqrt(x) + 2.0 * x;
  const double f1 = std::cos(a) * std::sqrt(a) + std::sin(a) * 0.5 / std::sqrt(a) + 2;
  const double f2 = -std::sin(a) * std::sqrt(a) + std::cos(a) / std::sqrt(a) - 0.25 * std::sin(a) / std::pow(a, 1.5);
  EXPECT_NEAR(f.value().derivatives()[0], f1, 1e-14);
  EXPECT_NEAR(f.derivatives()[0].value(), f1, 1e-14);
  EXPECT_NEAR(f.derivatives()[0].derivatives()[0], f2, 1e-14);
  EXPECT_DOUBLE_EQ(cablestiff::value(f), std::sin(a) * std::sqrt(a) + 2 * a);
}

TEST(Jet, WorksInsideEigenMatrices) {
  Eigen::Matrix<J2, 2, 2> A;
  A << J2::variable(2.0, 0), J2(1.0), J2(0.5), J2::variable(3.0, 1);
  const Eigen::Matrix<J2, 2, 1> v = A * Eigen::Vector2d(1.0, -2.0).cast<J2>();
  // v = (a - 2, 0.5 - 2 d): dv0/da = 1, dv1/dd = -2.
  EXPECT_DOUBLE_EQ(v[0].value(), 0.0);
  EXPECT_DOUBLE_EQ(v[0].derivatives()[0], 1.0);
  EXPECT_DOUBLE_EQ(v[1].derivatives()[1], -2.0);
  // det A = a d - 0.5 through Eigen's own determinant.
  const J2 det = A.determinant();
  EXPECT_DOUBLE_EQ(det.value(), 5.5);
  EXPECT_DOUBLE_EQ(det.derivatives()[0], 3.0);
  EXPECT_DOUBLE_EQ(det.derivatives()[1], 2.0);
  EXPECT_TRUE(cablestiff::allFinite(A));
}
