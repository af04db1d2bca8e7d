#pragma once
/// @file cablestiff.hpp
/// Umbrella header of the core library (needs only Eigen). The integrators (CVODE, ARKODE) are in
/// `cablestiff/sim/integrator.hpp` and needs SUNDIALS (target cablestiff::sundials).

#include "cablestiff/cable.hpp"
#include "cablestiff/linearize.hpp"
#include "cablestiff/parameters.hpp"
#include "cablestiff/plant.hpp"
#include "cablestiff/scalar.hpp"
#include "cablestiff/systems.hpp"
#include "cablestiff/version.hpp"
