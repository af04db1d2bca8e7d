#pragma once
/// @file cablestiff.hpp
/// Umbrella header of the core library (needs only Eigen). The CVODE integrator is in
/// `cablestiff/sim/cvode.hpp` and needs SUNDIALS (target cablestiff::cvode).

#include "cablestiff/cable.hpp"
#include "cablestiff/linearize.hpp"
#include "cablestiff/parameters.hpp"
#include "cablestiff/plant.hpp"
#include "cablestiff/scalar.hpp"
#include "cablestiff/systems.hpp"
#include "cablestiff/version.hpp"
