#pragma once
/// @file io/mechanism_json-inl.hpp
/// The definitions of io/mechanism_json.hpp: included by that header for header-only use,
/// compiled once into cablestiff::compiled otherwise (compiled.hpp).

#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cablestiff/io/json-inl.hpp"
#include "cablestiff/io/mechanism_json.hpp"
#include "cablestiff/mechanism/parameter_table.hpp"

namespace cablestiff {

namespace detail {
/// A key as a JSON pointer's reference token (RFC 6901: "~" as "~0", "/" as "~1").
inline std::string pointerToken(const std::string& key) {
  std::string t;
  for (char c : key) t += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
  return t;
}
}  // namespace detail

CABLESTIFF_INLINE void writeMechanismJson(std::ostream& os, const Mechanism<double>& m) {
  nlohmann::json doc;
  nlohmann::json& o = doc["mechanism"];
  o["name"] = m.name;
  for (std::size_t j = 0; j < m.directions.size(); ++j) o["directions"][j]["name"] = m.directions[j].name;
  for (std::size_t i = 0; i < m.cables.size(); ++i) {
    o["cables"][i]["winding"] = m.cables[i].winding;
    o["cables"][i]["law"] = m.cables[i].law == CableLaw::tensionOnly ? "tension_only" : "bilateral";
  }
  forEachParameter(m, [&](const ParameterEntry& e, const double& v) {
    if (e.rule == ParameterRule::positiveOrInfinite && std::isinf(v)) return;  // no limit
    o[nlohmann::json::json_pointer(e.pointer)] = v;
  });
  os << doc.dump(2);
}

CABLESTIFF_INLINE Mechanism<double> parseMechanismJson(const std::string& text, const std::string& source) {
  using json = nlohmann::json;
  const auto fail = [&](const std::string& why) { throw std::invalid_argument("cablestiff: " + source + ": " + why); };
  const json doc = detail::parseJson(text, source);
  const bool nested = doc.is_object() && doc.contains("mechanism");
  const json& o = nested ? doc.at("mechanism") : doc;
  if (!o.is_object()) fail("a mechanism must be a JSON object");

  // The structure: names, counts, windings and laws; constants without a default NaN.
  const auto objects = [&](const json& parent, const std::string& key, const std::string& at) -> const json& {
    if (!parent.contains(key) || !parent.at(key).is_array()) fail("'" + at + "/" + key + "' must be an array");
    for (const json& x : parent.at(key))
      if (!x.is_object()) fail("every entry of '" + at + "/" + key + "' must be an object");
    return parent.at(key);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Vector3<double> unknown(nan, nan, nan);
  std::set<std::string> structural = {"/name"};
  Mechanism<double> m;
  m.name = "mechanism";
  if (o.contains("name")) {
    if (!o.at("name").is_string()) fail("'/name' must be a string");
    m.name = o.at("name").get<std::string>();
  }
  m.tip_rest = unknown;
  m.tip_radius = nan;
  const json& directions = objects(o, "directions", "");
  for (std::size_t j = 0; j < directions.size(); ++j) {
    const std::string at = "/directions/" + std::to_string(j);
    const json& d = directions[j];
    if (!d.contains("name") || !d.at("name").is_string()) fail("'" + at + "/name' must be a string");
    structural.insert(at + "/name");
    TipDirection<double> dir{d.at("name").get<std::string>(), unknown, {}};
    dir.modes.assign(objects(d, "modes", at).size(), StructureMode<double>{nan, nan, nan, nan});
    m.directions.push_back(std::move(dir));
  }
  const json& cables = objects(o, "cables", "");
  for (std::size_t i = 0; i < cables.size(); ++i) {
    const std::string at = "/cables/" + std::to_string(i);
    const json& c = cables[i];
    CableSpec<double> spec;
    spec.anchor = unknown;
    spec.radius = nan;
    if (c.contains("winding")) {
      if (!c.at("winding").is_number_integer()) fail("'" + at + "/winding' must be 1 or -1");
      spec.winding = c.at("winding").get<int>();
    }
    if (c.contains("law")) {
      const json& law = c.at("law");
      if (law == "tension_only")
        spec.law = CableLaw::tensionOnly;
      else if (law != "bilateral")
        fail("'" + at + "/law' must be \"bilateral\" or \"tension_only\"");
    }
    structural.insert(at + "/winding");
    structural.insert(at + "/law");
    m.cables.push_back(spec);
  }
  const json& drives = objects(o, "drives", "");
  m.drives.assign(drives.size(), DriveSpec<double>{nan, nan, nan});

  // The constants, each at its pointer.
  std::set<std::string> known = structural;
  forEachParameter(m, [&](const ParameterEntry& e, double& v) {
    known.insert(e.pointer);
    const json::json_pointer at(e.pointer);
    if (o.contains(at)) {
      const json& x = o.at(at);
      if (!x.is_number()) fail("'" + e.key + "' (" + e.pointer + ") must be a number");
      v = x.get<double>();
    } else if (std::isnan(v)) {
      fail("'" + e.key + "' (" + e.pointer + ") is missing");
    }
  });

  // Every value the file holds must be one of them (a typo must not pass silently). The
  // walk keeps its own stack: no nesting depth overflows the program's.
  std::vector<std::pair<const json*, std::string>> open = {{&o, ""}};
  while (!open.empty()) {
    const auto [x, at] = open.back();
    open.pop_back();
    if (x->is_object()) {
      for (const auto& [k, v] : x->items()) open.emplace_back(&v, at + "/" + detail::pointerToken(k));
    } else if (x->is_array()) {
      for (std::size_t k = 0; k < x->size(); ++k) open.emplace_back(&(*x)[k], at + "/" + std::to_string(k));
    } else if (!known.count(at)) {
      fail("unknown key '" + at + "'");
    }
  }
  try {
    validate(m);
  } catch (const std::invalid_argument& e) {
    fail(detail::withoutPrefix(e));
  }
  return m;
}

CABLESTIFF_INLINE Mechanism<double> readMechanismJson(const std::string& path) {
  return parseMechanismJson(detail::readTextFile(path), path);
}

}  // namespace cablestiff
