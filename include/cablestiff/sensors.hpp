#pragma once
/// @file sensors.hpp
/// How the stand's sensors see the motion: white noise on the tip position sensor,
/// quantised drive encoders with their zero offsets. Seeded: the same seed gives the same
/// readings (with one standard library; std::normal_distribution's algorithm is the
/// library's).

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>

#include "cablestiff/plant.hpp"

namespace cablestiff {

/// The sensors' imperfections (all zero: exact readings).
struct SensorModel {
  double position_noise = 0.0;  ///< standard deviation of the x_n sensor's white noise [m]
  double encoder_counts = 0.0;  ///< encoder counts per revolution (0: exact angles)
  double encoder_zero1 = 0.0;   ///< angle of drive 1 at which its encoder reads 0 [rad]
  double encoder_zero2 = 0.0;   ///< the same for drive 2 [rad]
  unsigned seed = 1;

  bool exact() const {
    return position_noise == 0 && encoder_counts == 0 && encoder_zero1 == 0 && encoder_zero2 == 0;
  }
};

/// Reads a SensorModel sample by sample, one noise stream from its seed.
class Sensors {
 public:
  /// @throws std::invalid_argument for a negative or non-finite noise level, count or zero.
  explicit Sensors(const SensorModel& m) : m_(m), rng_(m.seed) {
    check("position_noise", m.position_noise);
    check("encoder_counts", m.encoder_counts);
    if (!std::isfinite(m.encoder_zero1) || !std::isfinite(m.encoder_zero2))
      throw std::invalid_argument("cablestiff: sensor encoder zeros must be finite");
    q_ = m.encoder_counts > 0 ? 2 * 3.14159265358979323846 / m.encoder_counts : 0.0;
  }

  /// The tip position sensor's reading of x_n [m].
  double position(double xn) { return m_.position_noise > 0 ? xn + m_.position_noise * gauss_(rng_) : xn; }

  /// Drive `drive`'s (1 or 2) encoder reading of its angle [rad]: the angle from the
  /// encoder's zero, rounded down to a count.
  double angle(int drive, double phi) const {
    const double a = phi - (drive == 1 ? m_.encoder_zero1 : m_.encoder_zero2);
    return q_ > 0 ? q_ * std::floor(a / q_) : a;
  }

  /// The torque-mode measurement (phi1, phi2, x_n) of a plant state.
  Eigen::Vector3d measure(const PlantState<double>& x) {
    const double xn = position(x[idx::xn]);
    return {angle(1, x[idx::phi1]), angle(2, x[idx::phi2]), xn};
  }

 private:
  static void check(const char* what, double v) {
    if (!std::isfinite(v) || v < 0) {
      std::ostringstream os;
      os << "cablestiff: sensor " << what << " must be >= 0 and finite, got " << v;
      throw std::invalid_argument(os.str());
    }
  }

  SensorModel m_;
  std::mt19937 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  double q_ = 0.0;
};

}  // namespace cablestiff
