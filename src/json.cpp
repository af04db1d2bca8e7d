// The compiled mode's parameters and mechanism file readers and writers
// (include/cablestiff/compiled.hpp).
#include "cablestiff/io/json.hpp"
#include "cablestiff/io/json-inl.hpp"
#include "cablestiff/io/mechanism_json.hpp"
#include "cablestiff/io/mechanism_json-inl.hpp"
