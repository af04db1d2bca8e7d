// The compiled mode's frequency responses of a mechanism's loop (include/cablestiff/compiled.hpp).
#include "cablestiff/mechanism/loop_linearization.hpp"
#include "cablestiff/mechanism/loop_linearization-inl.hpp"
