#pragma once
/// @file identification/records.hpp
/// The records identification works on, in the form a stand's logger provides them (SI
/// units, uniform sampling).

#include <vector>

namespace cablestiff {

/// A free-vibration record: tip position and acceleration.
struct FreeVibrationRecord {
  std::vector<double> t;    ///< [s]
  std::vector<double> x_n;  ///< tip position [m]
  std::vector<double> a_n;  ///< tip acceleration [m/s^2] (an accelerometer, paper Fig. 5)
};

/// The record of a drive experiment (what the paper's 2.1.2 and 2.1.3 record).
struct DriveSweepRecord {
  std::vector<double> t;     ///< [s]
  std::vector<double> x;     ///< cart position [m]
  std::vector<double> x_n;   ///< tip position [m]
  std::vector<double> phi1;  ///< drive 1 angle, from its encoder's zero [rad]
  std::vector<double> phi2;  ///< drive 2 angle, from its encoder's zero [rad]
  std::vector<double> i1;    ///< drive 1 current [A]
  std::vector<double> i2;    ///< drive 2 current [A]
};

}  // namespace cablestiff
