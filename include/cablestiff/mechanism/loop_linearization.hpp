#pragma once
/// @file mechanism/loop_linearization.hpp
/// The continuous loop of a mechanism under the generic cascade, linearised at its
/// pre-loaded rest (docs/mechanisms.md, "Frequency responses"):
///   x' = A x + sum_k B_k r^(k) + B_f f_tip,   TCP = x_d + C x,
/// with r^(k) the reference's k-th derivative (k = 0..3) and f_tip an external tip force,
/// all d-vectors. The Jacobians are exact: the loop's rate on jets (its plant, cascade
/// and observer cast to Jet<double, K>, K the loop's n states rounded up to a multiple of
/// 16), each state entry, each entry of the reference's parts and of the tip force one of
/// the variables, K at a time. From it, as d x d
/// matrices at s = j 2 pi f:
///   reference to TCP   H(s) = I + C (sI - A)^-1 (B_0 + s B_1 + s^2 B_2 + s^3 B_3),
///   TCP compliance     G(s) = C (sI - A)^-1 B_f [m/N].
/// The state is the loop's: the plant's, the filters', and a continuous observer's
/// estimate where the laws see one.

#include <complex>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cablestiff/compiled.hpp"
#include "cablestiff/jacobian.hpp"
#include "cablestiff/jet.hpp"
#include "cablestiff/mechanism/continuous_loop.hpp"
#include "cablestiff/mechanism/tension_distribution.hpp"

namespace cablestiff {

/// A reference held at given values (the loops a linearisation holds at the rest).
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
/// Whether O is an observer a loop on jets can take: O::cast<J>() gives it on jets, as
/// ContinuousMechanismObserver's.
template <class O, class J, class = void>
struct castsToJets : std::false_type {};
template <class O, class J>
struct castsToJets<O, J, std::void_t<decltype(std::declval<const O&>().template cast<J>())>> : std::true_type {};

/// C (d x n): the TCP's deflection from the cart, w_j = sum_n q_jn, for a linearisation
/// whose state entry k is the layout's entry states[k] (its other entries: none of the
/// modes' positions).
inline Eigen::MatrixXd tcpDeflectionRows(const MechanismLayout& l, const Eigen::VectorXi& states, int n) {
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(l.directions, n);
  for (Eigen::Index k = 0; k < states.size(); ++k)
    if (states[k] >= l.cables && states[k] < l.positions()) C((states[k] - l.cables) / l.modes, k) = 1.0;
  return C;
}

/// The jets a loop of n states is differentiated on: n rounded up to a multiple of 16, so
/// that loops of similar size share one instantiation of the laws on jets.
template <int n>
using LoopJet = Jet<double, (n + 15) / 16 * 16>;

/// The linearisation of `jets` (a MechanismLoop on LoopJet) at its rest.
template <class JetLoop>
MechanismLoopLinearization linearizeLoop(JetLoop& jets) {
  using J = typename JetLoop::State::Scalar;
  constexpr int n = JetLoop::size, K = J::Derivatives::RowsAtCompileTime;
  const MechanismLayout l(jets.plant());
  const int d = l.directions, extra = 5 * d;  // x_d and its three derivatives, the tip force
  // The variables: the loop's state, the reference's four parts, the tip force.
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(n + extra);
  {
    const typename JetLoop::State rest = jets.restState();
    for (int k = 0; k < n; ++k) v0[k] = rest[k].value();
  }
  const auto rate = [&](const DynamicVector<J>& v) {
    const typename JetLoop::State x = v.template head<n>();
    typename JetLoop::Reference r(d);
    DynamicVector<J>* parts[4] = {&r.x, &r.dx, &r.ddx, &r.dddx};
    for (int p = 0; p < 4; ++p)
      for (int j = 0; j < d; ++j) (*parts[p])[j] = v[n + p * d + j];
    for (int j = 0; j < d; ++j) jets.tipForce()[j] = v[n + 4 * d + j];
    typename JetLoop::State dx;
    if (!jets.rate(x, r, dx)) {
      Eigen::VectorXd w(d);
      for (int j = 0; j < d; ++j) w[j] = jets.output().wrench[j].value();
      throw infeasibleTensions(w, jets.cascade().settings().bounds);
    }
    return dx;
  };
  const Eigen::MatrixXd jacobian = jacobianInPasses<K>(rate, v0);
  MechanismLoopLinearization lin;
  lin.A = jacobian.leftCols(n);
  for (int p = 0; p < 4; ++p) lin.B.push_back(jacobian.middleCols(n + p * d, d));
  lin.B_force = jacobian.rightCols(d);
  lin.C = tcpDeflectionRows(l, integratedStates(l, JetLoop::mode), n);
  return lin;
}
}  // namespace detail

/// Linearises plant + cascade at the rest of the cascade's distribution.
/// @tparam PlantSize, FilterSize, Mode as MechanismLoop.
template <int PlantSize, int FilterSize, DriveMode Mode = DriveMode::torque>
MechanismLoopLinearization linearizeMechanismLoop(const Mechanism<double>& plant, const MechanismCascade& cascade) {
  using J = detail::LoopJet<PlantSize + FilterSize>;
  const TipReference unused(plant.directionCount());  // the loop's rate takes the reference on jets
  MechanismLoop<PlantSize, FilterSize, HeldTipReference, Mode, 0, ContinuousMechanismObserver, J> jets(
      plant.cast<J>(), BasicMechanismCascade<J>(cascade.model().cast<J>(), cascade.settings()),
      HeldTipReference{&unused});
  return detail::linearizeLoop(jets);
}

/// The same with the laws on the estimate of a continuous observer (the loop's state then
/// ends in the estimate, at the observer's rest); the observer is differentiated on jets
/// (its cast<J>(), as ContinuousMechanismObserver's).
/// @tparam PlantSize, FilterSize, Mode, EstimateSize as MechanismLoop.
template <int PlantSize, int FilterSize, DriveMode Mode, int EstimateSize, class Observer>
MechanismLoopLinearization linearizeMechanismLoop(const Mechanism<double>& plant, const MechanismCascade& cascade,
                                                  const Observer& observer) {
  using J = detail::LoopJet<PlantSize + FilterSize + EstimateSize>;
  static_assert(detail::castsToJets<Observer, J>::value,
                "cablestiff: linearizeMechanismLoop differentiates the loop on jets: its observer needs cast<J>() "
                "giving the observer on Jet<double, K>, as ContinuousMechanismObserver's");
  using JetObserver = decltype(observer.template cast<J>());
  const TipReference unused(plant.directionCount());  // the loop's rate takes the reference on jets
  MechanismLoop<PlantSize, FilterSize, HeldTipReference, Mode, EstimateSize, JetObserver, J> jets(
      plant.cast<J>(), BasicMechanismCascade<J>(cascade.model().cast<J>(), cascade.settings()),
      observer.template cast<J>(), HeldTipReference{&unused});
  return detail::linearizeLoop(jets);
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
