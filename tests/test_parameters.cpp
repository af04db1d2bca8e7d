// Parameters: the paper's values (eqs. 7-8), casting, and validation of bad input.
#include <cablestiff/parameters.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

using cablestiff::Parameters;

TEST(Parameters, DefaultsAreThePapersIdentifiedBeam) {
  const Parameters<double> p;
  // Paper eq. 7 prints k = 4604.75 N/m; eq. 8 prints m = 0.998 kg and b = 0.63 N s/m,
  // the roundings of the 0.997982 kg and 0.628412 N s/m that eqs. 7-8 give.
  EXPECT_NEAR(p.k, 4604.75, 0.005);
  EXPECT_NEAR(p.m, 0.997982, 5e-7);
  EXPECT_NEAR(p.b, 0.628412, 5e-7);
  // The undamped eigenfrequency the defaults imply is the paper's f_beam = 10.8109 Hz.
  EXPECT_NEAR(std::sqrt(p.k / p.m) / (2 * M_PI), 10.8109, 1e-9);
  EXPECT_NEAR(p.b / (2 * std::sqrt(p.k * p.m)), 4.635e-3, 1e-12);
  EXPECT_DOUBLE_EQ(p.kL, 16432);
  EXPECT_DOUBLE_EQ(p.bL, 131);
  EXPECT_NO_THROW(validate(p));
}

TEST(Parameters, CastKeepsValuesForFloatAndAutoDiff) {
  const Parameters<double> p;
  const auto pf = p.cast<float>();
  const auto pa = p.cast<cablestiff::AutoDiff<3>>();
  EXPECT_FLOAT_EQ(pf.k, static_cast<float>(p.k));
  EXPECT_DOUBLE_EQ(pa.I2.value(), p.I2);
  EXPECT_EQ(pa.I2.derivatives(), Eigen::Vector3d::Zero());
  EXPECT_NO_THROW(validate(pf));
  EXPECT_NO_THROW(validate(pa));
  // In its own scalar type, cast is the parameters themselves (no copy per rhs call).
  EXPECT_EQ(&p.cast<double>(), &p);
}

namespace {

// Expects validate() to throw std::invalid_argument whose message contains `needle`.
template <class Mutate>
void expectInvalid(Mutate mutate, const std::string& needle) {
  Parameters<double> p;
  mutate(p);
  try {
    validate(p);
    ADD_FAILURE() << "no exception for " << needle;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
        << "message '" << e.what() << "' does not contain '" << needle << "'";
  }
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

}  // namespace

TEST(Parameters, NonPositiveMassStiffnessInertiaRadiusAndConstantsThrowNamingThem) {
  expectInvalid([](auto& p) { p.m = -1.0; }, "parameter m (");
  expectInvalid([](auto& p) { p.m = 0.0; }, "got 0");
  expectInvalid([](auto& p) { p.k = 0.0; }, "parameter k (");
  expectInvalid([](auto& p) { p.kL = -5.0; }, "parameter kL (");
  expectInvalid([](auto& p) { p.bL = 0.0; }, "parameter bL (");
  expectInvalid([](auto& p) { p.I1 = 0.0; }, "parameter I1 (");
  expectInvalid([](auto& p) { p.I2 = -1e-4; }, "parameter I2 (");
  expectInvalid([](auto& p) { p.kt1 = 0.0; }, "parameter kt1 (");
  expectInvalid([](auto& p) { p.kt2 = -0.2; }, "parameter kt2 (");
  expectInvalid([](auto& p) { p.r = 0.0; }, "parameter r (");
  expectInvalid([](auto& p) { p.r1 = -0.02; }, "parameter r1 (drive 1 pulley radius [m]) must be > 0, got -0.02");
  expectInvalid([](auto& p) { p.r2 = 0.0; }, "parameter r2 (");
}

TEST(Parameters, NegativeDampingThrowsZeroIsAllowed) {
  expectInvalid([](auto& p) { p.b = -0.1; }, "parameter b (");
  expectInvalid([](auto& p) { p.bM1 = -0.1; }, "parameter bM1 (");
  expectInvalid([](auto& p) { p.bM2 = -1e-3; }, "parameter bM2 (");
  Parameters<double> p;
  p.b = p.bM1 = p.bM2 = 0.0;
  EXPECT_NO_THROW(validate(p));
}

TEST(Parameters, NonFiniteValuesThrowNamingThem) {
  expectInvalid([](auto& p) { p.k = kNaN; }, "parameter k (beam stiffness [N/m]) must be finite, got nan");
  expectInvalid([](auto& p) { p.bM1 = kInf; }, "parameter bM1 (");
  expectInvalid([](auto& p) { p.yn = kNaN; }, "parameter yn (");
  expectInvalid([](auto& p) { p.y1 = -kInf; }, "parameter y1 (");
}

TEST(Parameters, ImpossibleGeometryThrows) {
  // Tip at or beyond a drive.
  expectInvalid([](auto& p) { p.dx1 = 0.0; }, "parameter dx1 (");
  expectInvalid([](auto& p) { p.dx2 = -0.6; }, "parameter dx2 (");
  // L_i^2 <= 0: pulley radius difference larger than the drive's distance.
  expectInvalid([](auto& p) { p.r2 = 2.0; }, "impossible cable 2 geometry: L2^2");
  expectInvalid(
      [](auto& p) {
        p.dx1 = 0.01;
        p.y1 = p.yn;
        p.r1 = 0.02;
      },
      "impossible cable 1 geometry: L1^2");
}

TEST(Parameters, BeamFromStiffnessRefusesWhatIsNoBeamNamingIt) {
  const auto message = [](double k, double f, double zeta) {
    try {
      cablestiff::beamFromStiffness(k, f, zeta);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(-1.0, 10.0, 0.01), "cablestiff: parameter k (beam tip stiffness [N/m]) must be > 0, got -1");
  EXPECT_EQ(message(kNaN, 10.0, 0.01), "cablestiff: parameter k (beam tip stiffness [N/m]) must be finite, got nan");
  EXPECT_EQ(message(4600.0, 0.0, 0.01),
            "cablestiff: parameter f (beam undamped eigenfrequency [Hz]) must be > 0, got 0");
  EXPECT_EQ(message(4600.0, kInf, 0.01),
            "cablestiff: parameter f (beam undamped eigenfrequency [Hz]) must be finite, got inf");
  EXPECT_EQ(message(4600.0, 10.0, -1e-3), "cablestiff: parameter zeta (beam damping ratio [-]) must be >= 0, got -0.001");
  const cablestiff::BeamModel undamped = cablestiff::beamFromStiffness(4600.0, 10.0, 0.0);
  EXPECT_EQ(undamped.b, 0.0);
}

TEST(Parameters, BeamFromCantileverIsEqs7And8) {
  const auto beam = cablestiff::beamFromCantilever({});
  EXPECT_NEAR(beam.k, 3 * 70e9 * 1.88e-8 / std::pow(0.95, 3), 1e-9);
  const double w = 2 * M_PI * 10.8109;
  EXPECT_NEAR(beam.m, beam.k / (w * w), 1e-15);
  EXPECT_NEAR(beam.b, 2 * 4.635e-3 * w * beam.m, 1e-15);
}
