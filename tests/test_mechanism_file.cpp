// The parameter table of a mechanism (mechanism/parameter_table.hpp) and the mechanism
// file that reads and writes through it (io/mechanism_json.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cablestiff/io/mechanism_json.hpp"
#include "cablestiff/mechanism/parameter_table.hpp"
#include "cablestiff/mechanism/presets.hpp"
#include "support/error_message.hpp"

namespace cs = cablestiff;

namespace {

// Every constant, name, winding and law of two descriptions, bit for bit.
void expectSameMechanism(const cs::Mechanism<double>& a, const cs::Mechanism<double>& b) {
  ASSERT_EQ(cs::parameterKeys(a), cs::parameterKeys(b));
  EXPECT_EQ(a.name, b.name);
  for (const std::string& key : cs::parameterKeys(a)) {
    const double x = cs::parameter(a, key), y = cs::parameter(b, key);
    EXPECT_EQ(std::memcmp(&x, &y, sizeof x), 0) << key << ": " << x << " against " << y;
  }
  for (std::size_t j = 0; j < a.directions.size(); ++j) EXPECT_EQ(a.directions[j].name, b.directions[j].name);
  for (std::size_t i = 0; i < a.cables.size(); ++i) {
    EXPECT_EQ(a.cables[i].winding, b.cables[i].winding);
    EXPECT_EQ(a.cables[i].law, b.cables[i].law);
  }
}

std::string fileOf(const cs::Mechanism<double>& m) {
  std::ostringstream os;
  cs::writeMechanismJson(os, m);
  return os.str();
}

// The table has every constant once: 4 of the tip, per direction 3 + 4 M, per cable 9,
// per drive 6.
TEST(MechanismParameters, TheTableCountsEveryConstant) {
  const cs::Mechanism<double> quill = cs::quill4(), cantilever = cs::paperStandModal(3);
  EXPECT_EQ(cs::parameterKeys(quill).size(), 4u + 2 * (3 + 4) + 4 * 9 + 4 * 6);
  EXPECT_EQ(cs::parameterKeys(cantilever).size(), 4u + (3 + 4 * 3) + 2 * 9 + 2 * 6);
  EXPECT_DOUBLE_EQ(cs::parameter(quill, "cable3.anchor.z"), -0.6);
  EXPECT_DOUBLE_EQ(cs::parameter(cantilever, "x.mode2.stiffness"), cantilever.directions[0].modes[1].stiffness);
  cs::Mechanism<double> m = quill;
  cs::setParameter(m, "drive4.current_limit", 12.0);
  EXPECT_EQ(m.drives[3].current_limit, 12.0);
  EXPECT_NE(messageOf([&] { cs::setParameter(m, "cable5.kL", 1.0); }).find("has no parameter 'cable5.kL'"),
            std::string::npos);
}

// validate() checks each constant against its rule in the table, naming part and value.
TEST(MechanismParameters, ValidationNamesTheConstant) {
  cs::Mechanism<double> m = cs::quill4();
  m.drives[2].coulomb_velocity = 0;
  EXPECT_NE(messageOf([&] { cs::validate(m); })
                .find("mechanism 'four-cable quill': drive 3 Coulomb smoothing velocity [rad/s] must be > 0, got 0"),
            std::string::npos)
      << messageOf([&] { cs::validate(m); });
  m = cs::paperStandModal(2);
  m.directions[0].modes[1].damping = -1;
  EXPECT_NE(messageOf([&] { cs::validate(m); }).find("mode q_x2 modal damping [N s/m] must be >= 0, got -1"),
            std::string::npos);
}

// A Monte Carlo sample varies only what it names, by 1 + delta u with u uniform in
// [-1, 1): over 4000 samples the factor's mean is 1 and its spread delta / sqrt(3), within
// their sampling error; a seed gives the same samples.
TEST(MechanismParameters, PerturbedMechanismSamplesTheNamedConstants) {
  const cs::Mechanism<double> base = cs::quill4();
  std::mt19937_64 rng(7), again(7);
  const int n = 4000;
  const double delta = 0.05, sd_exact = delta / std::sqrt(3.0);
  double sum = 0, sum2 = 0, lo = 1, hi = 1;
  for (int k = 0; k < n; ++k) {
    const cs::Mechanism<double> s = cs::perturbedMechanism(base, {{"cable2.kL", delta}, {"drive1.inertia", 0.02}}, rng);
    const double f = s.cables[1].kL / base.cables[1].kL;
    sum += f - 1, sum2 += (f - 1) * (f - 1), lo = std::min(lo, f), hi = std::max(hi, f);
    EXPECT_EQ(s.cables[0].kL, base.cables[0].kL);
    EXPECT_EQ(s.drives[1].inertia, base.drives[1].inertia);
    EXPECT_EQ(s.drives[0].inertia, cs::perturbedMechanism(base, {{"cable2.kL", delta}, {"drive1.inertia", 0.02}}, again)
                                       .drives[0].inertia);
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  std::printf("perturbed kL: mean factor %.5f, spread %.5f (delta / sqrt 3 = %.5f), range %.4f..%.4f\n", 1 + mean, sd,
              sd_exact, lo, hi);
  EXPECT_LT(std::abs(mean), 3 * sd_exact / std::sqrt(n));  // 3 standard errors
  // The standard error of a uniform variable's spread: sd sqrt(0.8 / n) (kurtosis 9/5).
  EXPECT_LT(std::abs(sd - sd_exact), 3 * sd_exact * std::sqrt(0.8 / n));
  EXPECT_GE(lo, 1 - delta);
  EXPECT_LT(hi, 1 + delta);
  EXPECT_NE(messageOf([&] { cs::perturbedMechanism(base, {{"cable1.kL", -0.1}}, rng); })
                .find("deviation of 'cable1.kL' must be in [0, 1)"),
            std::string::npos);
}

// Every preset, and one with Coulomb friction, a current limit, a plane axis and a
// tension-only cable, comes back from its file bit for bit.
TEST(MechanismFile, RoundTripsEveryPreset) {
  cs::Mechanism<double> special = cs::quill4();
  special.name = "quill with \"friction\"";
  special.drives[1].coulomb = 0.02;
  special.drives[1].current_limit = 8.5;
  special.cables[3].law = cs::CableLaw::tensionOnly;
  special.cables[2].plane_axis = Eigen::Vector3d(0, 0, 1);
  special.directions[1].modes = cs::cantileverModes(cs::CantileverData{}, 2);
  special.directions[0].modes = cs::cantileverModes(cs::CantileverData{}, 2);
  for (const cs::Mechanism<double>& m : {cs::paperStand(), cs::paperStandModal(3), cs::quill4(), special})
    expectSameMechanism(m, cs::parseMechanismJson(fileOf(m), m.name));
}

// A file written by hand: the paper's stand, optional keys left out.
TEST(MechanismFile, AHandWrittenStandIsThePreset) {
  const cs::Parameters<double> p;
  std::ostringstream os;
  os.precision(17);
  os << R"({"mechanism": {"name": "paper stand", "tip": {"rest": [0, 0.95, 0], "radius": 0.005},
  "directions": [{"name": "x", "axis": [1, 0, 0],
                  "modes": [{"mass": )" << p.m << R"(, "stiffness": )" << p.k << R"(, "damping": )" << p.b
     << R"(, "participation": )" << p.m << R"(}]}],
  "cables": [{"anchor": [-0.6, 0.8, 0], "radius": 0.01},
             {"anchor": [0.6, 0.8, 0], "radius": 0.01, "winding": -1, "law": "bilateral"}],
  "drives": [{"inertia": 7.98e-4, "torque_constant": 0.15, "damping": 0.035},
             {"inertia": 8.74e-4, "torque_constant": 0.20, "damping": 0.005}]}})";
  expectSameMechanism(cs::paperStand(p), cs::parseMechanismJson(os.str(), "stand.json"));
}

// Bad files: the error names the key (a syntax error: line and column).
TEST(MechanismFile, BadFilesNameTheKey) {
  const std::string good = fileOf(cs::paperStand());
  const auto replaced = [&](const std::string& what, const std::string& with) {
    std::string s = good;
    const std::size_t at = s.find(what);
    EXPECT_NE(at, std::string::npos) << what;
    return s.replace(at, what.size(), with);
  };
  const auto expectError = [](const std::string& text, const std::string& part) {
    const std::string got = messageOf([&] { cs::parseMechanismJson(text, "m.json"); });
    EXPECT_NE(got.find(part), std::string::npos) << got;
  };
  expectError(replaced("\"inertia\"", "\"inertia_\""), "m.json: 'drive1.inertia' (/drives/0/inertia) is missing");
  expectError(replaced("\"kL\"", "\"kl\""), "m.json: unknown key '/cables/0/kl'");  // kL has a default
  expectError(replaced("\"radius\": 0.01", "\"radius\": \"0.01\""), "'cable1.radius' (/cables/0/radius) must be a number");
  expectError(replaced("\"law\": \"bilateral\"", "\"law\": \"slack\""), "'/cables/0/law' must be \"bilateral\" or");
  expectError(replaced("\"kL\": 16432.0", "\"kL\": -1"), "m.json: mechanism 'paper stand': cable 1 stiffness kL [N] must be > 0, got -1");
  expectError(replaced("\"winding\": 1", "\"winding\": 2"), "cable 1 winding must be +1 or -1, got 2");
  expectError(replaced("\"winding\": 1", "\"winding\": 1.5"), "'/cables/0/winding' must be 1 or -1");
  expectError(replaced("\"name\": \"paper stand\"", "\"name\": \"a\", \"name\": \"b\""), "key 'name' appears twice");
  expectError("{\"mechanism\": {\"name\": \"x\",\n  \"tip\": {\"radius\": 0.005,}}}", "m.json:2:27: syntax error");
  expectError("{\"mechanism\": [1, 2]}", "a mechanism must be a JSON object");
  expectError("{\"mechanism\": {\"directions\": 3}}", "'/directions' must be an array");
  expectError(replaced("\"axis\": [\n", "\"axis\": [\n 0,\n"), "unknown key '/directions/0/axis/3'");
}

}  // namespace
