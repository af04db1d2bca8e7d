#pragma once
/// @file control/drive_mode.hpp
/// How a cascade commands its drives (paper sections 4.1 and 4.2), for the stand's
/// controllers (control/) and any mechanism's (mechanism/controller.hpp).

namespace cablestiff {

/// How the drives are commanded (paper 4.1 and 4.2).
enum class DriveMode {
  position,  ///< ideal position servos take (phi_d, phi_d')
  torque,    ///< the drives take the armature currents
};

/// "torque" or "position", for messages.
inline const char* driveModeName(DriveMode mode) { return mode == DriveMode::torque ? "torque" : "position"; }

/// Position mode: the drives the laws see at a sample instant t_k.
enum class ServoReading {
  /// At the command just issued (the right limit at t_k): the ideal servos jump to
  /// (phi_d,k, phi_d,k'), so the laws see the drives at the filter states, as the
  /// continuous loop does (docs/control.md, "Drive modes"). With the half-sample
  /// compensation the servos move at the chord slope, the laws see phi_d'.
  command,
  /// Where the previous ramp has taken them (the left limit at t_k): drive feedback one
  /// sample old.
  rampEnd,
};

}  // namespace cablestiff
