#pragma once
/// @file cablestiff.hpp
/// Umbrella header of the core library (needs only Eigen): the model, the sampled
/// controller for a real loop and the continuous loop as a model. The integrators (CVODE,
/// ARKODE) are in `cablestiff/sim/integrator.hpp` and need SUNDIALS (target
/// cablestiff::sundials).

#include "cablestiff/cable.hpp"
#include "cablestiff/control/continuous_loop.hpp"
#include "cablestiff/control/controller.hpp"
#include "cablestiff/linearize.hpp"
#include "cablestiff/parameters.hpp"
#include "cablestiff/plant.hpp"
#include "cablestiff/scalar.hpp"
#include "cablestiff/systems.hpp"
#include "cablestiff/version.hpp"
