// The compiled mode's linear models, modes and margins (include/cablestiff/compiled.hpp).
#include "cablestiff/analysis/linear.hpp"
#include "cablestiff/analysis/linear-inl.hpp"
