#pragma once
/// @file io/json-inl.hpp
/// The definitions of io/json.hpp: included by that header for header-only use,
/// compiled once into cablestiff::compiled otherwise (compiled.hpp).

#include <array>
#include <fstream>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cablestiff/io/json.hpp"

namespace cablestiff {

namespace detail {

/// "source:line:column" of the character at 1-based `position` of `text`.
inline std::string textPosition(const std::string& text, std::size_t position,
                                const std::string& source) {
  long line = 1, col = 1;
  for (std::size_t k = 0; k + 1 < position && k < text.size(); ++k) {
    if (text[k] == '\n')
      ++line, col = 1;
    else
      ++col;
  }
  return source + ":" + std::to_string(line) + ":" + std::to_string(col);
}

/// The named constants of Parameters<double>, in declaration order.
inline const std::array<std::pair<const char*, double Parameters<double>::*>, 19>&
parameterFields() {
  using P = Parameters<double>;
  static const std::array<std::pair<const char*, double P::*>, 19> f = {{
      {"m", &P::m},     {"k", &P::k},     {"b", &P::b},     {"kL", &P::kL},   {"bL", &P::bL},
      {"I1", &P::I1},   {"I2", &P::I2},   {"kt1", &P::kt1}, {"kt2", &P::kt2}, {"bM1", &P::bM1},
      {"bM2", &P::bM2}, {"dx1", &P::dx1}, {"dx2", &P::dx2}, {"y1", &P::y1},   {"y2", &P::y2},
      {"yn", &P::yn},   {"r", &P::r},     {"r1", &P::r1},   {"r2", &P::r2},
  }};
  return f;
}

/// The whole of a text file.
/// @throws std::runtime_error if it cannot be read.
inline std::string readTextFile(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cablestiff: cannot open '" + path + "' for reading");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// Parses JSON text; a key repeated in one object is an error.
/// @throws std::invalid_argument naming source:line:column (a repeated key: the key).
inline nlohmann::json parseJson(const std::string& text, const std::string& source) {
  std::vector<std::set<std::string>> keys;  // the keys of each open object, innermost last
  const nlohmann::json::parser_callback_t check = [&](int, nlohmann::json::parse_event_t event,
                                                      nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) keys.emplace_back();
    if (event == Event::object_end) keys.pop_back();
    if (event == Event::key && !keys.back().insert(parsed.get<std::string>()).second)
      throw std::invalid_argument("cablestiff: " + source + ": key '" + parsed.get<std::string>() +
                                  "' appears twice in one object");
    return true;
  };
  try {
    return nlohmann::json::parse(text, check);
  } catch (const nlohmann::json::parse_error& e) {
    // e.what(): "[json.exception.parse_error.101] parse error at line L, column C: <why>".
    const std::string what = e.what();
    const std::size_t colon = what.find(": ", what.find("column"));
    const std::string why = colon == std::string::npos ? what : what.substr(colon + 2);
    throw std::invalid_argument("cablestiff: " + textPosition(text, e.byte, source) + ": " + why);
  } catch (const nlohmann::json::exception& e) {
    // A number out of range ("[json.exception.out_of_range.406] number overflow parsing '1e400'").
    const std::string what = e.what();
    const std::size_t end = what.find("] ");
    throw std::invalid_argument("cablestiff: " + source + ": " +
                                (end == std::string::npos ? what : what.substr(end + 2)));
  }
}

}  // namespace detail

CABLESTIFF_INLINE void writeParametersJson(std::ostream& os, const Parameters<double>& p,
                                           const std::string& indent) {
  os << "{\n" << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (const auto& [name, member] : detail::parameterFields())
    os << indent << "  \"" << name << "\": " << p.*member << ",\n";
  os << indent << "  \"cable_law\": \""
     << (p.cable_law == CableLaw::tensionOnly ? "tension_only" : "bilateral") << "\"\n"
     << indent << "}";
}

CABLESTIFF_INLINE Parameters<double> parseParametersJson(const std::string& text,
                                                         const std::string& source,
                                                         Parameters<double> base) {
  const nlohmann::json doc = detail::parseJson(text, source);
  const bool nested = doc.is_object() && doc.contains("parameters");
  const nlohmann::json& obj = nested ? doc.at("parameters") : doc;
  if (!obj.is_object())
    throw std::invalid_argument("cablestiff: " + source + ": parameters must be a JSON object");
  for (const auto& [key, v] : obj.items()) {
    if (key == "cable_law") {
      if (v == "bilateral")
        base.cable_law = CableLaw::bilateral;
      else if (v == "tension_only")
        base.cable_law = CableLaw::tensionOnly;
      else
        throw std::invalid_argument("cablestiff: " + source +
                                    ": cable_law must be \"bilateral\" or \"tension_only\"");
      continue;
    }
    bool known = false;
    for (const auto& [name, member] : detail::parameterFields())
      if (key == name) {
        if (!v.is_number())
          throw std::invalid_argument("cablestiff: " + source + ": parameter '" + key +
                                      "' must be a number");
        base.*member = v.get<double>();
        known = true;
      }
    if (!known)
      throw std::invalid_argument("cablestiff: " + source + ": unknown parameter '" + key + "'");
  }
  validate(base);
  return base;
}

CABLESTIFF_INLINE Parameters<double> readParametersJson(const std::string& path) {
  return parseParametersJson(detail::readTextFile(path), path);
}

}  // namespace cablestiff
