// A controller and an observer of one's own on the stand's sampled 1 kHz loop, through the
// public API only (docs/control.md, "Your own controller"): a discrete LQR with integral
// action on the TCP error, designed on the library's linearisation of the torque-mode
// plant at the pre-loaded rest, and the library's observer built from a steady-state
// Kalman gain designed on that observer's own one-step map. It runs beside the paper's
// cascade on the nonlinear plant:
// - tracking the default moves, its error checked against its own linearised prediction
//   (the same laws on the linearised plant and observer model, integrated by RK4 at 50 us);
// - compliance x_n / f_tip at the TCP, the reference at rest, under a 5 N stepped-sine tip
//   force at 1 Hz, at each loop's least dynamic stiffness and at 100 Hz: the LQR's checked
//   against the frequency response of its own linearised sampled loop (the plant by
//   zero-order hold, the force a continuous input over the sample), the cascade's printed
//   beside the library's linearisation of the continuous loop and checked to approach it
//   in proportion to the sample period (simulated again at 10 kHz).
// Writes custom_controller.csv (tracking), custom_controller_compliance.csv (the table)
// and custom_controller_compliance_curves.csv (both linear compliances, 0.01-200 Hz);
// exits 1 if a check fails.
//   custom_controller [--out DIR] [--params FILE]
#include <cablestiff/cablestiff.hpp>
#include <cablestiff/analysis/compliance.hpp>
#include <cablestiff/analysis/frf.hpp>
#include <cablestiff/analysis/stiffness.hpp>
#include <cablestiff/io/csv.hpp>
#include <cablestiff/sim/closed_loop.hpp>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include "support/cli.hpp"

namespace {

using namespace cablestiff;

constexpr double Ts = 1e-3;  // [s]
constexpr double kPi = 3.14159265358979323846;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// The torque-mode plant linearised at the pre-loaded rest: x' = A dx + Bc (x, x') + Bu du,
// with dx = x - x_rest and du = i - i_hold (linearize.hpp).
struct LinearPlant {
  Vec6 rest;
  DriveCurrents<double> hold;
  Mat6 A;
  Eigen::Matrix<double, 6, 2> Bc, Bu;
  Eigen::Matrix<double, 6, 1> Bf;  // per N of tip force

