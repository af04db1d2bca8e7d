#pragma once
/// @file newton.hpp
/// Newton's method for a residual's root, with the Jacobian the caller supplies: the
/// equilibria of the loops (analysis/loop_linearization.hpp, law_linearization.hpp) and
/// the sampled loop's fixed point (analysis/sampled_loop.hpp).

#include <algorithm>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <Eigen/LU>

namespace cablestiff {

/// x with residual(x) = 0 by Newton's method from x: each step solves jacobian(x) dx =
/// -residual(x) by full-pivoting LU and stops after the step with |dx|_inf below
/// tol max(1, |x|_inf).
/// @throws std::runtime_error naming `what` if that takes more than max_steps steps.
template <class Vector, class Residual, class Jacobian>
Vector newton(Vector x, const Residual& residual, const Jacobian& jacobian, double tol, int max_steps,
              const std::string& what) {
  for (int it = 0; it < max_steps; ++it) {
    const Vector dx = jacobian(x).fullPivLu().solve(-residual(x));
    x += dx;
    if (dx.template lpNorm<Eigen::Infinity>() < tol * std::max(1.0, x.template lpNorm<Eigen::Infinity>())) return x;
  }
  throw std::runtime_error("cablestiff: " + what + " did not converge in " + std::to_string(max_steps) +
                           " Newton steps");
}

}  // namespace cablestiff
