#pragma once
/// @file mechanism/loop_linearization-inl.hpp
/// The definitions of mechanism/loop_linearization.hpp that are not templates: included
/// by that header for header-only use, compiled once into cablestiff::compiled otherwise
/// (compiled.hpp).

#include <algorithm>
#include <complex>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "cablestiff/mechanism/loop_linearization.hpp"

namespace cablestiff {

namespace detail {
/// C (s I - A)^-1 B, the TCP's response to the inputs B at s.
inline Eigen::MatrixXcd tcpResponse(const MechanismLoopLinearization& lin, std::complex<double> s,
                                    const Eigen::MatrixXcd& B) {
  const Eigen::Index n = lin.A.rows();
  const Eigen::MatrixXcd M = s * Eigen::MatrixXcd::Identity(n, n) - lin.A.cast<std::complex<double>>();
  return lin.C.cast<std::complex<double>>() * Eigen::PartialPivLU<Eigen::MatrixXcd>(M).solve(B);
}
}  // namespace detail

/// H(j 2 pi f), reference to TCP, d x d.
CABLESTIFF_INLINE Eigen::MatrixXcd referenceToTcp(const MechanismLoopLinearization& lin, double f_hz) {
  const std::complex<double> s(0.0, 2 * 3.14159265358979323846 * f_hz);
  Eigen::MatrixXcd B = lin.B[0].cast<std::complex<double>>();
  std::complex<double> sk = 1.0;
  for (std::size_t k = 1; k < lin.B.size(); ++k) B += (sk *= s) * lin.B[k].cast<std::complex<double>>();
  return Eigen::MatrixXcd::Identity(lin.C.rows(), lin.C.rows()) + detail::tcpResponse(lin, s, B);
}

/// G(j 2 pi f), tip force to TCP, d x d [m/N].
CABLESTIFF_INLINE Eigen::MatrixXcd tcpCompliance(const MechanismLoopLinearization& lin, double f_hz) {
  const std::complex<double> s(0.0, 2 * 3.14159265358979323846 * f_hz);
  return detail::tcpResponse(lin, s, lin.B_force.cast<std::complex<double>>());
}

/// The loop's slowest decay rate, max Re(eig A) [1/s]: negative where it is stable.
CABLESTIFF_INLINE double largestRealPart(const MechanismLoopLinearization& lin) {
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(lin.A, false).eigenvalues();
  double worst = -std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < ev.size(); ++k) worst = std::max(worst, ev[k].real());
  return worst;
}

}  // namespace cablestiff
