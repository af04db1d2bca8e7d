#pragma once
// The message of the std::invalid_argument a call throws, for tests that check what a
// bad input's error names; any other outcome gives a text no expected message contains.

#include <functional>
#include <stdexcept>
#include <string>

inline std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not std::invalid_argument: ") + e.what();
  }
  return "no exception";
}
