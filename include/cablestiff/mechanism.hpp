#pragma once
/// @file mechanism.hpp
/// Umbrella header of the generic mechanism (docs/mechanisms.md; needs only Eigen): its
/// description, its parameter table and presets, equations of motion, energy, statics,
/// tension distributions, the cascade and its sampled controller and observer, the system
/// forms (plant, continuous loop, sampled loop), the loop's frequency responses and tip
/// paths. Recording a continuous run needs SUNDIALS: cablestiff/sim/mechanism_loop.hpp; the
/// mechanism file needs nlohmann-json: cablestiff/io/mechanism_json.hpp.

#include "cablestiff/mechanism/cable_geometry.hpp"
#include "cablestiff/mechanism/cantilever.hpp"
#include "cablestiff/mechanism/cascade.hpp"
#include "cablestiff/mechanism/continuous_loop.hpp"
#include "cablestiff/mechanism/continuous_observer.hpp"
#include "cablestiff/mechanism/controller.hpp"
#include "cablestiff/mechanism/dynamics.hpp"
#include "cablestiff/mechanism/energy.hpp"
#include "cablestiff/mechanism/loop_linearization.hpp"
#include "cablestiff/mechanism/model.hpp"
#include "cablestiff/mechanism/observer.hpp"
#include "cablestiff/mechanism/parameter_table.hpp"
#include "cablestiff/mechanism/plant_linearization.hpp"
#include "cablestiff/mechanism/presets.hpp"
#include "cablestiff/mechanism/sampled_loop.hpp"
#include "cablestiff/mechanism/statics.hpp"
#include "cablestiff/mechanism/system.hpp"
#include "cablestiff/mechanism/tension_distribution.hpp"
#include "cablestiff/mechanism/tip_paths.hpp"
