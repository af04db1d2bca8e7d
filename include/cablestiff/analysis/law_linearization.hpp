#pragma once
/// @file analysis/law_linearization.hpp
/// The loop of a continuous law of one's own (control/continuous_law.hpp) linearised with
/// the reference resting at 0: its equilibrium, its Jacobian and its dynamic compliance at
/// the TCP, exact by automatic differentiation (jacobian.hpp). Needs only Eigen.

#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <Eigen/LU>

#include "cablestiff/analysis/linear.hpp"
#include "cablestiff/control/continuous_law.hpp"
#include "cablestiff/control/continuous_loop.hpp"
#include "cablestiff/jacobian.hpp"
#include "cablestiff/newton.hpp"

namespace cablestiff {

namespace detail {
/// @throws std::invalid_argument if x is not a state of Law's loop.
template <class Law>
void checkLawLoopSize(const Eigen::VectorXd& x) {
  constexpr int N = LawLoop<Law, TrajectoryRef>::size;
  if (x.size() != N)
    throw std::invalid_argument("cablestiff: a law's loop state has " + std::to_string(N) + " entries, got " +
                                std::to_string(x.size()));
}

/// d(rhs)/d(x, f_tip) of a law's loop at x, the reference resting at 0: the state's
/// columns, then the tip force's [per N].
template <class Law>
Eigen::MatrixXd lawLoopJacobian(const Parameters<double>& plant, const Law& law, const Eigen::VectorXd& x) {
  using Loop = LawLoop<Law, TrajectoryRef>;
  constexpr int N = Loop::size;
  checkLawLoopSize<Law>(x);
  const TrajectoryRef rest = restingReference();
  const Loop loop = makeLawLoop(plant, law, rest);
  Eigen::Matrix<double, N + 1, 1> z = Eigen::Matrix<double, N + 1, 1>::Zero();
  z.template head<N>() = x;
  return jacobian<N + 1>(
      [&](const auto& za) {
        using S = typename std::decay_t<decltype(za)>::Scalar;
        Eigen::Matrix<S, N, 1> d;
        loop.dynamics(0.0, Eigen::Matrix<S, N, 1>(za.template head<N>()), ReferenceOf<S>{}, S(za[N]), d);
        return d;
      },
      z);
}
}  // namespace detail

/// Jacobian of the loop of `law` on `plant` at loop state x (plant, then the law's
/// states), the reference resting at 0.
template <class Law>
Eigen::MatrixXd linearizeLawLoop(const Parameters<double>& plant, const Law& law, const Eigen::VectorXd& x) {
  const Eigen::MatrixXd J = detail::lawLoopJacobian(plant, law, x);
  return J.leftCols(J.rows());
}

/// The loop's own equilibrium with the reference resting at 0: Newton's method from x0
/// with the exact Jacobian.
/// @throws std::invalid_argument for an x0 of the wrong size; std::runtime_error if it
///         does not converge in 50 steps.
template <class Law>
Eigen::VectorXd lawLoopEquilibrium(const Parameters<double>& plant, const Law& law, const Eigen::VectorXd& x0) {
  using Loop = LawLoop<Law, TrajectoryRef>;
  detail::checkLawLoopSize<Law>(x0);
  const TrajectoryRef rest = restingReference();
  const Loop loop = makeLawLoop(plant, law, rest);
  return newton(
      x0,
      [&](const Eigen::VectorXd& x) {
        typename Loop::State d;
        loop.rhs(0.0, typename Loop::State(x), d);
        return Eigen::VectorXd(d);
      },
      [&](const Eigen::VectorXd& x) { return linearizeLawLoop(plant, law, x); }, 1e-14, 50,
      "the law's loop equilibrium");
}

/// The linearised loop of `law` from the tip force to x_n [m/N] (the dynamic compliance at
/// the TCP) at loop state x, the reference at rest.
template <class Law>
LinearModel lawComplianceModel(const Parameters<double>& plant, const Law& law, const Eigen::VectorXd& x) {
  const Eigen::MatrixXd J = detail::lawLoopJacobian(plant, law, x);
  const Eigen::Index n = J.rows();
  LinearModel m;
  m.A = J.leftCols(n);
  m.B.push_back(J.col(n));
  m.C = Eigen::RowVectorXd::Zero(n);
  m.C[Law::mode == DriveMode::torque ? idx::xn : 0] = 1.0;
  return m;
}

}  // namespace cablestiff
