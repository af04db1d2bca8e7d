#pragma once
/// @file mechanism/plant_linearization.hpp
/// A mechanism without control, linearised as its loops are (mechanism/loop_linearization.hpp,
/// docs/mechanisms.md, "Frequency responses"), with the cart's motion x_d as the reference
/// and the tip force as inputs, the state the structure's modes and their rates (2 d M):
///   the structure alone   no cables (M1 with the cable pull left out), in closed form:
///                         m_n q_jn'' = f_ext,j - c_n q_jn' - k_n q_jn - Gamma_n x_j'';
///   the drives held       the plant with every drive held at the angle of a pre-loaded
///                         rest (mechanismRest): M1-M4 with phi_i fixed, differentiated on
///                         jets; its static compliance is the inverse of tipStiffness().
/// The TCP is x_d + C x (C sums each direction's modes), B_0..B_3 multiply the cart's
/// position, velocity, acceleration and jerk (B_3 = 0), B_force the tip force [per N].

#include <Eigen/Core>

#include "cablestiff/compiled.hpp"
#include "cablestiff/mechanism/loop_linearization.hpp"

namespace cablestiff {

/// The structure of `m` alone, without its cables.
/// @throws std::invalid_argument if `m` is not a valid description.
CABLESTIFF_INLINE MechanismLoopLinearization linearizeStructure(const Mechanism<double>& m);

/// The plant of `m` with its drives held where `tensions` [N] (N entries, balanced at the
/// tip) hold the rest.
/// @throws std::invalid_argument for an invalid description or tensions (mechanismRest).
CABLESTIFF_INLINE MechanismLoopLinearization linearizeHeldDrives(const Mechanism<double>& m,
                                                                 const Eigen::VectorXd& tensions);

}  // namespace cablestiff

#ifndef CABLESTIFF_COMPILED
#include "cablestiff/mechanism/plant_linearization-inl.hpp"
#endif
