#pragma once
/// @file analysis/linear.hpp
/// Linearised frequency responses of the variants and the closed loops (state space from
/// the automatic-differentiation Jacobians at an operating point), their modes, and the
/// gain and phase margins of each loop broken at its actuator.
///
/// An input u enters with its time derivatives (the closed loop feeds the reference's
/// derivatives forward), so H(s) = C (sI - A)^-1 sum_k s^k B_k, evaluated by one complex
/// linear solve per frequency.

#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

#include "cablestiff/analysis/frf.hpp"
#include "cablestiff/sim/closed_loop.hpp"

namespace cablestiff {

/// dx/dt = A x + sum_k B_k d^k u/dt^k,  y = C x.
struct LinearModel {
  Eigen::MatrixXd A;
  std::vector<Eigen::VectorXd> B;  ///< B[k] multiplies the k-th derivative of the input
  Eigen::RowVectorXd C;

  /// H(j 2 pi f).
  std::complex<double> at(double f_hz) const {
    const std::complex<double> s(0.0, 2 * 3.14159265358979323846 * f_hz);
    Eigen::VectorXcd b = Eigen::VectorXcd::Zero(A.rows());
    std::complex<double> sk(1.0, 0.0);
    for (const auto& Bk : B) {
      b += sk * Bk.cast<std::complex<double>>();
      sk *= s;
    }
    const Eigen::MatrixXcd M = s * Eigen::MatrixXcd::Identity(A.rows(), A.cols()) - A.cast<std::complex<double>>();
    return (C.cast<std::complex<double>>() * M.partialPivLu().solve(b))(0);
  }

  /// H(0) = -C A^-1 B_0 (the derivative terms vanish at s = 0); infinite when A is
  /// singular (a pole at the origin).
  double dcGain() const {
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
    if (!lu.isInvertible()) return INFINITY;
    return -(C * lu.solve(B.front()))(0);
  }

  FrequencyResponse on(const std::vector<double>& f) const {
    FrequencyResponse r;
    r.f = f;
    for (double fi : f) r.H.push_back(at(fi));
    return r;
  }
};

/// One mode of A: pole, eigenfrequency |s| / 2 pi [Hz] and damping ratio -Re s / |s|.
struct ModalData {
  std::complex<double> pole;
  double frequency_hz;
  double zeta;
};

inline std::vector<ModalData> modes(const Eigen::MatrixXd& A) {
  const Eigen::VectorXcd ev = A.eigenvalues();
  std::vector<ModalData> m;
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    const double w = std::abs(ev[i]);
    m.push_back({ev[i], w / (2 * 3.14159265358979323846), w > 0 ? -ev[i].real() / w : 1.0});
  }
  return m;
}

/// A logarithmic frequency grid of n points from f0 to f1 [Hz].
inline std::vector<double> logGrid(double f0, double f1, int n) {
  std::vector<double> f;
  for (int i = 0; i < n; ++i) f.push_back(f0 * std::pow(f1 / f0, double(i) / (n - 1)));
  return f;
}

/// Beam alone, from the cart position x (= x_nd) to x_n: (b s + k) / (m s^2 + b s + k).
inline LinearModel beamAloneModel(const Parameters<double>& p) {
  const auto lin = linearizeBeamAlone(p, TipState<double>::Zero());
  return {lin.A, {lin.B.col(0), lin.B.col(1)}, Eigen::RowVector2d(1.0, 0.0)};
}

/// Beam with the cables pre-stressed to F2d and the drives locked, from x to x_n.
inline LinearModel lockedCablesModel(const Parameters<double>& p, double F2d = 30.0) {
  const auto rest = preloadedRest(p, F2d);
  const auto lin = linearizeLockedCables(p, TipState<double>::Zero(), rest.state[idx::phi1], rest.state[idx::phi2]);
  return {lin.A, {lin.B.col(0), lin.B.col(1)}, Eigen::RowVector2d(1.0, 0.0)};
}

/// Beam alone, from the tip force to x_n [m/N]: 1 / (m s^2 + b s + k).
inline LinearModel beamAloneComplianceModel(const Parameters<double>& p) {
  const auto lin = linearizeBeamAlone(p, TipState<double>::Zero());
  return {lin.A, {lin.B.col(2)}, Eigen::RowVector2d(1.0, 0.0)};
}

/// Beam with pre-stressed cables and locked drives, from the tip force to x_n [m/N].
inline LinearModel lockedCablesComplianceModel(const Parameters<double>& p, double F2d = 30.0) {
  const auto rest = preloadedRest(p, F2d);
  const auto lin = linearizeLockedCables(p, TipState<double>::Zero(), rest.state[idx::phi1], rest.state[idx::phi2]);
  return {lin.A, {lin.B.col(2)}, Eigen::RowVector2d(1.0, 0.0)};
}

