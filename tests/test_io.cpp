// CSV and JSON: round trips, and malformed input named by its line.
#include <cablestiff/io/csv.hpp>
#include <cablestiff/io/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

using namespace cablestiff;

namespace {
template <class F>
std::string messageOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no exception";
}
}  // namespace

TEST(Csv, RoundTripIsExactAndColumnsAreFoundByName) {
  CsvTable t;
  t.add("t [s]", {0.0, 1e-3, 2e-3}).add("x_n [m]", {1.0 / 3, -2.5e-7, M_PI});
  std::stringstream ss;
  t.write(ss);
  const CsvTable r = CsvTable::read(ss, "mem");
  ASSERT_EQ(r.rows(), 3u);
  EXPECT_EQ(r.column("x_n"), t.column(1));  // bit-exact: 17 significant digits
  EXPECT_EQ(r.column("t [s]"), t.column(0));
  EXPECT_TRUE(r.has("x_n"));
  EXPECT_FALSE(r.has("x"));
  EXPECT_NE(messageOf([&] { r.column("phi1"); }).find("no column 'phi1'"), std::string::npos);
}

TEST(Csv, MalformedLinesAreNamed) {
  std::stringstream a("t [s],x [m]\n0,1\n0.001,1,2\n");
  EXPECT_NE(messageOf([&] { CsvTable::read(a, "rec.csv"); }).find("rec.csv:3: expected 2 fields, got 3"),
            std::string::npos);
  std::stringstream b("t [s],x [m]\n0,1\n0.001,abc\n");
  EXPECT_NE(messageOf([&] { CsvTable::read(b, "rec.csv"); }).find("rec.csv:3: field 2 ('x [m]') is not a finite number: 'abc'"),
            std::string::npos);
  std::stringstream c("t [s],x [m]\n0,nan\n");
  EXPECT_NE(messageOf([&] { CsvTable::read(c, "rec.csv"); }).find("rec.csv:2:"), std::string::npos);
  std::stringstream d("");
  EXPECT_NE(messageOf([&] { CsvTable::read(d, "rec.csv"); }).find("no header"), std::string::npos);
}

TEST(Json, ParametersRoundTripAndKeepDefaults) {
  Parameters<double> p;
  p.kL = 15000.5;
  p.kt2 = 0.1987654321;
  p.cable_law = CableLaw::tensionOnly;
  std::stringstream ss;
  ss << "{\"parameters\": ";
  writeParametersJson(ss, p);
  ss << ", \"note\": [1, true, null, \"x\"]}";
  const Parameters<double> q = parametersFromJson(parseJson(ss.str()));
  EXPECT_EQ(q.kL, p.kL);
  EXPECT_EQ(q.kt2, p.kt2);
  EXPECT_EQ(q.m, p.m);
  EXPECT_EQ(q.cable_law, CableLaw::tensionOnly);
  // A partial file keeps the defaults for what it leaves out.
  const Parameters<double> r = parametersFromJson(parseJson("{\"r1\": 0.012}"));
  EXPECT_EQ(r.r1, 0.012);
  EXPECT_EQ(r.kL, Parameters<double>{}.kL);
}

TEST(Json, BadFilesAreNamed) {
  EXPECT_NE(messageOf([] { parseJson("{\"m\": 1,\n \"k\" 2}", "p.json"); }).find("p.json:2:6: expected ':'"),
            std::string::npos);
  EXPECT_NE(messageOf([] { parametersFromJson(parseJson("{\"kl\": 1}"), "p.json"); }).find("unknown parameter 'kl'"),
            std::string::npos);
  EXPECT_NE(messageOf([] { parametersFromJson(parseJson("{\"m\": -1}"), "p.json"); }).find("parameter m"),
            std::string::npos);
  EXPECT_NE(messageOf([] { parametersFromJson(parseJson("{\"m\": \"heavy\"}"), "p.json"); }).find("must be a number"),
            std::string::npos);
  EXPECT_THROW(readParametersJson("/nonexistent/p.json"), std::runtime_error);
}
