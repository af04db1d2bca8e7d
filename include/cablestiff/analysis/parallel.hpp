#pragma once
/// @file analysis/parallel.hpp
/// What the design studies share: a thread pool that gives every index of a range to a
/// function, each thread taking the next index not taken yet, so that the results land
/// at their index whatever the threads; and the evaluation of one design that reports a
/// failure instead of throwing it.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace cablestiff {

/// Calls f(i) for every i in [0, n) on `threads` threads (0: std::thread::hardware_concurrency()).
/// @throws std::invalid_argument naming `what` for a negative thread count.
template <class F>
void forEachIndex(std::size_t n, int threads, const char* what, F&& f) {
  if (threads < 0) {
    std::ostringstream os;
    os << "cablestiff: " << what << ": threads must be >= 0 (0: all cores), got " << threads;
    throw std::invalid_argument(os.str());
  }
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t count =
      std::min<std::size_t>(threads > 0 ? static_cast<std::size_t>(threads) : cores, std::max<std::size_t>(1, n));
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    while (true) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      f(i);
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t k = 1; k < count; ++k) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
}

/// Runs f(); an exception it throws is caught and its message kept in `error` (a study
/// reports a design that fails, it does not stop).
/// @return whether f returned
template <class F>
bool reportingFailure(std::string& error, F&& f) {
  try {
    f();
    return true;
  } catch (const std::exception& e) {
    error = e.what();
  } catch (...) {
    error = "unknown exception";
  }
  return false;
}

}  // namespace cablestiff
