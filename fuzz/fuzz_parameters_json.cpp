// libFuzzer target: parseParametersJson (io/json.hpp) on arbitrary text. Accepted input
// must give valid, finite parameters that writeParametersJson writes and
// parseParametersJson reads back bit for bit.

#include <sstream>
#include <stdexcept>
#include <string>

#include "cablestiff/io/json.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size) {
  using namespace cablestiff;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Parameters<double> p;
  try {
    p = parseParametersJson(text, "fuzz");
  } catch (const std::invalid_argument&) {
    return 0;
  }
  for (const auto& [name, member] : detail::parameterFields()) fuzz::requireFinite(name, p.*member);
  std::ostringstream os;
  writeParametersJson(os, p);
  const Parameters<double> back = parseParametersJson(os.str(), "round trip");
  for (const auto& [name, member] : detail::parameterFields())
    fuzz::requireSameBits(name, p.*member, back.*member);
  if (back.cable_law != p.cable_law) fuzz::fail("cable_law round trip", 0);
  return 0;
}
