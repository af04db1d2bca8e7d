#pragma once
/// @file mechanism.hpp
/// Umbrella header of the generic mechanism (docs/mechanisms.md; needs only Eigen): its
/// description and presets, equations of motion, energy, statics, tension distributions,
/// the cascade and its sampled controller and observer, the system forms (plant, continuous loop) for the integrators, the loop's
/// frequency responses and tip paths. Recording a run needs SUNDIALS:
/// cablestiff/sim/mechanism_loop.hpp.

#include "cablestiff/mechanism/cable_geometry.hpp"
#include "cablestiff/mechanism/cantilever.hpp"
#include "cablestiff/mechanism/cascade.hpp"
#include "cablestiff/mechanism/continuous_loop.hpp"
#include "cablestiff/mechanism/controller.hpp"
#include "cablestiff/mechanism/dynamics.hpp"
#include "cablestiff/mechanism/energy.hpp"
#include "cablestiff/mechanism/loop_linearization.hpp"
#include "cablestiff/mechanism/model.hpp"
#include "cablestiff/mechanism/observer.hpp"
#include "cablestiff/mechanism/presets.hpp"
#include "cablestiff/mechanism/statics.hpp"
#include "cablestiff/mechanism/system.hpp"
#include "cablestiff/mechanism/tension_distribution.hpp"
#include "cablestiff/mechanism/tip_paths.hpp"
