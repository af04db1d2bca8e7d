#pragma once
/// @file io/mechanism_json.hpp
/// A mechanism description as JSON (docs/mechanisms.md, "Mechanism file"):
///   {"mechanism": {"name": "...",
///     "tip": {"rest": [x, y, z], "radius": r},
///     "directions": [{"name": "x", "axis": [1, 0, 0],
///                     "modes": [{"mass": ..., "stiffness": ..., "damping": ..., "participation": ...}]}],
///     "cables": [{"anchor": [x, y, z], "radius": ..., "plane_axis": [ux, 0, uz], "winding": 1,
///                 "kL": ..., "bL": ..., "law": "bilateral"}],
///     "drives": [{"inertia": ..., "torque_constant": ..., "damping": ..., "coulomb": ...,
///                 "coulomb_velocity": ..., "current_limit": ...}]}}
/// SI units. The constants are those of the parameter table (mechanism/parameter_table.hpp),
/// each at its JSON pointer. Optional, with their defaults: a cable's plane_axis (zero:
/// the plane through drive and tip), winding (1), kL (16432 N), bL (131 N s) and law
/// ("bilateral", or "tension_only"); a drive's coulomb (0 N m), coulomb_velocity
/// (0.01 rad/s) and current_limit (none); the name. Everything else is required. An
/// unknown, repeated or missing key, a value of the wrong type and an invalid mechanism
/// are errors that name the key (JSON syntax errors: source, line and column). Parsing is
/// nlohmann::json's, as for the parameters file (io/json.hpp). Definitions:
/// io/mechanism_json-inl.hpp (compiled.hpp).

#include <ostream>
#include <string>

#include "cablestiff/compiled.hpp"
#include "cablestiff/mechanism/model.hpp"

namespace cablestiff {

/// Writes `{"mechanism": {...}}` with every constant (shortest round-trip digits); a
/// current limit that is infinite is left out.
CABLESTIFF_INLINE void writeMechanismJson(std::ostream& os, const Mechanism<double>& m);

/// The mechanism in JSON text (its top-level object, or that object's "mechanism" member
/// if it has one); validated.
/// @param source a name for error messages (the file's path)
/// @throws std::invalid_argument as the file's comment says.
CABLESTIFF_INLINE Mechanism<double> parseMechanismJson(const std::string& text, const std::string& source = "input");

/// Reads a mechanism file (see parseMechanismJson).
/// @throws std::runtime_error if the file cannot be read; std::invalid_argument as above.
CABLESTIFF_INLINE Mechanism<double> readMechanismJson(const std::string& path);

}  // namespace cablestiff

#ifndef CABLESTIFF_COMPILED
#include "cablestiff/io/mechanism_json-inl.hpp"
#endif
