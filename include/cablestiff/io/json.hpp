#pragma once
/// @file io/json.hpp
/// Parameters as JSON, the form `identify` writes and every example reads (`--params`):
///   {"parameters": {"m": 0.998, "k": 4604.75, ..., "cable_law": "bilateral"}, ...}
/// Keys are the members of Parameters<double> (SI units); a key left out keeps its
/// default, an unknown or repeated key is an error (a typo must not pass silently).
/// Parsing is nlohmann::json's (Debian nlohmann-json3-dev, MIT; CMake target
/// cablestiff::json): its parser and its destructor keep their own stacks, so no nesting
/// depth overflows the program's. Errors name the source, line and column. Definitions:
/// io/json-inl.hpp (compiled.hpp).

#include <ostream>
#include <string>

#include "cablestiff/compiled.hpp"
#include "cablestiff/parameters.hpp"

namespace cablestiff {

/// Writes `{"m": ..., ..., "cable_law": "..."}` with 17 significant digits, indented by
/// `indent`.
CABLESTIFF_INLINE void writeParametersJson(std::ostream& os, const Parameters<double>& p,
                                           const std::string& indent = "");

/// The parameters in JSON text (its top-level object, or that object's "parameters"
/// member if it has one), on top of `base`; validated.
/// @param source a name for error messages (the file's path)
/// @throws std::invalid_argument for malformed JSON (source:line:column), a repeated or
///   unknown key, a non-number value, or invalid parameters (naming them).
CABLESTIFF_INLINE Parameters<double> parseParametersJson(const std::string& text,
                                                         const std::string& source = "input",
                                                         Parameters<double> base = {});

/// Reads parameters from a JSON file (see parseParametersJson).
/// @throws std::runtime_error if the file cannot be read; std::invalid_argument as above.
CABLESTIFF_INLINE Parameters<double> readParametersJson(const std::string& path);

}  // namespace cablestiff

#ifndef CABLESTIFF_COMPILED
#include "cablestiff/io/json-inl.hpp"
#endif
