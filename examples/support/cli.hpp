#pragma once
// Minimal command-line handling shared by the examples: `--out DIR` (created if missing).

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace examples {

struct Options {
  std::string out = "results";
};

inline Options parseOptions(int argc, char** argv, const char* usage) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      o.out = argv[++i];
    } else if (a == "--help" || a == "-h") {
      std::printf("%s\n", usage);
      std::exit(0);
    } else {
      std::fprintf(stderr, "unknown argument '%s'\n%s\n", a.c_str(), usage);
      std::exit(2);
    }
  }
  std::filesystem::create_directories(o.out);
  return o;
}

}  // namespace examples