  // x' for the deviations dx, the cart's (x, x') c and the current step du, no tip force.
  Vec6 rate(const Vec6& dx, const Eigen::Vector2d& c, const Eigen::Vector2d& du) const {
    return A * dx + Bc * c + Bu * du;
  }
};

LinearPlant linearPlant(const Parameters<double>& p, double F2d) {
  const auto rest = preloadedRest(p, F2d);
  const auto lin = linearizeTorqueMode(p, rest.state, CartInput<double>{}, rest.holding);
  return {rest.state, rest.holding, lin.A, lin.B.leftCols<2>(), lin.B.rightCols<2>(), lin.B.col(2)};
}

// The discrete LQR gain of x+ = Phi x + Gamma u for the cost sum x'Qx + u'Ru, by iterating
// the Riccati difference equation to its fixed point.
template <int N, int M>
Eigen::Matrix<double, M, N> lqrGain(const Eigen::Matrix<double, N, N>& Phi, const Eigen::Matrix<double, N, M>& Gamma,
                                    const Eigen::Matrix<double, N, N>& Q, const Eigen::Matrix<double, M, M>& R) {
  Eigen::Matrix<double, N, N> P = Q;
  for (int it = 0; it < 200000; ++it) {
    const Eigen::Matrix<double, M, N> K = (R + Gamma.transpose() * P * Gamma).ldlt().solve(Gamma.transpose() * P * Phi);
    const Eigen::Matrix<double, N, N> next = Q + Phi.transpose() * P * (Phi - Gamma * K);
    const double change = (next - P).norm() / next.norm();
    P = 0.5 * (next + next.transpose());
    if (change < 1e-13) return (R + Gamma.transpose() * P * Gamma).ldlt().solve(Gamma.transpose() * P * Phi);
  }
  throw std::runtime_error("custom_controller: the LQR Riccati iteration did not converge");
}

// The steady-state Kalman gain of the current estimator (predict with Phi, correct with L)
// for process noise W and measurement noise V: the prior covariance's fixed point.
Eigen::Matrix<double, 6, 3> kalmanGain(const Mat6& Phi, const Mat6& W, const Eigen::Matrix3d& V) {
  Eigen::Matrix<double, 3, 6> C = Eigen::Matrix<double, 3, 6>::Zero();
  C.leftCols<3>().setIdentity();
  Mat6 P = W;
  for (int it = 0; it < 200000; ++it) {
    const Eigen::Matrix<double, 6, 3> L = P * C.transpose() * (C * P * C.transpose() + V).inverse();
    const Mat6 next = Phi * (P - L * C * P) * Phi.transpose() + W;
    const double change = (next - P).norm() / next.norm();
    P = 0.5 * (next + next.transpose());
    if (change < 1e-13) return P * C.transpose() * (C * P * C.transpose() + V).inverse();
  }
  throw std::runtime_error("custom_controller: the Kalman Riccati iteration did not converge");
}

// The gains of the controller: state feedback on the estimate's deviation from the
// reference state, integral of the TCP error, and the reference's static map.
struct LqrGains {
  Eigen::Matrix<double, 2, 6> Kx;
  Eigen::Vector2d Kz;
  Vec6 Nx;             // reference state per metre of x_nd (cart and tip there, at rest)
  Eigen::Vector2d Nu;  // its currents per metre
};

// The plant over one sample under held currents: x_k+1 = Phi x_k + Gamma du_k (zero-order
// hold), by the matrix exponential of [A Bu; 0 0] Ts.
struct HeldPlant {
  Mat6 Phi;
  Eigen::Matrix<double, 6, 2> Gamma;
};

HeldPlant zeroOrderHold(const LinearPlant& lp) {
  Eigen::Matrix<double, 8, 8> M = Eigen::Matrix<double, 8, 8>::Zero();
  M.topLeftCorner<6, 6>() = lp.A * Ts;
  M.topRightCorner<6, 2>() = lp.Bu * Ts;
  const Eigen::Matrix<double, 8, 8> E = M.exp();
  return {E.topLeftCorner<6, 6>(), E.topRightCorner<6, 2>()};
}

LqrGains designLqr(const LinearPlant& lp) {
  const HeldPlant zoh = zeroOrderHold(lp);
  Eigen::Matrix<double, 7, 7> Phi = Eigen::Matrix<double, 7, 7>::Zero();
  Eigen::Matrix<double, 7, 2> Gamma = Eigen::Matrix<double, 7, 2>::Zero();
  Phi.topLeftCorner<6, 6>() = zoh.Phi;
  Gamma.topRows<6>() = zoh.Gamma;
  // The integral as step() forms it, with the measurement of the new sample:
  // z_k+1 = z_k + Ts (x_nd - x_n,k+1), x_k+1 = Phi x_k + Gamma u_k.
  Phi.block<1, 6>(6, 0) = -Ts * Phi.block<1, 6>(idx::xn, 0);
  Phi(6, 6) = 1;
  Gamma.row(6) = -Ts * Gamma.row(idx::xn);
  // Bryson's rule: 10 um of TCP error, 1 um s of its integral, 10 mrad of drive angle,
  // 1 rad/s, 1 mm/s and 1 A weigh alike.
  Eigen::Matrix<double, 7, 1> q;
  q << 1e4, 1e4, 1e10, 1.0, 1.0, 1e6, 1e12;
  const Eigen::Matrix<double, 2, 7> K = lqrGain<7, 2>(Phi, Gamma, q.asDiagonal(), Eigen::Matrix2d::Identity());
  // The reference state: cart and tip at 1 m, at rest (min-norm solution of the three
  // acceleration rows for the drive angles and currents).
  Eigen::Matrix<double, 3, 4> S;
  Eigen::Vector3d rhs;
  for (int r = 0; r < 3; ++r) {
    S.row(r) << lp.A(3 + r, idx::phi1), lp.A(3 + r, idx::phi2), lp.Bu(3 + r, 0), lp.Bu(3 + r, 1);
    rhs[r] = -(lp.A(3 + r, idx::xn) + lp.Bc(3 + r, 0));
  }
  const Eigen::Vector4d sol = S.completeOrthogonalDecomposition().solve(rhs);
  LqrGains g;
  g.Kx = K.leftCols<6>();
  g.Kz = K.col(6);
  g.Nx.setZero();
  g.Nx << sol[0], sol[1], 1.0, 0, 0, 0;
  g.Nu << sol[2], sol[3];
  return g;
}

// The user's controller: LQR on the estimate of the library's observer with a given gain.
// It models SampledControllerCheck (docs/control.md), so simulate() runs it.
class LqrController {
 public:
  static constexpr DriveMode mode = DriveMode::torque;
  using Measurement = Eigen::Vector3d;

