#pragma once
// Progress of a long simulation on the terminal (standard error): a line rewritten at
// every percent on a terminal, a line per quarter otherwise (logs stay short).

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace examples {

class ProgressLine {
 public:
  ProgressLine(std::string label, double total)
      : label_(std::move(label)), total_(total), tty_(isatty(fileno(stderr)) != 0),
        start_(std::chrono::steady_clock::now()) {}
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// Reports simulated time t of total.
  void operator()(double t) {
    const int percent = total_ > 0 ? static_cast<int>(100 * t / total_) : 100;
    if (percent < next_) return;
    next_ = percent + (tty_ ? 1 : 25);
    std::fprintf(stderr, tty_ ? "\r  %-28s %3d %% (%.1f of %.1f s simulated, %.1f s)" : "  %-28s %3d %% (%.1f of %.1f s simulated, %.1f s)\n",
                 label_.c_str(), percent, t, total_, elapsed());
    if (tty_ && percent >= 100) std::fprintf(stderr, "\n");
  }

  /// Wall time since construction [s].
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::string label_;
  double total_;
  bool tty_;
  int next_ = 0;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace examples
