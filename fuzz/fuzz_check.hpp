#pragma once
// What every fuzz target asserts beside the sanitizers: a reader or identifier either
// throws std::invalid_argument (caught by the target) or returns finite figures and
// exact round trips. A violated check aborts with its message, which libFuzzer reports
// as a crash with the input that caused it.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace cablestiff::fuzz {

[[noreturn]] inline void fail(const char* what, double value) {
  std::fprintf(stderr, "fuzz check failed: %s (%.17g)\n", what, value);
  std::abort();
}

inline void requireFinite(const char* what, double v) {
  if (!std::isfinite(v)) fail(what, v);
}

/// Same bits: a round trip must give the number back exactly (-0 and subnormals too).
inline void requireSameBits(const char* what, double a, double b) {
  if (std::memcmp(&a, &b, sizeof a) != 0) fail(what, b);
}

/// The input as doubles (its length rounded down to whole doubles).
inline std::vector<double> doubles(const unsigned char* data, std::size_t size) {
  std::vector<double> v(size / sizeof(double));
  if (!v.empty()) std::memcpy(v.data(), data, v.size() * sizeof(double));
  return v;
}

}  // namespace cablestiff::fuzz
