#pragma once
/// @file analysis/loop_linearization.hpp
/// The continuous closed loop (control/continuous_loop.hpp) linearised with the reference
/// resting at 0: its right-hand side, its own equilibrium, its Jacobian, and the Jacobians
/// with respect to the reference, the actuator injections, the tip force and of the
/// computed actuator signals (LoopJacobians), all exact by automatic differentiation
/// (jacobian.hpp). Needs only Eigen; a header of its own, so that a translation unit that
/// simulates does not compile the linearisation.

#include <Eigen/Core>
#include <Eigen/LU>

#include "cablestiff/jacobian.hpp"
#include "cablestiff/compiled.hpp"
#include "cablestiff/control/continuous_loop.hpp"
#include "cablestiff/newton.hpp"

namespace cablestiff {

namespace detail {
template <DriveMode Mode, template <DriveMode> class ObserverOf>
Eigen::MatrixXd linearizeLoop(const Parameters<double>& plant, const LoopSettings& o,
                              const Eigen::VectorXd& x) {
  using Loop = ContinuousLoop<Mode, TrajectoryRef, ObserverOf<Mode>>;
  constexpr int N = Loop::size;
  const TrajectoryRef rest = restingReference();
  const Loop loop = makeContinuousLoop<Mode, ObserverOf>(plant, o, rest);
  return jacobian<N>(
      [&](const auto& z) {
        using S = typename std::decay_t<decltype(z)>::Scalar;
        Eigen::Matrix<S, N, 1> d;
        loop.rhs(0.0, Eigen::Matrix<S, N, 1>(z), d);
        return d;
      },
      typename Loop::State(x));
}

template <DriveMode Mode, template <DriveMode> class ObserverOf>
Eigen::VectorXd loopRate(const Parameters<double>& plant, const LoopSettings& o,
                         const Eigen::VectorXd& x) {
  using Loop = ContinuousLoop<Mode, TrajectoryRef, ObserverOf<Mode>>;
  const TrajectoryRef rest = restingReference();
  typename Loop::State d;
  makeContinuousLoop<Mode, ObserverOf>(plant, o, rest).rhs(0.0, typename Loop::State(x), d);
  return d;
}

template <DriveMode Mode, template <DriveMode> class ObserverOf>
Eigen::VectorXd loopEquilibrium(const Parameters<double>& plant, const LoopSettings& o) {
  return newton(
      initialLoopState<ObserverOf>(plant, o),
      [&](const Eigen::VectorXd& x) { return loopRate<Mode, ObserverOf>(plant, o, x); },
      [&](const Eigen::VectorXd& x) { return linearizeLoop<Mode, ObserverOf>(plant, o, x); }, 1e-14, 50,
      "the closed-loop equilibrium");
}
}  // namespace detail

/// Jacobian of the continuous closed loop (plant, filters, observer) at loop state x with
/// the reference resting at 0, exact by automatic differentiation.
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
Eigen::MatrixXd linearizeLoop(const Parameters<double>& plant, const LoopSettings& o,
                                     const Eigen::VectorXd& x) {
  return detail::dispatchMode(o, [&](auto mode) {
    return detail::linearizeLoop<decltype(mode)::value, ObserverOf>(plant, o, x);
  });
}

/// The right-hand side of the continuous closed loop at loop state x with the reference
/// resting at 0.
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
Eigen::VectorXd loopRate(const Parameters<double>& plant, const LoopSettings& o,
                                const Eigen::VectorXd& x) {
  return detail::dispatchMode(o, [&](auto mode) {
    return detail::loopRate<decltype(mode)::value, ObserverOf>(plant, o, x);
  });
}

/// The continuous loop's own equilibrium with the reference resting at 0 (with a controller
/// model that differs from the plant it differs from the pre-loaded rest): Newton's method
/// from initialLoopState() with the exact Jacobian.
/// @throws std::runtime_error if it does not converge.
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
Eigen::VectorXd loopEquilibrium(const Parameters<double>& plant,
                                       const LoopSettings& o) {
  return detail::dispatchMode(o, [&](auto mode) {
    return detail::loopEquilibrium<decltype(mode)::value, ObserverOf>(plant, o);
  });
}

/// Jacobians of the continuous loop at state x with respect to the state, the reference
/// (x_nd and three derivatives), the actuator injections, the tip force and the computed
/// actuator signals.
struct LoopJacobians {
  Eigen::MatrixXd A;       ///< df/dx
  Eigen::MatrixXd Bref;    ///< df/d(x_nd, x_nd', x_nd'', x_nd''')
  Eigen::MatrixXd Binj;    ///< df/d(inj i1, i2, phi1d, dphi1d, ddphi1d, phi2d, dphi2d, ddphi2d)
  Eigen::VectorXd Bforce;  ///< df/d(tip force) [per N]
  Eigen::MatrixXd K;  ///< d(computed i1, i2, phi1d, phi1d', phi1d'', phi2d, phi2d', phi2d'')/dx
  int xn_index;       ///< where x_n sits in the loop state
};

namespace detail {
template <DriveMode Mode, template <DriveMode> class ObserverOf>
LoopJacobians loopJacobians(const Parameters<double>& plant, const LoopSettings& o,
                            const Eigen::VectorXd& x) {
  using Loop = ContinuousLoop<Mode, TrajectoryRef, ObserverOf<Mode>>;
  constexpr int N = Loop::size;
  constexpr int M = N + 13;
  const TrajectoryRef rest = restingReference();
  const Loop loop = makeContinuousLoop<Mode, ObserverOf>(plant, o, rest);
  Eigen::Matrix<double, M, 1> z = Eigen::Matrix<double, M, 1>::Zero();
  z.template head<N>() = x;
  const Eigen::Matrix<double, N + 8, M> J = jacobian<M>(
      [&](const auto& za) {
        using S = typename std::decay_t<decltype(za)>::Scalar;
        const Eigen::Matrix<S, N, 1> xs = za.template head<N>();
        const ReferenceOf<S> r{za[N], za[N + 1], za[N + 2], za[N + 3]};
        ActuatorInjection<S> inj;
        inj.i1 = za[N + 4], inj.i2 = za[N + 5];
        inj.phi1d = za[N + 6], inj.dphi1d = za[N + 7], inj.ddphi1d = za[N + 8];
        inj.phi2d = za[N + 9], inj.dphi2d = za[N + 10], inj.ddphi2d = za[N + 11];
        Eigen::Matrix<S, N, 1> dx;
        const CascadeOutput<S> out =
            loop.dynamics(modelAs<S>(loop.model), xs, r, inj, dx, za[N + 12]);
        Eigen::Matrix<S, N + 8, 1> y;
        y << dx, out.computed.i1, out.computed.i2, xs[Loop::filters], out.rates[0], out.ddphi1d,
            xs[Loop::filters + 1], out.rates[1], out.ddphi2d;
        return y;
      },
      z);
  LoopJacobians L;
  L.A = J.template topLeftCorner<N, N>();
  L.Bref = J.template block<N, 4>(0, N);
  L.Binj = J.template block<N, 8>(0, N + 4);
  L.Bforce = J.template block<N, 1>(0, N + 12);
  L.K = J.template bottomLeftCorner<8, N>();
  L.xn_index = Mode == DriveMode::torque ? idx::xn : 0;
  return L;
}
}  // namespace detail

/// The continuous loop's Jacobians at loop state x, the reference resting at 0, exact by
/// automatic differentiation.
template <template <DriveMode> class ObserverOf = LuenbergerObserver>
LoopJacobians loopJacobians(const Parameters<double>& plant, const LoopSettings& o,
                                   const Eigen::VectorXd& x) {
  return detail::dispatchMode(o, [&](auto mode) {
    return detail::loopJacobians<decltype(mode)::value, ObserverOf>(plant, o, x);
  });
}

/// The loop linearisation of one drive mode and observer (compiled.hpp).
#define CABLESTIFF_LOOP_LINEARIZATION_INSTANCES(EXTERN, MODE, OBSERVER)                              \
  EXTERN template Eigen::MatrixXd detail::linearizeLoop<MODE, OBSERVER>(                             \
      const Parameters<double>&, const LoopSettings&, const Eigen::VectorXd&);              \
  EXTERN template Eigen::VectorXd detail::loopRate<MODE, OBSERVER>(                                  \
      const Parameters<double>&, const LoopSettings&, const Eigen::VectorXd&);              \
  EXTERN template Eigen::VectorXd detail::loopEquilibrium<MODE, OBSERVER>(const Parameters<double>&, \
                                                                      const LoopSettings&); \
  EXTERN template LoopJacobians detail::loopJacobians<MODE, OBSERVER>(                               \
      const Parameters<double>&, const LoopSettings&, const Eigen::VectorXd&);
#ifdef CABLESTIFF_COMPILED
CABLESTIFF_FOR_EACH_LOOP(CABLESTIFF_LOOP_LINEARIZATION_INSTANCES, extern)
#endif

}  // namespace cablestiff