  LqrController(const LinearPlant& lp, const LqrGains& g, LuenbergerObserver<DriveMode::torque> observer)
      : lp_(lp), g_(g), observer_(std::move(observer)) {}

  double samplePeriod() const { return Ts; }
  const DriveCommand& command() const { return cmd_; }

  template <class Traj>
  void initialise(double t0, const Measurement& q0, const Traj& traj) {
    Vec6 x = lp_.rest;
    x.head<3>() = q0;
    observer_.setEstimate(x);
    z_ = 0;
    t_ = t0;
    output(traj.evaluate(t0).x);
  }

  // One sample: predict and correct the estimate over the real interval, integrate the
  // TCP error, hold the new currents. Allocates nothing.
  template <class Traj>
  const DriveCommand& step(double t, const Measurement& q, const Traj& traj) {
    const double h = t - t_;
    cmd_.status = StepStatus{};
    if (!(h > 0)) {
      cmd_.status.sample_repeated = true;
      return cmd_;
    }
    IntervalInputs<DriveMode::torque> in;
    for (int i = 0; i < 3; ++i) {
      const Reference r = traj.evaluate(t - h + 0.5 * h * i, i == 2 ? Side::left : Side::right);
      in.cart[i] = CartInput<double>{r.x, r.dx, 0.0};
      in.drive[i] = cmd_.currents;
    }
    if (q.allFinite()) {
      observer_.step(q, in, h);
      z_ += h * (traj.evaluate(t, Side::left).x - q[2]);
    } else {
      cmd_.status.measurement_rejected = true;
      observer_.predict(in, h);
    }
    t_ = t;
    output(traj.evaluate(t).x);
    return cmd_;
  }

  const LuenbergerObserver<DriveMode::torque>& observer() const { return observer_; }

 private:
  void output(double x_nd) {
    const Vec6 dx = observer_.estimate() - lp_.rest - g_.Nx * x_nd;
    const Eigen::Vector2d du = g_.Nu * x_nd - g_.Kx * dx - g_.Kz * z_;
    cmd_.currents = DriveCurrents<double>{lp_.hold.i1 + du[0], lp_.hold.i2 + du[1]};
  }