/// The actuators at which a loop can be broken.
enum class Actuator {
  current2,  ///< torque mode, loop 1: i2
  phi1d,     ///< torque mode, loop 2: the desired angle handed to loop 3
  current1,  ///< torque mode, loop 3: i1
  servo2,    ///< position mode, loop 1: drive 2's command
  servo1,    ///< position mode, loop 2: drive 1's command
};

/// Jacobians of the continuous loop at state x with respect to the state, the reference
/// (x_nd and three derivatives), the actuator injections, the tip force and the computed
/// actuator signals.
struct LoopJacobians {
  Eigen::MatrixXd A;     ///< df/dx
  Eigen::MatrixXd Bref;  ///< df/d(x_nd, x_nd', x_nd'', x_nd''')
  Eigen::MatrixXd Binj;  ///< df/d(inj i1, i2, phi1d, dphi1d, ddphi1d, phi2d, dphi2d, ddphi2d)
  Eigen::VectorXd Bforce;  ///< df/d(tip force) [per N]
  Eigen::MatrixXd K;     ///< d(computed i1, i2, phi1d, phi1d', phi1d'', phi2d, phi2d', phi2d'')/dx
  int xn_index;          ///< where x_n sits in the loop state
};

inline LoopJacobians loopJacobians(const Parameters<double>& plant, const ClosedLoopOptions& o,
                                   const Eigen::VectorXd& x) {
  const TrajectoryRef rest = restingReference();
  return withContinuousLoop(plant, o, rest, [&](const auto& loop) -> LoopJacobians {
    constexpr int N = std::decay_t<decltype(loop)>::size;
    constexpr int M = N + 13;
    Eigen::Matrix<double, M, 1> z = Eigen::Matrix<double, M, 1>::Zero();
    z.template head<N>() = x;
    // In passes of N directions: the loop is then differentiated with the scalar its
    // integrator's Jacobian uses.
    const Eigen::Matrix<double, N + 8, M> J = jacobianInPasses<N>(
        [&](const auto& za) {
          using S = typename std::decay_t<decltype(za)>::Scalar;
          const Eigen::Matrix<S, N, 1> xs = za.template head<N>();
          const ReferenceOf<S> r{za[N], za[N + 1], za[N + 2], za[N + 3]};
          ActuatorInjection<S> inj;
          inj.i1 = za[N + 4], inj.i2 = za[N + 5];
          inj.phi1d = za[N + 6], inj.dphi1d = za[N + 7], inj.ddphi1d = za[N + 8];
          inj.phi2d = za[N + 9], inj.dphi2d = za[N + 10], inj.ddphi2d = za[N + 11];
          Eigen::Matrix<S, N, 1> dx;
          const CascadeOutput<S> out = loop.dynamics(modelAs<S>(loop.model), xs, r, inj, dx, za[N + 12]);
          constexpr int c0 = std::decay_t<decltype(loop)>::filters;
          Eigen::Matrix<S, N + 8, 1> y;
          y << dx, out.computed.i1, out.computed.i2, xs[c0], out.rates[0], out.ddphi1d, xs[c0 + 1],
              out.rates[1], out.ddphi2d;
          return y;
        },
        z);
    LoopJacobians L;
    L.A = J.template topLeftCorner<N, N>();
    L.Bref = J.template block<N, 4>(0, N);
    L.Binj = J.template block<N, 8>(0, N + 4);
    L.Bforce = J.template block<N, 1>(0, N + 12);
    L.K = J.template bottomLeftCorner<8, N>();
    L.xn_index = std::decay_t<decltype(loop)>::mode == DriveMode::torque ? idx::xn : 0;
    return L;
  });
}

/// The linearised closed loop from the reference x_nd to x_n at loop state x (e.g. the
/// loop's equilibrium), with the reference's derivatives fed forward as the loop does.
inline LinearModel closedLoopModel(const Parameters<double>& plant, const ClosedLoopOptions& o,
                                   const Eigen::VectorXd& x) {
  const LoopJacobians L = loopJacobians(plant, o, x);
  LinearModel m;
  m.A = L.A;
  for (int k = 0; k < 4; ++k) m.B.push_back(L.Bref.col(k));
  m.C = Eigen::RowVectorXd::Zero(L.A.rows());
  m.C[L.xn_index] = 1.0;
  return m;
}

/// The linearised closed loop from the tip force to x_n [m/N] (the dynamic compliance at
/// the TCP) at loop state x, the reference at rest.
inline LinearModel closedLoopComplianceModel(const Parameters<double>& plant, const ClosedLoopOptions& o,
                                             const Eigen::VectorXd& x) {
  const LoopJacobians L = loopJacobians(plant, o, x);
  LinearModel m;
  m.A = L.A;
  m.B.push_back(L.Bforce);
  m.C = Eigen::RowVectorXd::Zero(L.A.rows());
  m.C[L.xn_index] = 1.0;
  return m;
}

