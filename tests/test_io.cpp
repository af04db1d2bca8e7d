// CSV and JSON: round trips, and malformed input named by its line.
#include <cablestiff/io/csv.hpp>
#include <cablestiff/io/json.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "support/error_message.hpp"

using namespace cablestiff;

TEST(Csv, RoundTripIsExactAndColumnsAreFoundByName) {
  Series t;
  t.add("t [s]", {0.0, 1e-3, 2e-3}).add("x_n [m]", {1.0 / 3, -2.5e-7, M_PI});
  std::stringstream ss;
  writeCsv(t, ss);
  const Series r = readCsv(ss, "mem");
  ASSERT_EQ(r.rows(), 3u);
  EXPECT_EQ(r.column("x_n"), t.column(1));  // bit-exact: 17 significant digits
  EXPECT_EQ(r.column("t [s]"), t.column(0));
  EXPECT_TRUE(r.has("x_n"));
  EXPECT_FALSE(r.has("x"));
  EXPECT_NE(messageOf([&] { r.column("phi1"); }).find("no column 'phi1'"), std::string::npos);
}

// Subnormal numbers were written but not read back (strtod's ERANGE); a name with a comma
// was written unquoted and split on reading.
TEST(Csv, RoundTripIsExactForSubnormalsAndQuotedNames) {
  Series t;
  const std::vector<double> tiny = {1e-310, -4.9406564584124654e-324, 2.2250738585072014e-308, 0.0};
  t.add("tiny [m]", tiny).add("F1, F2 [N]", {1, 2, 3, 4}).add("say \"hi\"", {5, 6, 7, 8});
  std::stringstream ss;
  writeCsv(t, ss);
  EXPECT_EQ(ss.str().substr(0, ss.str().find('\n')), "tiny [m],\"F1, F2 [N]\",\"say \"\"hi\"\"\"");
  const Series r = readCsv(ss, "mem");
  ASSERT_EQ(r.names(), t.names());
  for (std::size_t i = 0; i < tiny.size(); ++i)
    EXPECT_EQ(r.column(0)[i], tiny[i]) << i;  // bit-exact
  EXPECT_EQ(r.column("F1, F2"), t.column(1));
  // A name with spaces at its ends is quoted, or reading would trim them (found by
  // fuzz/fuzz_csv: the header '" ",x' read back with an empty name).
  std::stringstream spaced("\" \",x\n1,2\n");
  const Series s = readCsv(spaced, "s.csv");
  ASSERT_EQ(s.names(), (std::vector<std::string>{" ", "x"}));
  std::stringstream again;
  writeCsv(s, again);
  EXPECT_EQ(again.str().substr(0, again.str().find('\n')), "\" \",x");
  EXPECT_EQ(readCsv(again, "again").names(), s.names());
  // What cannot be read back is refused when it is added.
  EXPECT_NE(messageOf([] { Series().add("", {1.0}); }).find("must be non-empty and on one line"),
            std::string::npos);
  EXPECT_NE(messageOf([] { Series().add("a\nb", {1.0}); }).find("on one line"),
            std::string::npos);
  std::stringstream open_quote("\"x [m],y\n1,2\n");
  EXPECT_NE(messageOf([&] {
              readCsv(open_quote, "q.csv");
            }).find("q.csv:1: unterminated quoted column name"),
            std::string::npos);
  std::stringstream overflow("x\n1e400\n");
  EXPECT_NE(messageOf([&] {
              readCsv(overflow, "o.csv");
            }).find("o.csv:2: field 1 ('x') is not a finite number or nan: '1e400'"),
            std::string::npos);
  std::stringstream infinite("x\ninf\n");
  EXPECT_THROW(readCsv(infinite, "i.csv"), std::invalid_argument);
}

// A run's series has NaN where it has no value (here the currents of ideal servos); what
// writeCsv writes of it reads back, NaN as NaN.
TEST(Csv, NanIsAValueTheSeriesDoesNotHaveAndReadsBack) {
  Series t;
  t.add("i1 [A]", {1.5, std::nan(""), -std::nan("")});
  std::stringstream ss;
  writeCsv(t, ss);
  const Series r = readCsv(ss, "mem");
  EXPECT_EQ(r["i1"][0], 1.5);
  EXPECT_TRUE(std::isnan(r["i1"][1]));
  EXPECT_TRUE(std::isnan(r["i1"][2]));
}

