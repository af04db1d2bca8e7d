#pragma once
/// @file mechanism/presets.hpp
/// Mechanisms with their data (docs/mechanisms.md, "Presets"):
///   paperStand()       the paper's stand: two cables, the lumped beam (M = 1), d = 1;
///   paperStandModal(M) the same stand on the M-mode uniform cantilever;
///   quill4()           a quill bending in x and z, held by four cables at 90 degrees.

#include <vector>

#include "cablestiff/mechanism/cantilever.hpp"
#include "cablestiff/mechanism/model.hpp"
#include "cablestiff/parameters.hpp"

namespace cablestiff {

namespace detail {
template <class Scalar>
CableSpec<Scalar> paperCable(const Parameters<Scalar>& p, Vector3<Scalar> anchor, const Scalar& radius, int winding) {
  return {anchor, radius, Vector3<Scalar>::Zero(), winding, p.kL, p.bL, p.cable_law};
}
template <class Scalar>
DriveSpec<Scalar> paperDrive(const Scalar& I, const Scalar& kt, const Scalar& bM) {
  return {I, kt, bM};
}
}  // namespace detail

/// The paper's stand from its parameters: drive 1 at (-dx1, y1, 0) with winding +1,
/// drive 2 at (dx2, y2, 0) with winding -1, the tip at (0, yn, 0), direction x with the
/// lumped beam (m, k, b, Gamma = m). Its equations are the paper's eq. 1 in the cart's
/// frame (q = x_n - x).
template <class Scalar = double>
Mechanism<Scalar> paperStand(const Parameters<Scalar>& p = {}) {
  Mechanism<Scalar> m;
  m.name = "paper stand";
  m.tip_rest = Vector3<Scalar>(Scalar(0), p.yn, Scalar(0));
  m.tip_radius = p.r;
  m.directions.push_back({"x", Vector3<Scalar>(Scalar(1), Scalar(0), Scalar(0)), {{p.m, p.k, p.b, p.m}}});
  m.cables.push_back(detail::paperCable(p, Vector3<Scalar>(-p.dx1, p.y1, Scalar(0)), p.r1, 1));
  m.cables.push_back(detail::paperCable(p, Vector3<Scalar>(p.dx2, p.y2, Scalar(0)), p.r2, -1));
  m.drives.push_back(detail::paperDrive(p.I1, p.kt1, p.bM1));
  m.drives.push_back(detail::paperDrive(p.I2, p.kt2, p.bM2));
  return m;
}

/// paperStand()'s layout at compile time: 2 cables, 1 direction, 1 mode.
inline constexpr MechanismLayout paperStandLayout{2, 1, 1};

/// The paper's stand on the first M modes of the uniform cantilever `beam` (its first
/// mode at beam.f_undamped, every mode with damping ratio beam.zeta).
/// @throws std::invalid_argument for M < 1 or a non-physical beam.
inline Mechanism<double> paperStandModal(int M, const CantileverData& beam = {}, const Parameters<double>& p = {}) {
  Mechanism<double> m = paperStand(p);
  m.name = "paper stand on the " + std::to_string(M) + "-mode cantilever";
  m.directions[0].modes = cantileverModes(beam, M);
  return m;
}

/// paperStandModal(M)'s layout.
/// @throws std::invalid_argument for M < 1 (as paperStandModal).
constexpr MechanismLayout paperStandModalLayout(int M) {
  if (M < 1) detail::throwInvalid("M", "number of cantilever modes", ">= 1", M);
  return {2, 1, M};
}

/// The two-direction quill: directions x and z, each with the paper's lumped beam; four
/// drives at (-0.6, 0.8, 0), (0.6, 0.8, 0), (0, 0.8, -0.6), (0, 0.8, 0.6) m with 10 mm
/// pulleys in the vertical planes through the tip, the tip pulley r = 5 mm at
/// (0, 0.95, 0); the paper's cable data; drives 1 and 3 the paper's drive 1, drives 2
/// and 4 its drive 2 (windings +1, -1, +1, -1).
inline Mechanism<double> quill4(const Parameters<double>& p = {}) {
  Mechanism<double> m;
  m.name = "four-cable quill";
  m.tip_rest = Eigen::Vector3d(0, p.yn, 0);
  m.tip_radius = p.r;
  const StructureMode<double> beam{p.m, p.k, p.b, p.m};
  m.directions.push_back({"x", Eigen::Vector3d::UnitX(), {beam}});
  m.directions.push_back({"z", Eigen::Vector3d::UnitZ(), {beam}});
  const Eigen::Vector3d anchors[4] = {{-0.6, 0.8, 0}, {0.6, 0.8, 0}, {0, 0.8, -0.6}, {0, 0.8, 0.6}};
  for (int i = 0; i < 4; ++i) {
    const bool first_of_pair = i % 2 == 0;
    m.cables.push_back(detail::paperCable(p, anchors[i], 0.010, first_of_pair ? 1 : -1));
    m.drives.push_back(first_of_pair ? detail::paperDrive(p.I1, p.kt1, p.bM1) : detail::paperDrive(p.I2, p.kt2, p.bM2));
  }
  return m;
}

/// quill4()'s layout: 4 cables, 2 directions, 1 mode each.
inline constexpr MechanismLayout quill4Layout{4, 2, 1};

}  // namespace cablestiff
