#pragma once
// Minimal command-line handling shared by the examples: `--out DIR` (created if missing),
// `--params FILE` (a stand's parameters, e.g. the JSON `identify` writes; default: the
// paper's) and the example's own numeric options, each with its default.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include <cablestiff/io/json.hpp>

namespace examples {

struct Options {
  std::string out = "results";
  cablestiff::Parameters<double> params{};  ///< the stand: --params FILE, or the paper's
  std::map<std::string, double> numbers;  ///< "--name" -> value
  std::map<std::string, std::string> texts;  ///< "--name" -> value (file names)
  double number(const std::string& name) const { return numbers.at(name); }
  const std::string& text(const std::string& name) const { return texts.at(name); }
};

/// @param numbers the numeric options the example takes ("--name" -> default)
/// @param texts   its other options ("--name" -> default)
inline Options parseOptions(int argc, char** argv, const char* usage, std::map<std::string, double> numbers = {},
                            std::map<std::string, std::string> texts = {}) {
  Options o;
  o.numbers = std::move(numbers);
  o.texts = std::move(texts);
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
    const bool known = a == "--out" || a == "--params" || o.numbers.count(a) || o.texts.count(a);
    if (!known) fail("unknown argument '" + a + "'");
    if (i + 1 >= argc) fail("'" + a + "' needs a value");
    const std::string v = argv[++i];
    if (a == "--out") {
      o.out = v;
      continue;
    }
    if (o.texts.count(a)) {
      o.texts[a] = v;
      continue;
    }
    if (a == "--params") {
      try {
        o.params = cablestiff::readParametersJson(v);
      } catch (const std::exception& e) {
        fail(e.what());
      }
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
