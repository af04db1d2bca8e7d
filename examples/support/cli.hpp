#pragma once
// Minimal command-line handling shared by the examples: `--out DIR` (created if missing)
// and the example's own numeric options, each with its default.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

namespace examples {

struct Options {
  std::string out = "results";
  std::map<std::string, double> numbers;  ///< "--name" -> value
  double number(const std::string& name) const { return numbers.at(name); }
};

/// @param numbers the numeric options the example takes ("--name" -> default)
inline Options parseOptions(int argc, char** argv, const char* usage, std::map<std::string, double> numbers = {}) {
  Options o;
  o.numbers = std::move(numbers);
  const auto fail = [&](const std::string& why) {
    std::fprintf(stderr, "%s\n%s\n", why.c_str(), usage);
    std::exit(2);
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("%s\n", usage);
      std::exit(0);
    }
    const bool known = a == "--out" || o.numbers.count(a);
    if (!known) fail("unknown argument '" + a + "'");
    if (i + 1 >= argc) fail("'" + a + "' needs a value");
    const std::string v = argv[++i];
    if (a == "--out") {
      o.out = v;
      continue;
    }
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end != '\0' || !std::isfinite(x)) fail("'" + a + "' needs a finite number, got '" + v + "'");
    o.numbers[a] = x;
  }
  std::filesystem::create_directories(o.out);
  return o;
}

}  // namespace examples