namespace detail {
// Injection columns and computed-signal rows of an actuator, by derivative order.
inline std::vector<int> actuatorChannels(Actuator a) {
  switch (a) {
    case Actuator::current1: return {0};
    case Actuator::current2: return {1};
    case Actuator::phi1d: return {2, 3, 4};
    case Actuator::servo1: return {2, 3};
    case Actuator::servo2: return {5, 6, 7};
  }
  return {};
}
inline void checkActuator(DriveMode mode, Actuator a) {
  const bool torque = a == Actuator::current1 || a == Actuator::current2 || a == Actuator::phi1d;
  if (torque != (mode == DriveMode::torque))
    throw std::invalid_argument("cablestiff: that actuator does not exist in this drive mode");
}
}  // namespace detail

/// The loop transfer L(s) with the loop broken at `a` (negative-feedback convention: the
/// closed loop is stable iff 1 + L has no zeros in the right half-plane): everything else
/// closed, the actuator signal (and its derivatives) cut and driven from outside,
/// L = -(computed signal)/(applied signal).
inline LinearModel loopTransfer(const Parameters<double>& plant, const ClosedLoopOptions& o,
                                const Eigen::VectorXd& x, Actuator a) {
  detail::checkActuator(o.mode, a);
  const LoopJacobians L = loopJacobians(plant, o, x);
  const auto ch = detail::actuatorChannels(a);
  LinearModel m;
  m.A = L.A;
  for (int c : ch) m.A -= L.Binj.col(c) * L.K.row(c);  // cut: the applied signal no longer follows the computed one
  for (int c : ch) m.B.push_back(-L.Binj.col(c));
  m.C = L.K.row(ch.front());
  return m;
}

/// The closed loop's A with the loop gain at `a` scaled by `gain` (1: nominal).
inline Eigen::MatrixXd scaledLoop(const Parameters<double>& plant, const ClosedLoopOptions& o,
                                  const Eigen::VectorXd& x, Actuator a, double gain) {
  detail::checkActuator(o.mode, a);
  const LoopJacobians L = loopJacobians(plant, o, x);
  Eigen::MatrixXd A = L.A;
  for (int c : detail::actuatorChannels(a)) A += (gain - 1) * L.Binj.col(c) * L.K.row(c);
  return A;
}

/// Gain and phase margins of a loop transfer.
struct Margins {
  double gain_margin = INFINITY;       ///< factor at the phase crossover (inf: none)
  double phase_crossover_hz = NAN;     ///< where arg L = -180 deg
  double phase_margin_deg = INFINITY;  ///< 180 + arg L at the gain crossover (inf: none)
  double gain_crossover_hz = NAN;      ///< where |L| = 1
  double gainMarginDb() const { return 20 * std::log10(gain_margin); }
};

/// Margins of L from a logarithmic scan of [f0, f1] refined by bisection; the smallest over
/// all crossings.
inline Margins margins(const LinearModel& L, double f0 = 1e-3, double f1 = 5e3, int n = 4000) {
  const auto f = logGrid(f0, f1, n);
  Margins m;
  const auto refine = [&](double a, double b, auto&& g) {
    for (int i = 0; i < 60; ++i) {
      const double c = std::sqrt(a * b);
      (g(a) > 0) == (g(c) > 0) ? a = c : b = c;
    }
    return std::sqrt(a * b);
  };
  // At 0 Hz L is real: L(0) < 0 is a phase crossover at DC (unless L has a pole there).
  const Eigen::VectorXcd poles = L.A.eigenvalues();
  const bool pole_at_zero = poles.cwiseAbs().minCoeff() <= 1e-8 * std::max(1.0, poles.cwiseAbs().maxCoeff());
  const std::complex<double> l0 = pole_at_zero ? std::complex<double>(0.0) : L.at(0.0);
  if (l0.real() < 0 && std::abs(l0.imag()) <= 1e-12 * std::abs(l0)) {
    m.gain_margin = 1 / std::abs(l0);
    m.phase_crossover_hz = 0.0;
  }
  const auto mag = [&](double fr) { return std::abs(L.at(fr)) - 1.0; };
  const auto im = [&](double fr) { return L.at(fr).imag(); };
  for (int i = 1; i < n; ++i) {
    const std::complex<double> la = L.at(f[i - 1]), lb = L.at(f[i]);
    if ((std::abs(la) > 1) != (std::abs(lb) > 1)) {
      const double fc = refine(f[i - 1], f[i], mag);
      const double pm = 180 + FrequencyResponse::degrees(L.at(fc));
      const double pmw = pm > 180 ? pm - 360 : pm;
      if (std::abs(pmw) < std::abs(m.phase_margin_deg)) m.phase_margin_deg = pmw, m.gain_crossover_hz = fc;
    }
    // Phase crossover: L crosses the negative real axis.
    if ((la.imag() > 0) != (lb.imag() > 0) && la.real() + lb.real() < 0) {
      const double fc = refine(f[i - 1], f[i], im);
      const std::complex<double> lc = L.at(fc);
      if (lc.real() < 0 && 1 / std::abs(lc) < m.gain_margin) m.gain_margin = 1 / std::abs(lc), m.phase_crossover_hz = fc;
    }
  }
  return m;
}

}  // namespace cablestiff
