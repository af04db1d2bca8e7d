// The compiled mode's identification experiments and cable and drive regression
// (include/cablestiff/compiled.hpp).
#include "cablestiff/identification/drives.hpp"
#include "cablestiff/identification/drives-inl.hpp"
#include "cablestiff/identification/experiments.hpp"
#include "cablestiff/identification/experiments-inl.hpp"
