#pragma once
/// @file mechanism/loop_linearization.hpp
/// The continuous loop of a mechanism under the generic cascade, linearised at its
/// pre-loaded rest (docs/mechanisms.md, "Frequency responses"):
///   x' = A x + sum_k B_k r^(k) + B_f f_tip,   TCP = x_d + C x,
/// with r^(k) the reference's k-th derivative (k = 0..3) and f_tip an external tip force,
/// all d-vectors. The Jacobians are central differences of the loop's right-hand side (the
/// cascade is written in double): steps of 1e-7 max(1, |x|), whose truncation and
/// rounding errors stay below 1e-9 relative here. From it, as d x d matrices at
/// s = j 2 pi f:
///   reference to TCP   H(s) = I + C (sI - A)^-1 (B_0 + s B_1 + s^2 B_2 + s^3 B_3),
///   TCP compliance     G(s) = C (sI - A)^-1 B_f [m/N].
/// The state is the loop's: the plant's, the filters', and a continuous observer's
/// estimate where the laws see one.

#include <complex>
#include <vector>

#include <Eigen/Core>

#include "cablestiff/compiled.hpp"
#include "cablestiff/mechanism/continuous_loop.hpp"

namespace cablestiff {

/// A reference held at given values (the linearisation perturbs them).
struct HeldTipReference {
  const TipReference* held;
  void operator()(double /*t*/, TipReference& r) const { r = *held; }
};

struct MechanismLoopLinearization {
  Eigen::MatrixXd A;                 ///< n x n [1/s]
  std::vector<Eigen::MatrixXd> B;    ///< B_0..B_3, n x d each, per derivative of the reference
  Eigen::MatrixXd B_force;           ///< n x d [per N]
  Eigen::MatrixXd C;                 ///< d x n: the TCP's deflection from the cart
};

namespace detail {
/// The linearisation of `loop` (a MechanismLoop on the reference `r`, held at zero) at
/// its rest.
template <class Loop>
MechanismLoopLinearization linearizeLoop(Loop& loop, TipReference& r, int plant_size) {
  using State = typename Loop::State;
  constexpr int n = Loop::size;
  const MechanismLayout l(loop.plant());
  const int d = l.directions;
  const State x0 = loop.restState();
  auto f = [&](const State& x) {
    State dx;
    loop.rhs(0.0, x, dx);
    return dx;
  };
  auto step = [](double v) { return 1e-7 * std::max(1.0, std::abs(v)); };
  MechanismLoopLinearization lin;
  lin.A.resize(n, n);
  for (int k = 0; k < n; ++k) {
    State xp = x0, xm = x0;
    const double h = step(x0[k]);
    xp[k] += h, xm[k] -= h;
    lin.A.col(k) = (f(xp) - f(xm)) / (2 * h);
  }
  Eigen::VectorXd* parts[4] = {&r.x, &r.dx, &r.ddx, &r.dddx};
  for (Eigen::VectorXd* part : parts) {
    Eigen::MatrixXd Bk(n, d);
    for (int j = 0; j < d; ++j) {
      const double h = 1e-7;
      (*part)[j] = h;
      const State fp = f(x0);
      (*part)[j] = -h;
      const State fm = f(x0);
      (*part)[j] = 0;
      Bk.col(j) = (fp - fm) / (2 * h);
    }
    lin.B.push_back(Bk);
  }
  lin.B_force.resize(n, d);
  for (int j = 0; j < d; ++j) {
    const double h = 1e-4;  // [N]: the tip force enters linearly
    loop.tipForce()[j] = h;
    const State fp = f(x0);
    loop.tipForce()[j] = -h;
    const State fm = f(x0);
    loop.tipForce()[j] = 0;
    lin.B_force.col(j) = (fp - fm) / (2 * h);
  }
  lin.C = Eigen::MatrixXd::Zero(d, n);
  const Eigen::VectorXi states = integratedStates(l, Loop::mode);
  for (int k = 0; k < plant_size; ++k)
    if (states[k] >= l.cables && states[k] < l.positions()) lin.C((states[k] - l.cables) / l.modes, k) = 1.0;
  return lin;
}
}  // namespace detail

/// Linearises plant + cascade at the rest of the cascade's distribution.
/// @tparam PlantSize, FilterSize, Mode as MechanismLoop.
template <int PlantSize, int FilterSize, DriveMode Mode = DriveMode::torque>
MechanismLoopLinearization linearizeMechanismLoop(const Mechanism<double>& plant, const MechanismCascade& cascade) {
  TipReference r(plant.directionCount());
  MechanismLoop<PlantSize, FilterSize, HeldTipReference, Mode> loop(plant, cascade, HeldTipReference{&r});
  return detail::linearizeLoop(loop, r, PlantSize);
}

/// The same with the laws on the estimate of a continuous observer (the loop's state then
/// ends in the estimate, at the observer's rest).
/// @tparam PlantSize, FilterSize, Mode, EstimateSize as MechanismLoop.
template <int PlantSize, int FilterSize, DriveMode Mode, int EstimateSize, class Observer>
MechanismLoopLinearization linearizeMechanismLoop(const Mechanism<double>& plant, const MechanismCascade& cascade,
                                                  const Observer& observer) {
  TipReference r(plant.directionCount());
  MechanismLoop<PlantSize, FilterSize, HeldTipReference, Mode, EstimateSize, Observer> loop(plant, cascade, observer,
                                                                                           HeldTipReference{&r});
  return detail::linearizeLoop(loop, r, PlantSize);
}

/// H(j 2 pi f), reference to TCP, d x d.
CABLESTIFF_INLINE Eigen::MatrixXcd referenceToTcp(const MechanismLoopLinearization& lin, double f_hz);

/// G(j 2 pi f), tip force to TCP, d x d [m/N].
CABLESTIFF_INLINE Eigen::MatrixXcd tcpCompliance(const MechanismLoopLinearization& lin, double f_hz);

/// The loop's slowest decay rate, max Re(eig A) [1/s]: negative where it is stable.
CABLESTIFF_INLINE double largestRealPart(const MechanismLoopLinearization& lin);

}  // namespace cablestiff

#ifndef CABLESTIFF_COMPILED
#include "cablestiff/mechanism/loop_linearization-inl.hpp"
#endif
