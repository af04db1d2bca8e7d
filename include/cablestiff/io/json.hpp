#pragma once
/// @file io/json.hpp
/// Parameters as JSON, the form `identify` writes and every example reads (`--params`):
///   {"parameters": {"m": 0.998, "k": 4604.75, ..., "cable_law": "bilateral"}, ...}
/// Keys are the members of Parameters<double> (SI units); a key left out keeps its
/// default, an unknown key is an error (a typo must not pass silently). A small reader
/// for the JSON subset of such files (objects, arrays, numbers, strings, true, false,
/// null) whose errors name the line and column.

#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cablestiff/parameters.hpp"

namespace cablestiff {

/// A parsed JSON value.
struct JsonValue {
  enum class Type { null, boolean, number, string, array, object } type = Type::null;
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<JsonValue> array;
  std::vector<std::pair<std::string, JsonValue>> object;

  const JsonValue* find(const std::string& key) const {
    for (const auto& kv : object)
      if (kv.first == key) return &kv.second;
    return nullptr;
  }
};

namespace detail {

class JsonReader {
 public:
  JsonReader(const std::string& text, std::string source) : s_(text), source_(std::move(source)) {}

  JsonValue document() {
    JsonValue v = value();
    space();
    if (i_ != s_.size()) fail("unexpected text after the value");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    long line = 1, col = 1;
    for (std::size_t k = 0; k < i_ && k < s_.size(); ++k) {
      if (s_[k] == '\n') ++line, col = 1;
      else ++col;
    }
    throw std::invalid_argument("cablestiff: " + source_ + ":" + std::to_string(line) + ":" + std::to_string(col) +
                                ": " + what);
  }
  void space() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  void expect(char c) {
    space();
    if (i_ >= s_.size() || s_[i_] != c) fail(std::string("expected '") + c + "'");
    ++i_;
  }
  bool literal(const char* word) {
    const std::string w(word);
    if (s_.compare(i_, w.size(), w) != 0) return false;
    i_ += w.size();
    return true;
  }
  std::string text() {
    expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') {
        if (++i_ >= s_.size()) break;
        const char e = s_[i_];
        if (e == 'n') out += '\n';
        else if (e == 't') out += '\t';
        else if (e == '"' || e == '\\' || e == '/') out += e;
        else fail(std::string("unsupported escape '\\") + e + "'");
      } else {
        out += s_[i_];
      }
      ++i_;
    }
    if (i_ >= s_.size()) fail("unterminated string");
    ++i_;
    return out;
  }
  JsonValue value() {
    space();
    if (i_ >= s_.size()) fail("unexpected end of input");
    JsonValue v;
    const char c = s_[i_];
    if (c == '{') {
      v.type = JsonValue::Type::object;
      ++i_;
      space();
      if (i_ < s_.size() && s_[i_] == '}') return ++i_, v;
      while (true) {
        space();
        std::string key = text();
        expect(':');
        v.object.emplace_back(std::move(key), value());
        space();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        expect('}');
        return v;
      }
    }
    if (c == '[') {
      v.type = JsonValue::Type::array;
      ++i_;
      space();
      if (i_ < s_.size() && s_[i_] == ']') return ++i_, v;
      while (true) {
        v.array.push_back(value());
        space();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        expect(']');
        return v;
      }
    }
    if (c == '"') {
      v.type = JsonValue::Type::string;
      v.string = text();
      return v;
    }
    if (literal("true")) return v.type = JsonValue::Type::boolean, v.boolean = true, v;
    if (literal("false")) return v.type = JsonValue::Type::boolean, v;
    if (literal("null")) return v;
    const char* begin = s_.c_str() + i_;
    char* end = nullptr;
    v.number = std::strtod(begin, &end);
    if (end == begin) fail("expected a value");
    i_ += static_cast<std::size_t>(end - begin);
    if (!std::isfinite(v.number)) fail("number out of range");
    v.type = JsonValue::Type::number;
    return v;
  }

  const std::string& s_;
  std::string source_;
  std::size_t i_ = 0;
};

/// The named constants of Parameters<double>, in declaration order.
inline const std::array<std::pair<const char*, double Parameters<double>::*>, 19>& parameterFields() {
  using P = Parameters<double>;
  static const std::array<std::pair<const char*, double P::*>, 19> f = {{
      {"m", &P::m},     {"k", &P::k},     {"b", &P::b},     {"kL", &P::kL},   {"bL", &P::bL},
      {"I1", &P::I1},   {"I2", &P::I2},   {"kt1", &P::kt1}, {"kt2", &P::kt2}, {"bM1", &P::bM1},
      {"bM2", &P::bM2}, {"dx1", &P::dx1}, {"dx2", &P::dx2}, {"y1", &P::y1},   {"y2", &P::y2},
      {"yn", &P::yn},   {"r", &P::r},     {"r1", &P::r1},   {"r2", &P::r2},
  }};
  return f;
}

}  // namespace detail

/// Parses JSON text. @throws std::invalid_argument naming source:line:column.
inline JsonValue parseJson(const std::string& text, const std::string& source = "input") {
  return detail::JsonReader(text, source).document();
}

/// Writes `{"m": ..., ..., "cable_law": "..."}` with 17 significant digits, indented by `indent`.
inline void writeParametersJson(std::ostream& os, const Parameters<double>& p, const std::string& indent = "") {
  os << "{\n" << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (const auto& [name, member] : detail::parameterFields())
    os << indent << "  \"" << name << "\": " << p.*member << ",\n";
  os << indent << "  \"cable_law\": \"" << (p.cable_law == CableLaw::tensionOnly ? "tension_only" : "bilateral")
     << "\"\n" << indent << "}";
}

/// The parameters in a JSON object (its "parameters" member if it has one), on top of
/// `base`; validated.
/// @throws std::invalid_argument for an unknown key, a non-number value, or invalid
///   parameters (naming them).
inline Parameters<double> parametersFromJson(const JsonValue& doc, const std::string& source = "input",
                                             Parameters<double> base = {}) {
  const JsonValue* obj = doc.find("parameters") ? doc.find("parameters") : &doc;
  if (obj->type != JsonValue::Type::object)
    throw std::invalid_argument("cablestiff: " + source + ": parameters must be a JSON object");
  for (const auto& [key, v] : obj->object) {
    if (key == "cable_law") {
      if (v.type == JsonValue::Type::string && v.string == "bilateral") base.cable_law = CableLaw::bilateral;
      else if (v.type == JsonValue::Type::string && v.string == "tension_only") base.cable_law = CableLaw::tensionOnly;
      else throw std::invalid_argument("cablestiff: " + source + ": cable_law must be \"bilateral\" or \"tension_only\"");
      continue;
    }
    bool known = false;
    for (const auto& [name, member] : detail::parameterFields())
      if (key == name) {
        if (v.type != JsonValue::Type::number)
          throw std::invalid_argument("cablestiff: " + source + ": parameter '" + key + "' must be a number");
        base.*member = v.number;
        known = true;
      }
    if (!known) throw std::invalid_argument("cablestiff: " + source + ": unknown parameter '" + key + "'");
  }
  validate(base);
  return base;
}

/// Reads parameters from a JSON file (see parametersFromJson).
/// @throws std::runtime_error if the file cannot be read; std::invalid_argument as above.
inline Parameters<double> readParametersJson(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cablestiff: cannot open '" + path + "' for reading");
  std::stringstream ss;
  ss << f.rdbuf();
  return parametersFromJson(parseJson(ss.str(), path), path);
}

}  // namespace cablestiff