TEST(Csv, MalformedLinesAreNamed) {
  std::stringstream a("t [s],x [m]\n0,1\n0.001,1,2\n");
  EXPECT_NE(messageOf([&] { readCsv(a, "rec.csv"); }).find("rec.csv:3: expected 2 fields, got 3"),
            std::string::npos);
  std::stringstream b("t [s],x [m]\n0,1\n0.001,abc\n");
  EXPECT_NE(messageOf([&] { readCsv(b, "rec.csv"); }).find("rec.csv:3: field 2 ('x [m]') is not a finite number or nan: 'abc'"),
            std::string::npos);
  std::stringstream c("t [s],x [m]\n0,-inf\n");
  EXPECT_NE(messageOf([&] { readCsv(c, "rec.csv"); }).find("rec.csv:2:"), std::string::npos);
  std::stringstream d("");
  EXPECT_NE(messageOf([&] { readCsv(d, "rec.csv"); }).find("no header"), std::string::npos);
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
  const Parameters<double> q = parseParametersJson(ss.str());
  EXPECT_EQ(q.kL, p.kL);
  EXPECT_EQ(q.kt2, p.kt2);
  EXPECT_EQ(q.m, p.m);
  EXPECT_EQ(q.cable_law, CableLaw::tensionOnly);
  // A partial file keeps the defaults for what it leaves out.
  const Parameters<double> r = parseParametersJson("{\"r1\": 0.012}");
  EXPECT_EQ(r.r1, 0.012);
  EXPECT_EQ(r.kL, Parameters<double>{}.kL);
}

TEST(Json, BadFilesAreNamed) {
  // Line 2, column 6 is the '2' where the ':' belongs.
  const std::string missing_colon =
      messageOf([] { parseParametersJson("{\"m\": 1,\n \"k\" 2}", "p.json"); });
  EXPECT_NE(missing_colon.find("p.json:2:6: "), std::string::npos) << missing_colon;
  EXPECT_NE(missing_colon.find("expected ':'"), std::string::npos) << missing_colon;
  EXPECT_NE(messageOf([] {
              parseParametersJson("{\"kl\": 1}", "p.json");
            }).find("unknown parameter 'kl'"),
            std::string::npos);
  EXPECT_NE(messageOf([] { parseParametersJson("{\"m\": -1}", "p.json"); }).find("parameter m"),
            std::string::npos);
  EXPECT_NE(messageOf([] {
              parseParametersJson("{\"m\": \"heavy\"}", "p.json");
            }).find("must be a number"),
            std::string::npos);
  EXPECT_NE(messageOf([] {
              parseParametersJson("{\"m\": 1, \"m\": 2}", "p.json");
            }).find("key 'm' appears twice"),
            std::string::npos);
  EXPECT_NE(messageOf([] {
              parseParametersJson("{\"m\": 1e400}", "p.json");
            }).find("p.json: number overflow parsing '1e400'"),
            std::string::npos);
  EXPECT_NE(
      messageOf([] { parseParametersJson("[1, 2]", "p.json"); }).find("must be a JSON object"),
      std::string::npos);
  EXPECT_THROW(readParametersJson("/nonexistent/p.json"), std::runtime_error);
}

// A deeply nested file (the crash of the hand-written reader: 8 000 '[' overflowed the
// stack under AddressSanitizer, 28 000 a plain build) is an error naming where it ends.
TEST(Json, DeepNestingIsAnErrorNotACrash) {
  for (std::size_t depth : {8000u, 100000u, 1000000u}) {
    const std::string open = "{\"parameters\": {\"m\": 2}, \"note\": " + std::string(depth, '[');
    const std::string m = messageOf([&] { parseParametersJson(open, "deep.json"); });
    // The end of the input, one column after the last '['.
    EXPECT_NE(m.find("deep.json:1:" + std::to_string(open.size() + 1) + ": "), std::string::npos)
        << m;
    EXPECT_NE(m.find("unexpected end of input"), std::string::npos) << m;
    // Closed, it parses (and is destroyed) like any other value.
    EXPECT_EQ(parseParametersJson(open + std::string(depth, ']') + "}", "deep.json").m, 2.0);
  }
}
