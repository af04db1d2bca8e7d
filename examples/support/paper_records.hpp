#pragma once
// The records the examples identify from when no measured ones are given: the paper's
// stand released from 1 mm (section 2.1.1) and swept by a current chirp on each drive
// (2.1.2-2.1.3), read by noisy sensors: 10 um x_n noise, 17-bit encoders whose zeros
// (0.7 and -1.3 rad) the identification does not know. Fixed seeds.

#include <cablestiff/identification/experiments.hpp>

namespace examples {

struct PaperStandRecords {
  cablestiff::FreeVibrationRecord release;
  cablestiff::DriveSweepRecord sweep1, sweep2;
};

inline PaperStandRecords paperStandRecords(const cablestiff::Parameters<double>& p) {
  using namespace cablestiff;
  PaperStandRecords r;
  r.release = beamRelease(p, 1e-3, 10.0, 1e-3, 10e-6, 1);
  SensorModel s;
  s.position_noise = 10e-6, s.encoder_counts = 131072, s.encoder_zero1 = 0.7, s.encoder_zero2 = -1.3;
  CurrentSweep c;
  s.seed = 2, c.drive = 1;
  r.sweep1 = currentSweep(p, c, s);
  s.seed = 3, c.drive = 2;
  r.sweep2 = currentSweep(p, c, s);
  return r;
}

}  // namespace examples
