#pragma once
// The examples' command lines (CLI11, Debian libcli11-dev): `--out DIR` (created if
// missing), `--params FILE` (a stand's parameters, e.g. the JSON `identify` writes;
// default: the paper's) and each example's own options, every one with its unit and
// default in `--help`. A bad argument ends the program with its message and exit code 2.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <cablestiff/io/json.hpp>

namespace examples {

/// A numeric option: "--name", its default, what it is with its unit, and whether it is a
/// count (a whole number from 0 to INT_MAX: threads, samples, seeds, switches).
struct NumberOption {
  std::string name;
  double value;
  std::string help;
  bool whole = false;
};

/// A text option (a file name): "--name", its default ("" for none), what it is.
struct TextOption {
  std::string name;
  std::string value;
  std::string help;
};

struct Options {
  std::string out = "results";
  cablestiff::Parameters<double> params{};   ///< the stand: --params FILE, or the paper's
  std::map<std::string, double> numbers;     ///< "--name" -> value
  std::map<std::string, std::string> texts;  ///< "--name" -> value (file names)
  double number(const std::string& name) const { return numbers.at(name); }
  const std::string& text(const std::string& name) const { return texts.at(name); }
};

/// @param description what the program does (the first lines of --help)
inline Options parseOptions(int argc, char** argv, const std::string& description,
                            const std::vector<NumberOption>& numbers = {}, const std::vector<TextOption>& texts = {}) {
  Options o;
  CLI::App app{description};
  app.get_formatter()->column_width(30);
  app.add_option("--out", o.out, "folder of the results, created if missing")->type_name("DIR")->capture_default_str();
  std::string params;
  app.add_option("--params", params, "the stand's parameters (JSON, as identify writes); default: the paper's")
      ->type_name("FILE")
      ->check(CLI::Validator(CLI::ExistingFile).description(""));
  for (const NumberOption& n : numbers) {
    o.numbers[n.name] = n.value;
    app.add_option(n.name, o.numbers[n.name], n.help)
        ->type_name(n.whole ? "INTEGER" : "NUMBER")
        ->capture_default_str()
        ->check(CLI::Validator(
            [whole = n.whole](std::string& v) {
              char* end = nullptr;
              const double x = std::strtod(v.c_str(), &end);
              if (end == v.c_str() || *end != '\0' || !std::isfinite(x)) return "not a finite number: " + v;
              if (whole && !(x == std::floor(x) && x >= 0 && x <= 2147483647.0))
                return "not a whole number from 0 to 2147483647: " + v;
              return std::string();
            },
            ""));
  }
  for (const TextOption& t : texts) {
    o.texts[t.name] = t.value;
    app.add_option(t.name, o.texts[t.name], t.help)->type_name("FILE");
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    std::exit(code == 0 ? 0 : 2);
  }
  if (!params.empty()) {
    try {
      o.params = cablestiff::readParametersJson(params);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "--params: %s\n", e.what());
      std::exit(2);
    }
  }
  std::filesystem::create_directories(o.out);
  return o;
}

}  // namespace examples