  LinearPlant lp_;
  LqrGains g_;
  LuenbergerObserver<DriveMode::torque> observer_;
  double z_ = 0, t_ = 0;
  DriveCommand cmd_{};
};

// One classical RK4 step of y' = f(stage, y) (stage 0, 1, 2: the step's start, middle,
// end), written here so that the prediction shares no integration code with the run.
template <class F>
Vec6 rk4Step(F&& f, const Vec6& y, double h) {
  const Vec6 k1 = f(0, y), k2 = f(1, y + h / 2 * k1), k3 = f(1, y + h / 2 * k2), k4 = f(2, y + h * k3);
  return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

// The same laws on the linearised plant and the linearised observer model: the loop's
// linear prediction of the TCP error at the samples.
std::vector<double> linearPrediction(const LinearPlant& lp, const LqrGains& g, const Eigen::Matrix<double, 6, 3>& L,
                                     const MoveSequence& traj, long samples) {
  const auto cart = [&](double t, Side side = Side::right) {
    const Reference r = traj.evaluate(t, side);
    return Eigen::Vector2d(r.x, r.dx);
  };
  Vec6 x = Vec6::Zero(), xe = Vec6::Zero();  // plant and estimate, deviations from the rest
  double z = 0;
  Eigen::Vector2d du = g.Nu * traj.evaluate(0.0).x - g.Kx * (xe - g.Nx * traj.evaluate(0.0).x);
  std::vector<double> e;
  constexpr int sub = 20;  // 50 us RK4 steps of the plant
  for (long k = 1; k <= samples; ++k) {
    const double t0 = (k - 1) * Ts, t = k * Ts;
    for (int s = 0; s < sub; ++s) {
      const double a = t0 + s * Ts / sub, hs = Ts / sub;
      x = rk4Step([&](int stage, const Vec6& y) {
                return lp.rate(y, cart(a + 0.5 * hs * stage, stage == 2 ? Side::left : Side::right), du);
              }, x, hs);
    }
    const Eigen::Vector2d c[3] = {cart(t0), cart(t0 + Ts / 2), cart(t, Side::left)};
    xe = rk4Step([&](int stage, const Vec6& y) { return lp.rate(y, c[stage], du); }, xe, Ts);
    xe += L * (x.head<3>() - xe.head<3>());
    z += Ts * (traj.evaluate(t, Side::left).x - x[idx::xn]);
    const double r = traj.evaluate(t).x;
    du = g.Nu * r - g.Kx * (xe - g.Nx * r) - g.Kz * z;
    e.push_back(traj.evaluate(t).x - x[idx::xn]);
  }
  return e;
}

// The LQR loop at the samples with the reference at rest, in deviations y = (x, x_hat, z)
// from the rest: y_k+1 = Acl y_k + Bx g_k, where g_k is what the tip force adds to the
// plant's x_k+1 over the sample. The plant by zero-order hold, the observer by the RK4 step
// the prediction above takes (the observer's one-step map), the laws as step() forms them.
struct SampledLoop {
  Eigen::Matrix<double, 13, 13> Acl;
  Eigen::Matrix<double, 13, 6> Bx;
};

SampledLoop sampledLoop(const LinearPlant& lp, const LqrGains& g, const Eigen::Matrix<double, 6, 3>& L) {
  const HeldPlant zoh = zeroOrderHold(lp);
  // The observer's prediction x_hat- = Phio x_hat + Gammao du: its RK4 step on unit vectors.
  Mat6 Phio;
  Eigen::Matrix<double, 6, 2> Gammao;
  const Eigen::Vector2d rest_cart = Eigen::Vector2d::Zero(), no_du = Eigen::Vector2d::Zero();
  for (int j = 0; j < 6; ++j)
    Phio.col(j) = rk4Step([&](int, const Vec6& y) { return lp.rate(y, rest_cart, no_du); }, Vec6::Unit(j), Ts);
  for (int j = 0; j < 2; ++j)
    Gammao.col(j) = rk4Step([&](int, const Vec6& y) { return lp.rate(y, rest_cart, Eigen::Vector2d::Unit(j)); },
                            Vec6::Zero(), Ts);
  Eigen::Matrix<double, 6, 6> LC = Eigen::Matrix<double, 6, 6>::Zero();
  LC.leftCols<3>() = L;
  // du_k = -Kx x_hat_k - Kz z_k = U y_k; x_k+1 = Phi x_k + Gamma du_k + g_k (X y_k + g_k);
  // x_hat_k+1 = (I - LC)(Phio x_hat_k + Gammao du_k) + LC x_k+1; z_k+1 = z_k - Ts x_n,k+1.
  Eigen::Matrix<double, 2, 13> U;
  U << Eigen::Matrix<double, 2, 6>::Zero(), -g.Kx, -g.Kz;
  Eigen::Matrix<double, 6, 13> X = zoh.Gamma * U;
  X.leftCols<6>() += zoh.Phi;
  Eigen::Matrix<double, 6, 13> Xhat = (Mat6::Identity() - LC) * Gammao * U;
  Xhat.middleCols<6>(6) += (Mat6::Identity() - LC) * Phio;
  SampledLoop s;
  s.Acl << X, Xhat + LC * X, -Ts * X.row(idx::xn) + Eigen::Matrix<double, 1, 13>::Unit(12);
  s.Bx << Mat6::Identity(), LC, -Ts * Mat6::Identity().row(idx::xn);
  return s;
}

// The LQR loop's compliance x_n / f_tip [m/N] at f_hz, at the samples: for the force
// e^(j w t), g_k = e^(j w t_k) int_0^Ts e^(A (Ts - s)) Bf e^(j w s) ds, the top right of
// exp([A Bf; 0 j w] Ts); in the steady state y_k = Y e^(j w t_k), (e^(j w Ts) - Acl) Y = Bx g.
std::complex<double> sampledCompliance(const LinearPlant& lp, const SampledLoop& s, double f_hz) {
  using Complex = std::complex<double>;
  const double w = 2 * kPi * f_hz;
  Eigen::Matrix<Complex, 7, 7> M = Eigen::Matrix<Complex, 7, 7>::Zero();
  M.topLeftCorner<6, 6>() = lp.A.cast<Complex>() * Ts;
  M.topRightCorner<6, 1>() = lp.Bf.cast<Complex>() * Ts;
  M(6, 6) = Complex(0, w * Ts);
  const Eigen::Matrix<Complex, 6, 1> gf = M.exp().topRightCorner<6, 1>();
  const Eigen::Matrix<Complex, 13, 13> Z =
      std::polar(1.0, w * Ts) * Eigen::Matrix<Complex, 13, 13>::Identity() - s.Acl.cast<Complex>();
  return Z.partialPivLu().solve(s.Bx.cast<Complex>() * gf)[idx::xn];
}

std::vector<double> magnitudes(const FrequencyResponse& r) {
  std::vector<double> m;
  for (const std::complex<double>& h : r.H) m.push_back(std::abs(h));
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  const auto opt = examples::parseOptions(
      argc, argv,
      "An LQR and a Kalman observer of one's own on the stand's sampled loop, against the cascade: "
      "tracking and compliance, each checked against its own linear prediction.");
  const Parameters<double>& plant = opt.params;
  const double F2d = 30.0;
  const MoveSequence moves = defaultMoves();

  // Design: LQR on the plant's linearisation, Kalman gain on the observer's one-step map.
  const LinearPlant lp = linearPlant(plant, F2d);
  const LqrGains g = designLqr(lp);
  using Kalman = LuenbergerObserver<DriveMode::torque>;
  const Mat6 Phi = Kalman::linearisedAtRest(plant, F2d, Ts);
  Vec6 w;  // process noise per sample: accelerations of 1 rad/s^2 (drives) and 1 mm/s^2 (tip) RMS
  w << 0, 0, 0, Ts * Ts, Ts * Ts, 1e-6 * Ts * Ts;
  const Eigen::Matrix3d V = Eigen::Vector3d(1e-8, 1e-8, 1e-14).asDiagonal();  // 0.1 mrad, 0.1 um RMS
  const Eigen::Matrix<double, 6, 3> L = kalmanGain(Phi, w.asDiagonal(), V);
  LqrController lqr(lp, g, Kalman(plant, F2d, Ts, L));

  ClosedLoopOptions o;
  const ClosedLoopResult mine = simulate(plant, moves, lqr, o);
  const ClosedLoopResult cascade = simulate(plant, moves, o);

  // The linearised prediction at the samples, against the nonlinear run's records there.
  const long samples = std::lround(moves.duration() / Ts);
  const std::vector<double> predicted = linearPrediction(lp, g, L, moves, samples);
  double worst = 0, peak = 0;
  for (long k = 1; k <= samples; ++k) {
    const double e = mine.error[static_cast<std::size_t>(k)];
    worst = std::max(worst, std::abs(e - predicted[static_cast<std::size_t>(k - 1)]));
    peak = std::max(peak, std::abs(e));
  }
  std::printf("default moves, torque mode, sampled 1 kHz loop on the nonlinear plant\n");
  std::printf("%-40s %12s %12s\n", "controller", "peak [m]", "RMS [m]");
  std::printf("%-40s %12.4e %12.4e\n", "LQR + steady-state Kalman (this file)", mine.peakError(), mine.rmsError());
  std::printf("%-40s %12.4e %12.4e\n", "paper's cascade + Luenberger observer", cascade.peakError(), cascade.rmsError());
  std::printf("LQR tracking error against its linearised prediction: largest difference %.3e m (%.3g %% of its peak)\n",
              worst, 100 * worst / peak);
  Series table;
  std::vector<double> t(predicted.size()), e(predicted.size());
  for (std::size_t k = 0; k < predicted.size(); ++k) t[k] = (k + 1) * Ts, e[k] = mine.error[k + 1];
  table.add("t [s]", t).add("LQR error x_nd-x_n [m]", e).add("LQR linear prediction [m]", predicted);
  writeCsv(table, opt.out + "/custom_controller.csv");
  std::printf("wrote %s/custom_controller.csv\n", opt.out.c_str());

  // Compliance x_n / f_tip at the TCP, the reference at rest. Linear: the LQR's sampled
  // loop at the samples, the cascade's continuous loop (the library's linearisation).
  const SampledLoop loop = sampledLoop(lp, g, L);
  FrequencyResponse lqr_linear;
  lqr_linear.f = logGrid(0.01, 200.0, 4000);
  for (double f : lqr_linear.f) lqr_linear.H.push_back(sampledCompliance(lp, loop, f));
  const LinearModel cascade_model = complianceModel(Variant::torque_mode, plant, o);
  const FrequencyResponse cascade_linear = cascade_model.on(lqr_linear.f);
  const StiffnessFigures lqr_figures = stiffnessFigures(lqr_linear);
  const StiffnessFigures cascade_figures = stiffnessFigures(cascade_model);
  // Simulated on the nonlinear plant, a stepped-sine tip force of 5 N (a sixth of the
  // 30 N pre-load; the plant is linear to 1e-8 at the forcing frequency there) at:
  // - 1 Hz, quasi-static for the beam (10.8 Hz), below both loops' resonances, where their
  //   integral actions part them (the LQR's on the measured tip, its loop's slowest pole
  //   at 9.9 rad/s; the cascade's on the estimate, 2.9 rad/s); 0.01 Hz, the library's
  //   quasi-static point, would take 100 s a period;
  // - each loop's least dynamic stiffness, where its TCP is softest (the cascade's near
  //   8.4 Hz, the LQR's near 35 Hz);
  // - 100 Hz, above both loops' bandwidth, where the tip's mass dominates
  //   (1/(m w^2) = 2.54e-6 m/N) and 10 samples per period remain.
  SteppedSineSettings ss;
  ss.amplitude = 5.0;  // read as the force [N]
  const SteppedSine sine({1.0, cascade_figures.min_at_hz, lqr_figures.min_at_hz, 100.0}, ss);
  ClosedLoopOptions fo = o;
  fo.tip_force = TipForce::following(sine);
  fo.duration = sine.duration();
  const ClosedLoopResult lqr_run = simulate(plant, restingReference(), lqr, fo);
  const FrequencyResponse lqr_simulated = estimateFrfSteppedSine(lqr_run.t, lqr_run.f_tip, lqr_run.x_n, sine);
  // The cascade also at a tenth of the sample period, to tell the sampling's share of its
  // departure from the continuous linearisation.
  const auto cascadeCompliance = [&](double sample_period) {
    ClosedLoopOptions co = o;
    co.controller.sample_period = sample_period;
    const Series r = exciteByForce(Variant::torque_mode, plant, fo.tip_force, fo.duration, co);
    return estimateFrfSteppedSine(r["t"], r["f_tip"], r["x_n"], sine);
  };
  const FrequencyResponse cascade_simulated = cascadeCompliance(Ts), cascade_at_10khz = cascadeCompliance(Ts / 10);

  // d: the relative departure of a simulated compliance from a linear one, |H_sim - H| / |H|.
  const auto departure = [](std::complex<double> simulated, std::complex<double> linear) {
    return std::abs(simulated - linear) / std::abs(linear);
  };
  std::printf("\ncompliance |x_n/f_tip| [m/N] at the TCP, reference at rest, %.3g N stepped-sine tip force,\n"
              "simulated on the nonlinear plant and linear; d = |H_sim - H_linear| / |H_linear|\n", ss.amplitude);
  std::printf("%9s | %12s %12s %9s | %12s %12s %9s %12s\n", "f [Hz]", "LQR sim", "LQR sampled", "d",
              "cascade sim", "cascade cont", "d", "d at 10 kHz");
  std::vector<double> f_steps, lqr_sim_abs, lqr_linear_abs, lqr_d, cascade_sim_abs, cascade_linear_abs, cascade_d,
      cascade_d_10khz;
  double lqr_worst = 0, convergence_worst = 0;
  for (std::size_t i = 0; i < sine.steps().size(); ++i) {
    const double f = sine.steps()[i].f;
    const std::complex<double> hl = sampledCompliance(lp, loop, f), hc = cascade_model.at(f);
    f_steps.push_back(f);
    lqr_sim_abs.push_back(std::abs(lqr_simulated.H[i]));
    lqr_linear_abs.push_back(std::abs(hl));
    lqr_d.push_back(departure(lqr_simulated.H[i], hl));
    cascade_sim_abs.push_back(std::abs(cascade_simulated.H[i]));
    cascade_linear_abs.push_back(std::abs(hc));
    cascade_d.push_back(departure(cascade_simulated.H[i], hc));
    cascade_d_10khz.push_back(departure(cascade_at_10khz.H[i], hc));
    lqr_worst = std::max(lqr_worst, lqr_d.back());
    convergence_worst = std::max(convergence_worst, cascade_d_10khz.back() / cascade_d.back());
    std::printf("%9.4f | %12.5e %12.5e %9.2e | %12.5e %12.5e %9.2e %12.2e\n", f, lqr_sim_abs.back(),
                lqr_linear_abs.back(), lqr_d.back(), cascade_sim_abs.back(), cascade_linear_abs.back(),
                cascade_d.back(), cascade_d_10khz.back());
  }
  std::printf("least dynamic stiffness: LQR %.5g N/m at %.3f Hz (sampled loop), cascade %.5g N/m at %.3f Hz "
              "(continuous loop);\nstatic: LQR infinite (its integral holds the measured tip), cascade %.5g N/m "
              "(the observer's m w^2); beam alone k = %.5g N/m\n",
              lqr_figures.min_dynamic_stiffness, lqr_figures.min_at_hz, cascade_figures.min_dynamic_stiffness,
              cascade_figures.min_at_hz, cascade_figures.static_stiffness, plant.k);
  std::printf("LQR compliance against its sampled-loop prediction: largest d %.3e\n", lqr_worst);
  std::printf("cascade: d at 10 kHz over d at 1 kHz, largest %.3f (first order in Ts: 0.1)\n", convergence_worst);
  Series points;
  points.add("f [Hz]", f_steps).add("|x_n/f_tip| LQR simulated [m/N]", lqr_sim_abs)
      .add("|x_n/f_tip| LQR sampled-loop prediction [m/N]", lqr_linear_abs).add("LQR d", lqr_d)
      .add("|x_n/f_tip| cascade simulated [m/N]", cascade_sim_abs)
      .add("|x_n/f_tip| cascade continuous linearisation [m/N]", cascade_linear_abs).add("cascade d", cascade_d)
      .add("cascade d, simulated at 10 kHz", cascade_d_10khz);
  writeCsv(points, opt.out + "/custom_controller_compliance.csv");
  std::printf("wrote %s/custom_controller_compliance.csv\n", opt.out.c_str());
  Series curves;
  curves.add("f [Hz]", lqr_linear.f).add("|x_n/f_tip| LQR sampled loop [m/N]", magnitudes(lqr_linear))
      .add("|x_n/f_tip| cascade continuous loop [m/N]", magnitudes(cascade_linear));
  writeCsv(curves, opt.out + "/custom_controller_compliance_curves.csv");
  std::printf("wrote %s/custom_controller_compliance_curves.csv\n", opt.out.c_str());

  // The tracking error: what separates it from its prediction is the plant's and the
  // observer model's nonlinearity over the 1 mm moves and the integrators' error: 4.9e-5
  // of the peak error is achieved, 2e-4 allowed. A loop that is not the one designed (a
  // gain off by a few per cent, a wrong sign, an interval other than Ts) departs by far
  // more.
  const double bound = 2e-4;
  int status = 0;
  if (!(worst <= bound * peak)) {
    std::fprintf(stderr, "custom_controller: the LQR error departs from its linearised prediction by %.3g of its peak "
                         "(bound %.3g)\n", worst / peak, bound);
    status = 1;
  }
  // The LQR's compliance: what separates simulation and prediction is the integrator's
  // error at its default rtol 1e-7 (5.1e-8 achieved, at 100 Hz; 2.2e-9 at rtol 1e-10), the
  // plant's nonlinearity at 5 N (of the amplitude squared at the forcing frequency: 8.8e-8
  // at 20 N, 35 Hz) and the transient's leakage into the Hann-weighted bins (1e-10 at
  // 1 Hz); 2e-7 allowed. A 1 % error in the state-feedback gain shows as 1.7e-3 to 7.7e-3.
  const double compliance_bound = 2e-7;
  if (!(lqr_worst <= compliance_bound)) {
    std::fprintf(stderr, "custom_controller: the LQR's simulated compliance departs from its sampled-loop prediction "
                         "by %.3g (bound %.3g)\n", lqr_worst, compliance_bound);
    status = 1;
  }
  // The cascade's: its sampled loop departs from the continuous linearisation by what
  // sampling does (the currents held over the sample, the observer's RK4 step, the
  // filters' trapezoidal rule), of first order in Ts: up to 19 % near its resonance at
  // 1 kHz, so the 1 kHz figures get no bound. At 10 kHz the departure is 0.089 to 0.103 of
  // that (first order: 0.1), 0.2 allowed; a linearisation that were not the sampled loop's
  // limit (a gain or a sign of its own) leaves a departure that does not shrink with Ts
  // (1 % off in its output: 0.74 at 100 Hz).
  const double convergence_bound = 0.2;
  if (!(convergence_worst <= convergence_bound)) {
    std::fprintf(stderr, "custom_controller: the sampled cascade's compliance does not approach the continuous "
                         "linearisation with the sample period: d at 10 kHz is %.3g of d at 1 kHz (bound %.3g)\n",
                 convergence_worst, convergence_bound);
    status = 1;
  }
  return status;
}
