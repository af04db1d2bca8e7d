#pragma once
// Renders a figure with gnuplot (Debian gnuplot-nox, terminal pngcairo) from a script
// written beside the CSV it plots. Without gnuplot the example still has its CSV; it says
// so in one line and carries on.

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

namespace examples {

inline bool haveGnuplot() {
  static const bool found = std::system("command -v gnuplot > /dev/null 2>&1") == 0;
  return found;
}

/// Writes `script` to `script_path` and runs gnuplot on it. Returns true if a figure was made.
inline bool plot(const std::string& script_path, const std::string& script) {
  {
    std::ofstream f(script_path);
    if (!f) throw std::runtime_error("cannot write " + script_path);
    f << script;
  }
  if (!haveGnuplot()) {
    std::printf("gnuplot not found: wrote %s, no PNG (install gnuplot-nox for figures)\n",
                script_path.c_str());
    return false;
  }
  const std::string cmd = "gnuplot '" + script_path + "'";
  if (std::system(cmd.c_str()) != 0) {
    std::printf("gnuplot failed on %s\n", script_path.c_str());
    return false;
  }
  return true;
}

}  // namespace examples
