#pragma once
/// @file linearize.hpp
/// Linearisation dx/dt = A dx + B du of a function of state and input by automatic
/// differentiation (jacobian.hpp), and the plant variants linearised.

#include <type_traits>

#include <Eigen/Core>

#include "cablestiff/jacobian.hpp"
#include "cablestiff/plant.hpp"

namespace cablestiff {

/// A linear model dx/dt = A dx + B du about an operating point.
template <int N, int M>
struct Linearization {
  Eigen::Matrix<double, N, N> A;
  Eigen::Matrix<double, N, M> B;
};

/// Linearises dx/dt = f(x, u) at (x0, u0): A = df/dx, B = df/du.
/// @param f callable `f(const Matrix<S, N, 1>& x, const Matrix<S, M, 1>& u) -> Matrix<S, N, 1>`
template <int N, int M, class F>
Linearization<N, M> linearize(F&& f, const Eigen::Matrix<double, N, 1>& x0,
                              const Eigen::Matrix<double, M, 1>& u0) {
  Eigen::Matrix<double, N + M, 1> z;
  z << x0, u0;
  const Eigen::Matrix<double, N, N + M> J = jacobian<N + M>(
      [&](const auto& za) {
        return f(Eigen::Matrix<typename std::decay_t<decltype(za)>::Scalar, N, 1>(za.template head<N>()),
                 Eigen::Matrix<typename std::decay_t<decltype(za)>::Scalar, M, 1>(za.template tail<M>()));
      },
      z);
  return {J.template leftCols<N>(), J.template rightCols<M>()};
}

/// Beam alone linearised; inputs u = (x, x', f_tip).
inline Linearization<2, 3> linearizeBeamAlone(const Parameters<double>& p,
                                              const TipState<double>& s,
                                              const CartInput<double>& cart = {}) {
  return linearize(
      [&](const auto& x, const auto& u) {
        using S = typename std::decay_t<decltype(x)>::Scalar;
        return beamAloneRhs(p.cast<S>(), TipState<S>(x), CartInput<S>{u[0], u[1], u[2]});
      },
      s, Eigen::Vector3d(cart.x, cart.dx, cart.f_tip));
}

/// Beam with cables and drives locked at (phi1, phi2) linearised; inputs u = (x, x', f_tip).
inline Linearization<2, 3> linearizeLockedCables(const Parameters<double>& p,
                                                 const TipState<double>& s, double phi1,
                                                 double phi2, const CartInput<double>& cart = {}) {
  return linearize(
      [&](const auto& x, const auto& u) {
        using S = typename std::decay_t<decltype(x)>::Scalar;
        return lockedCablesRhs(p.cast<S>(), TipState<S>(x), CartInput<S>{u[0], u[1], u[2]},
                               S(phi1), S(phi2));
      },
      s, Eigen::Vector3d(cart.x, cart.dx, cart.f_tip));
}

/// Position-mode plant linearised; inputs u = (x, x', f_tip, phi1, phi1', phi2, phi2').
inline Linearization<2, 7> linearizePositionMode(const Parameters<double>& p,
                                                 const TipState<double>& s,
                                                 const CartInput<double>& cart,
                                                 const DriveMotion<double>& d) {
  Eigen::Matrix<double, 7, 1> u0;
  u0 << cart.x, cart.dx, cart.f_tip, d.phi1, d.dphi1, d.phi2, d.dphi2;
  return linearize(
      [&](const auto& x, const auto& u) {
        using S = typename std::decay_t<decltype(x)>::Scalar;
        return positionModeRhs(p.cast<S>(), TipState<S>(x), CartInput<S>{u[0], u[1], u[2]},
                               DriveMotion<S>{u[3], u[4], u[5], u[6]});
      },
      s, u0);
}

/// Torque-mode plant linearised; inputs u = (x, x', f_tip, i1, i2).
inline Linearization<6, 5> linearizeTorqueMode(const Parameters<double>& p,
                                               const PlantState<double>& s,
                                               const CartInput<double>& cart,
                                               const DriveCurrents<double>& i) {
  Eigen::Matrix<double, 5, 1> u0;
  u0 << cart.x, cart.dx, cart.f_tip, i.i1, i.i2;
  return linearize(
      [&](const auto& x, const auto& u) {
        using S = typename std::decay_t<decltype(x)>::Scalar;
        return torqueModeRhs(p.cast<S>(), PlantState<S>(x), CartInput<S>{u[0], u[1], u[2]},
                             DriveCurrents<S>{u[3], u[4]});
      },
      s, u0);
}

}  // namespace cablestiff
