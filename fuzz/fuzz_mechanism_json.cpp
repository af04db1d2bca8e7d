// libFuzzer target: parseMechanismJson (io/mechanism_json.hpp) on arbitrary text. Accepted
// input must give a valid mechanism with finite constants (a current limit may be
// infinite: none) that writeMechanismJson writes and parseMechanismJson reads back bit
// for bit.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cablestiff/io/mechanism_json.hpp"
#include "cablestiff/mechanism/parameter_table.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size) {
  using namespace cablestiff;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Mechanism<double> m;
  try {
    m = parseMechanismJson(text, "fuzz");
  } catch (const std::invalid_argument&) {
    return 0;
  }
  std::vector<double> values;
  forEachParameter(m, [&](const ParameterEntry& e, const double& v) {
    if (!(e.rule == ParameterRule::positiveOrInfinite && std::isinf(v))) fuzz::requireFinite(e.key.c_str(), v);
    values.push_back(v);
  });
  std::ostringstream os;
  writeMechanismJson(os, m);
  const Mechanism<double> back = parseMechanismJson(os.str(), "round trip");
  std::size_t k = 0;
  forEachParameter(back, [&](const ParameterEntry& e, const double& v) {
    if (k >= values.size()) fuzz::fail("round trip: more constants", static_cast<double>(k));
    fuzz::requireSameBits(e.key.c_str(), values[k++], v);
  });
  if (k != values.size()) fuzz::fail("round trip: fewer constants", static_cast<double>(k));
  if (back.name != m.name) fuzz::fail("round trip: name", 0);
  for (std::size_t i = 0; i < m.cables.size(); ++i)
    if (back.cables[i].winding != m.cables[i].winding || back.cables[i].law != m.cables[i].law)
      fuzz::fail("round trip: winding or law of cable", static_cast<double>(i + 1));
  return 0;
}
