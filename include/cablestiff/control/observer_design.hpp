#pragma once
/// @file control/observer_design.hpp
/// Observer gains by pole placement, free functions of a model's linearisation (dynamic-size
/// matrices, so that one instantiation of the linear algebra serves every model size).
/// The models are mechanical: the state x = (q, v) holds NQ measured coordinates q and
/// their rates v, optionally followed by further states (a disturbance estimate).
///   decoupledObserverGain:         continuous, A - L C with each coordinate's error at
///                                  s^2 + 2 zeta w_i s + w_i^2;
///   sampledDecoupledObserverGain:  the current estimator (predict with Phi, correct with
///                                  L), (I - L C) Phi with each coordinate's error at the
///                                  images z = exp(s Ts) of the same poles;
///   luenbergerObserverGain:        any error dynamics F, by Luenberger's Sylvester
///                                  equation T A - F T = G C, L = T^-1 G.
/// C = [I 0] throughout (the measured coordinates lead the state). Templated on a
/// floating-point Scalar (the poles are complex in it); every solve is by the
/// rank-revealing full-pivoting LU. Equations: docs/control.md, "The
/// observer".

#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>
#include <Eigen/LU>

#include "cablestiff/scalar.hpp"

namespace cablestiff {

/// Observer error poles: w [rad/s] per coordinate, common damping ratio (docs/control.md).
struct ObserverPoles {
  double w_phi1 = 378.0, w_phi2 = 454.0, w_xn = 529.0;
  double zeta = 0.5;
  /// The disturbance observer's tip-force pole s = -w_force [rad/s] (beyond the paper: a
  /// force estimate settling in about 4 / w_force = 13 ms, below the x_n poles).
  double w_force = 300.0;
};

namespace detail {
// The design's products are evaluated coefficient by coefficient and its solves column by
// column: for these small matrices Eigen's blocked matrix-product and triangular-matrix
// kernels gain nothing, and they would be compiled into every translation unit that
// designs an observer (docs/performance.md, "Build cost").
template <class A, class B>
DynamicMatrix<typename A::Scalar> product(const A& a, const B& b) {
  return a.lazyProduct(b);
}
template <class Scalar, class B>
DynamicMatrix<Scalar> solve(const Eigen::FullPivLU<DynamicMatrix<Scalar>>& lu, const B& b) {
  DynamicMatrix<Scalar> x(lu.cols(), b.cols());
  for (Eigen::Index j = 0; j < b.cols(); ++j) x.col(j) = lu.solve(DynamicVector<Scalar>(b.col(j)));
  return x;
}
template <class Scalar>
DynamicMatrix<Scalar> inverse(const DynamicMatrix<Scalar>& a) {
  return solve(Eigen::FullPivLU<DynamicMatrix<Scalar>>(a),
               DynamicMatrix<Scalar>::Identity(a.rows(), a.cols()));
}
}  // namespace detail

/// The continuous pole s = w (-zeta + j sqrt(1 - zeta^2)) of a second-order error [1/s].
template <class Scalar>
std::complex<Scalar> secondOrderPole(const Scalar& w, const Scalar& zeta) {
  using std::sqrt;
  return {-zeta * w, w * sqrt(Scalar(1) - zeta * zeta)};
}

/// The measurement matrix C = [I 0] of nq measured coordinates among n states.
template <class Scalar = double>
DynamicMatrix<Scalar> measuredCoordinates(int nq, int n) {
  DynamicMatrix<Scalar> C = DynamicMatrix<Scalar>::Zero(nq, n);
  C.leftCols(nq).setIdentity();
  return C;
}

/// Continuous decoupled pole placement for A = [0 I; Aq Av] (2 NQ states, NQ = w.size()):
/// Lq = diag(2 zeta w) + Av, Lv = diag(w^2) + Aq + Av Lq places the error of coordinate i
/// at s^2 + 2 zeta w_i s + w_i^2 exactly.
/// @param w  [rad/s] per coordinate; zeta [-]
template <class Scalar>
DynamicMatrix<Scalar> decoupledObserverGain(const DynamicMatrix<Scalar>& A,
                                            const DynamicVector<Scalar>& w, const Scalar& zeta) {
  const Eigen::Index nq = w.size();
  const DynamicMatrix<Scalar> Aq = A.bottomLeftCorner(nq, nq);   // -M^-1 K
  const DynamicMatrix<Scalar> Av = A.bottomRightCorner(nq, nq);  // -M^-1 D
  const DynamicMatrix<Scalar> Lq = DynamicMatrix<Scalar>((Scalar(2) * zeta * w).asDiagonal()) + Av;
  const DynamicMatrix<Scalar> Lv =
      DynamicMatrix<Scalar>(w.cwiseAbs2().asDiagonal()) + Aq + detail::product(Av, Lq);
  DynamicMatrix<Scalar> L(2 * nq, nq);
  L << Lq, Lv;
  return L;
}

/// Sampled decoupled pole placement for the current estimator x+ = Phi x, x = x+ + L (q - C x+)
/// with the one-step map Phi = [Pqq Pqv; Pvq Pvv] (2 NQ states): the predictor gain Lt puts
/// Phi - Lt C in decoupled companion form with the poles z = exp(s Ts) of
/// s^2 + 2 zeta w_i s + w_i^2 (z^2 - a_i z + b_i), and L = Phi^-1 Lt, since (I - L C) Phi
/// and Phi - Phi L C share their eigenvalues.
/// @param w [rad/s]; zeta [-]; Ts [s] (> 0)
template <class Scalar>
DynamicMatrix<Scalar> sampledDecoupledObserverGain(const DynamicMatrix<Scalar>& Phi,
                                                   const DynamicVector<Scalar>& w,
                                                   const Scalar& zeta, const Scalar& Ts) {
  const Eigen::Index nq = w.size();
  DynamicVector<Scalar> a(nq), b(nq);
  for (Eigen::Index i = 0; i < nq; ++i) {
    const std::complex<Scalar> z = std::exp(secondOrderPole(w[i], zeta) * Ts);
    a[i] = Scalar(2) * z.real();
    b[i] = std::norm(z);
  }
  const DynamicMatrix<Scalar> Pqq = Phi.topLeftCorner(nq, nq), Pqv = Phi.topRightCorner(nq, nq);
  const DynamicMatrix<Scalar> Pvq = Phi.bottomLeftCorner(nq, nq),
                              Pvv = Phi.bottomRightCorner(nq, nq);
  const DynamicMatrix<Scalar> PqvInv = detail::inverse(Pqv);
  const DynamicMatrix<Scalar> PvvPqvInv = detail::product(Pvv, PqvInv);
  DynamicMatrix<Scalar> Lt(2 * nq, nq);
  Lt.topRows(nq) = Pqq + detail::product(Pqv, PvvPqvInv) - DynamicMatrix<Scalar>(a.asDiagonal());
  Lt.bottomRows(nq) = Pvq -
                      detail::product(PvvPqvInv, DynamicMatrix<Scalar>(Pqq - Lt.topRows(nq))) +
                      DynamicMatrix<Scalar>(PqvInv * b.asDiagonal());
  return detail::solve(Eigen::FullPivLU<DynamicMatrix<Scalar>>(Phi), Lt);
}

/// Luenberger's construction: T solves T A - F T = G C, then A - T^-1 G C = T^-1 F T has
/// the eigenvalues of F (continuous: A the model's Jacobian; sampled: the one-step map,
/// and the current estimator's gain is A^-1 times the returned predictor gain).
/// @param A n x n, C nq x n, F n x n (the error dynamics wanted), G n x nq with (F, G) controllable
/// @throws std::invalid_argument if T is singular (the state is not observable with these poles).
template <class Scalar>
DynamicMatrix<Scalar> luenbergerObserverGain(const DynamicMatrix<Scalar>& A,
                                             const DynamicMatrix<Scalar>& C,
                                             const DynamicMatrix<Scalar>& F,
                                             const DynamicMatrix<Scalar>& G) {
  const Eigen::Index n = A.rows();
  // vec(T A - F T) = (A^T (x) I - I (x) F) vec(T), column-major vec.
  DynamicMatrix<Scalar> K = DynamicMatrix<Scalar>::Zero(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      K.block(i * n, j * n, n, n).diagonal().setConstant(A(j, i));
      if (i == j) K.block(i * n, j * n, n, n) -= F;
    }
  const DynamicMatrix<Scalar> GC = detail::product(G, C);
  const DynamicMatrix<Scalar> t =
      detail::solve(Eigen::FullPivLU<DynamicMatrix<Scalar>>(K),
                    Eigen::Map<const DynamicMatrix<Scalar>>(GC.data(), n * n, 1));
  const Eigen::FullPivLU<DynamicMatrix<Scalar>> T(
      Eigen::Map<const DynamicMatrix<Scalar>>(t.data(), n, n));
  if (!T.isInvertible())
    throw std::invalid_argument(
        "cablestiff: observer: T A - F T = G C has no invertible solution T: the state "
        "is not observable with these poles");
  return detail::solve(T, G);
}

/// The error dynamics F, G of luenbergerObserverGain that give measured coordinate i the
/// monic characteristic polynomial of degree `degree[i]` with coefficients `poly.row(i)`
/// (lowest first, the leading 1 left out): F block diagonal, one companion block per
/// coordinate in order, G feeding each block's last row from its coordinate. The degrees
/// add up to the state's size (2 per mechanical coordinate, one more for each
/// coordinate that also carries a disturbance estimate).
template <class Scalar>
void companionErrorDynamics(const DynamicMatrix<Scalar>& poly, const Eigen::VectorXi& degree,
                            DynamicMatrix<Scalar>& F, DynamicMatrix<Scalar>& G) {
  const Eigen::Index n = degree.sum(), nq = degree.size();
  F = DynamicMatrix<Scalar>::Zero(n, n);
  G = DynamicMatrix<Scalar>::Zero(n, nq);
  Eigen::Index row = 0;
  for (Eigen::Index i = 0; i < nq; ++i) {
    const int d = degree[i];
    for (int k = 0; k + 1 < d; ++k) F(row + k, row + k + 1) = Scalar(1);
    for (int k = 0; k < d; ++k) F(row + d - 1, row + k) = -poly(i, k);
    G(row + d - 1, i) = Scalar(1);
    row += d;
  }
}

/// The observer design for double (compiled.hpp).
#define CABLESTIFF_OBSERVER_DESIGN_INSTANCES(EXTERN)                                             \
  EXTERN template DynamicMatrix<double> decoupledObserverGain<double>(                           \
      const DynamicMatrix<double>&, const DynamicVector<double>&, const double&);                \
  EXTERN template DynamicMatrix<double> sampledDecoupledObserverGain<double>(                    \
      const DynamicMatrix<double>&, const DynamicVector<double>&, const double&, const double&); \
  EXTERN template DynamicMatrix<double> luenbergerObserverGain<double>(                          \
      const DynamicMatrix<double>&, const DynamicMatrix<double>&, const DynamicMatrix<double>&,  \
      const DynamicMatrix<double>&);                                                             \
  EXTERN template void companionErrorDynamics<double>(                                           \
      const DynamicMatrix<double>&, const Eigen::VectorXi&, DynamicMatrix<double>&,              \
      DynamicMatrix<double>&);
#ifdef CABLESTIFF_COMPILED
CABLESTIFF_OBSERVER_DESIGN_INSTANCES(extern)
#endif

}  // namespace cablestiff
