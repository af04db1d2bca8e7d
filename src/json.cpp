// The compiled mode's parameters file reader and writer (include/cablestiff/compiled.hpp).
#include "cablestiff/io/json.hpp"
#include "cablestiff/io/json-inl.hpp"
