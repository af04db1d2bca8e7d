#pragma once
/// @file mechanism/tip_paths.hpp
/// Tip references in d directions (TipReference with three derivatives, every one
/// continuous, so that the cascade can feed them forward).

#include <cmath>

#include "cablestiff/mechanism/cascade.hpp"
#include "cablestiff/trajectory.hpp"

namespace cablestiff {

/// A circle of radius R [m] at f [Hz] in the plane of directions 0 and 1, through the
/// rest point: (R (cos wt - 1), R sin wt), faded in over the first `ramp` seconds by
/// 35 s^4 - 84 s^5 + 70 s^6 - 20 s^7 (C3; s = t / ramp).
struct FadedCircle {
  double radius = 1e-3;  ///< [m]
  double f = 2.0;        ///< [Hz]
  double ramp = 0.5;     ///< [s]

  void operator()(double t, TipReference& r) const {
    const double w = 2 * 3.14159265358979323846 * f, R = radius;
    const double c = std::cos(w * t), s = std::sin(w * t);
    const double path[2][4] = {{R * (c - 1), -R * w * s, -R * w * w * c, R * w * w * w * s},
                               {R * s, R * w * c, -R * w * w * s, -R * w * w * w * c}};
    double e[4] = {1, 0, 0, 0};  // the fade and its derivatives
    if (t < ramp) {
      const double u = t < 0 ? 0 : t / ramp, u2 = u * u, u3 = u2 * u;
      e[0] = u2 * u2 * (35 - 84 * u + 70 * u2 - 20 * u3);
      e[1] = u3 * (140 - 420 * u + 420 * u2 - 140 * u3) / ramp;
      e[2] = u2 * (420 - 1680 * u + 2100 * u2 - 840 * u3) / (ramp * ramp);
      e[3] = u * (840 - 5040 * u + 8400 * u2 - 4200 * u3) / (ramp * ramp * ramp);
    }
    for (int j = 0; j < 2; ++j) {  // (e p)^(k) by Leibniz
      const double* p = path[j];
      r.x[j] = e[0] * p[0];
      r.dx[j] = e[1] * p[0] + e[0] * p[1];
      r.ddx[j] = e[2] * p[0] + 2 * e[1] * p[1] + e[0] * p[2];
      r.dddx[j] = e[3] * p[0] + 3 * e[2] * p[1] + 3 * e[1] * p[2] + e[0] * p[3];
    }
  }
};

/// One move sequence along a fixed unit direction of the d directions: x_d = s(t) u. At a
/// breakpoint its higher derivatives may jump (MoveProfile c1, c2): `side` picks the limit.
struct MovesAlong {
  MoveSequence moves;
  Eigen::VectorXd direction;  ///< u, d entries

  void operator()(double t, Side side, TipReference& r) const {
    const Reference m = moves.evaluate(t, side);
    const Eigen::Index d = direction.size();
    if (!r.hasSize(d)) r = TipReference(static_cast<int>(d));
    for (Eigen::Index j = 0; j < d; ++j) {
      r.x[j] = m.x * direction[j];
      r.dx[j] = m.dx * direction[j];
      r.ddx[j] = m.ddx * direction[j];
      r.dddx[j] = m.dddx * direction[j];
    }
  }
};

}  // namespace cablestiff
