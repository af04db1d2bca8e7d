#pragma once
/// @file mechanism/plant_linearization-inl.hpp
/// The definitions of mechanism/plant_linearization.hpp: included by that header for
/// header-only use, compiled once into cablestiff::compiled otherwise (compiled.hpp).

#include <Eigen/Core>

#include "cablestiff/jacobian.hpp"
#include "cablestiff/mechanism/dynamics.hpp"
#include "cablestiff/mechanism/plant_linearization.hpp"
#include "cablestiff/mechanism/statics.hpp"

namespace cablestiff {

namespace detail {
/// A linearisation of the structure's states (integratedStates in position mode: the
/// modes' positions, then their rates) with every matrix zero but C.
inline MechanismLoopLinearization structureShaped(const MechanismLayout& l) {
  const int n = l.plantStates(DriveMode::position), d = l.directions;
  MechanismLoopLinearization lin;
  lin.A = Eigen::MatrixXd::Zero(n, n);
  lin.B.assign(4, Eigen::MatrixXd::Zero(n, d));
  lin.B_force = Eigen::MatrixXd::Zero(n, d);
  lin.C = tcpDeflectionRows(l, integratedStates(l, DriveMode::position), n);
  return lin;
}
}  // namespace detail

CABLESTIFF_INLINE MechanismLoopLinearization linearizeStructure(const Mechanism<double>& m) {
  validate(m);
  const MechanismLayout l(m);
  const int P = l.directions * l.modes;  // the modes' positions come first, then their rates
  MechanismLoopLinearization lin = detail::structureShaped(l);
  for (int j = 0; j < l.directions; ++j)
    for (int n = 0; n < l.modes; ++n) {
      const StructureMode<double>& q = m.directions[static_cast<std::size_t>(j)].modes[static_cast<std::size_t>(n)];
      const int p = j * l.modes + n;
      lin.A(p, P + p) = 1.0;
      lin.A(P + p, p) = -q.stiffness / q.mass;
      lin.A(P + p, P + p) = -q.damping / q.mass;
      lin.B[2](P + p, j) = -q.participation / q.mass;
      lin.B_force(P + p, j) = 1.0 / q.mass;
    }
  return lin;
}

CABLESTIFF_INLINE MechanismLoopLinearization linearizeHeldDrives(const Mechanism<double>& m,
                                                                 const Eigen::VectorXd& tensions) {
  using J = AutoDiff<16>;
  const MechanismRest<double> rest = mechanismRest(m, tensions);
  const MechanismLayout l(m);
  const Eigen::VectorXi states = integratedStates(l, DriveMode::position);
  const int n = static_cast<int>(states.size()), d = l.directions;
  const Mechanism<J> mj = m.cast<J>();
  MechanismData<J> data(mj);
  MechanismInput<J> u(mj);
  u.drive_mode = DriveMode::position;  // the drives at their rest angles, at rest
  DynamicVector<J> s(l.states()), ds(l.states());
  // The variables: the structure's states, then the cart's position, rate and
  // acceleration, then the tip force.
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(n + 4 * d);
  for (int k = 0; k < n; ++k) v0[k] = rest.state[states[k]];
  DynamicVector<J>* inputs[4] = {&u.cart, &u.cart_rate, &u.cart_acceleration, &u.tip_force};
  const auto rate = [&](const DynamicVector<J>& v) {
    for (int k = 0; k < l.states(); ++k) s[k] = J(rest.state[k]);
    for (int k = 0; k < n; ++k) s[states[k]] = v[k];
    for (int p = 0; p < 4; ++p)
      for (int j = 0; j < d; ++j) (*inputs[p])[j] = v[n + p * d + j];
    mechanismRhs(mj, data, s, u, ds);
    DynamicVector<J> structure(n);
    for (int k = 0; k < n; ++k) structure[k] = ds[states[k]];
    return structure;
  };
  const Eigen::MatrixXd jacobian = jacobianInPasses<16>(rate, v0);
  MechanismLoopLinearization lin = detail::structureShaped(l);
  lin.A = jacobian.leftCols(n);
  for (int p = 0; p < 3; ++p) lin.B[static_cast<std::size_t>(p)] = jacobian.middleCols(n + p * d, d);
  lin.B_force = jacobian.rightCols(d);
  return lin;
}

}  // namespace cablestiff
