// The generic mechanism (include/cablestiff/mechanism/) against independent truth: the
// paper's own equations (plant.hpp), the analytic Euler-Bernoulli cantilever, the exact
// energy balance over 10 s, central differences and the analytic static stiffness.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "cablestiff/jacobian.hpp"
#include "cablestiff/mechanism/cable_geometry.hpp"
#include "cablestiff/mechanism/continuous_observer.hpp"
#include "cablestiff/mechanism/energy.hpp"
#include "cablestiff/mechanism/presets.hpp"
#include "cablestiff/mechanism/statics.hpp"
#include "cablestiff/mechanism/system.hpp"
#include "cablestiff/plant.hpp"
#include "cablestiff/sim/integrator.hpp"

namespace cs = cablestiff;

namespace {

// The paper's equations in the cart's frame: q = x_n - x, so q'' = x_n'' - x''.
TEST(Mechanism, PaperStandIsThePapersEquations) {
  for (cs::CableLaw law : {cs::CableLaw::bilateral, cs::CableLaw::tensionOnly}) {
    cs::Parameters<double> p;
    p.cable_law = law;
    const cs::Mechanism<double> m = cs::paperStand(p);
    cs::MechanismData<double> data(m);
    const cs::PreloadedRest<double> rest = cs::preloadedRest(p);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    double worst_drive = 0, worst_tip = 0, worst_force = 0;
    for (int trial = 0; trial < 200; ++trial) {
      cs::PlantState<double> s = rest.state;
      // Slack as well as taut cables: drive angles up to 0.4 rad off the rest.
      s[cs::idx::phi1] += 0.4 * U(rng), s[cs::idx::phi2] += 0.4 * U(rng), s[cs::idx::xn] += 0.02 * U(rng);
      s[cs::idx::dphi1] = 5 * U(rng), s[cs::idx::dphi2] = 5 * U(rng), s[cs::idx::dxn] = 0.2 * U(rng);
      const cs::CartInput<double> cart{0.01 * U(rng), 0.1 * U(rng), 0.0};
      const double cart_acc = 3 * U(rng), f_tip = 2 * U(rng);
      const cs::DriveCurrents<double> i{4 * U(rng), 4 * U(rng)};
      cs::CartInput<double> cart_f = cart;
      cart_f.f_tip = f_tip;
      const cs::PlantState<double> d = cs::torqueModeRhs(p, s, cart_f, i);
      const cs::PlantForces<double> f = cs::plantForces(p, s, cart_f);

      Eigen::Matrix<double, 6, 1> g, dg;
      g << s[0], s[1], s[2] - cart.x, s[3], s[4], s[5] - cart.dx;
      cs::MechanismInput<double> u(m);
      u.currents << i.i1, i.i2;
      u.cart << cart.x, u.cart_rate << cart.dx, u.cart_acceleration << cart_acc, u.tip_force << f_tip;
      cs::mechanismRhs(m, data, g, u, dg);
      worst_drive = std::max({worst_drive, std::abs(dg[3] - d[3]) / (1 + std::abs(d[3])),
                              std::abs(dg[4] - d[4]) / (1 + std::abs(d[4]))});
      worst_tip = std::max(worst_tip, std::abs(dg[5] + cart_acc - d[5]) / (1 + std::abs(d[5])));
      worst_force = std::max({worst_force, std::abs(data.cables[0].force - f.left.force),
                              std::abs(data.cables[1].force - f.right.force)});
    }
    // The same equations in another order of arithmetic (two atan calls where plant.hpp
    // takes one half-angle atan): agreement to a few rounding errors of the largest term.
    EXPECT_LT(worst_drive, 1e-12);
    EXPECT_LT(worst_tip, 1e-12);
    EXPECT_LT(worst_force, 1e-10);  // [N], of forces up to ~1e3 N
  }
}

// Eigenvalues lambda_n = beta_n L of the clamped-free beam (Blevins, Formulas for natural
// frequency and mode shape, table 8-1) and the spec's independent figures.
TEST(Mechanism, CantileverModesAreTheEulerBernoulliBeams) {
  const double lambda[5] = {1.875104, 4.694091, 7.854757, 10.995541, 14.137168};
  for (int n = 1; n <= 5; ++n) EXPECT_NEAR(cs::cantileverEigenvalue(n), lambda[n - 1], 5e-7) << n;
  const cs::CantileverData beam;
  const auto modes = cs::cantileverModes(beam, 5);
  const double pi = 3.14159265358979323846;
  const double f[3] = {10.8109, 67.7508, 189.7041}, k[3] = {4743.80, 186307.8, 1460684};
  const double gamma[3] = {1.610017, -0.892275, 0.523159};
  for (int n = 0; n < 3; ++n) {
    const auto& q = modes[static_cast<std::size_t>(n)];
    // Printed to 6-7 significant digits: bounds at half a unit of the last digit.
    EXPECT_NEAR(std::sqrt(q.stiffness / q.mass) / (2 * pi), f[n], 5e-5) << n;
    EXPECT_NEAR(q.mass, 1.028118, 5e-7) << n;
    EXPECT_NEAR(q.stiffness / k[n], 1.0, 1.1e-6) << n;
    EXPECT_NEAR(q.participation, gamma[n], 5e-7) << n;
    EXPECT_NEAR(q.damping, 2 * beam.zeta * std::sqrt(q.stiffness * q.mass), 1e-12) << n;
  }
  // Static tip compliance: the modal sum approaches L^3 / (3 E J) from below.
  const double exact = std::pow(beam.length, 3) / (3 * beam.youngs_modulus * beam.second_moment);
  const double share[3] = {0.97069, 0.99540, 0.99856};
  double sum = 0, accel = 0;
  const double accel_share[3] = {3.3939e-4, 3.3460e-4, 3.3496e-4};
  for (int n = 0; n < 5; ++n) {
    sum += 1 / modes[static_cast<std::size_t>(n)].stiffness;
    accel += modes[static_cast<std::size_t>(n)].participation / modes[static_cast<std::size_t>(n)].stiffness;
    if (n < 3) {
      EXPECT_NEAR(sum / exact, share[n], 5e-6) << n;
      EXPECT_NEAR(accel, accel_share[n], 5e-9) << n;
    }
  }
  EXPECT_LT(sum / exact, 1.0);
  EXPECT_GT(sum / exact, 0.9996);
  // Static deflection per unit cart acceleration of the uniform beam, rho A L^4 / (8 E J).
  const double rhoA = 4 * modes[0].mass / beam.length;
  EXPECT_NEAR(rhoA, 4.32892, 5e-6);
  EXPECT_NEAR(accel / (rhoA * std::pow(beam.length, 4) / (8 * beam.youngs_modulus * beam.second_moment)), 1.0, 2e-4);
  // The preset carries them.
  const cs::Mechanism<double> m3 = cs::paperStandModal(3);
  ASSERT_EQ(m3.modeCount(), 3);
  EXPECT_EQ(m3.directions[0].modes[2].stiffness, modes[2].stiffness);
}

// A test system: the mechanism with its energy balance integrated alongside,
// z = (E(t) - E(0) - integral of dE/dt's terms): the balance's residual, and the
// integral of the length term alone.
template <int Size, class InputFn>
struct BalanceSystem {
  static constexpr int size = Size + 2;
  cs::MechanismSystem<Size, InputFn> mech;
  mutable cs::MechanismData<double> data{mech.model()};
  void rhs(double t, const Eigen::Matrix<double, size, 1>& x, Eigen::Matrix<double, size, 1>& dx) const {
    const Eigen::Matrix<double, Size, 1> s = x.template head<Size>();
    Eigen::Matrix<double, Size, 1> ds;
    const cs::MechanismInput<double>& u = mech.input(t);
    cs::mechanismRhs(mech.model(), data, s, u, ds);
    const cs::MechanismPower<double> p = cs::mechanismPower(mech.model(), data, s, u);
    dx.template head<Size>() = ds;
    dx[Size] = p.rate();
    dx[Size + 1] = p.length;
  }
};

template <class InputFn, int Size>
void checkEnergy(const cs::Mechanism<double>& m, const Eigen::Matrix<double, Size, 1>& x0, InputFn inputs,
                 double duration, bool conservative, double* balance_error, double* energy_excursion, double* worst_rise) {
  using Sys = BalanceSystem<Size, InputFn>;
  Sys sys{cs::MechanismSystem<Size, InputFn>(m, inputs)};
  Eigen::Matrix<double, Size + 2, 1> z0;
  z0 << x0, 0.0, 0.0;
  cs::IntegratorOptions o;
  // Adams-Moulton up to order 12: on these lightly damped oscillators its energy error
  // stays three orders below an explicit 6(5) pair's at the same tolerance.
  o.method = cs::IntegratorMethod::adams;
  o.rtol = 1e-12;
  o.atol = 1e-15;
  o.max_steps = 1000000;
  cs::MechanismData<double> data(m);
  auto energy = [&](double t, const Eigen::Matrix<double, Size + 2, 1>& z) {
    const Eigen::Matrix<double, Size, 1> s = z.template head<Size>();
    cs::computeCables(m, data, s, sys.mech.input(t));
    return cs::mechanismEnergy(m, data, s).total();
  };
  const double E0 = energy(0.0, z0);
  double scale = E0, previous = E0;
  *balance_error = *energy_excursion = *worst_rise = 0;
  cs::integrateObserved(sys, 0.0, z0, cs::sampleTimes(duration, 0.01), {}, o,
                        [&](double t, const Eigen::Matrix<double, Size + 2, 1>& z) {
                          const double E = energy(t, z);
                          scale = std::max(scale, std::abs(E));
                          // E(t) - E(0) = integral of dE/dt: the residual of the balance.
                          *balance_error = std::max(*balance_error, std::abs(E - E0 - z[Size]));
                          *energy_excursion = std::max(*energy_excursion, std::abs(E - E0));
                          const double corrected = E - z[Size + 1];
                          if (!conservative) *worst_rise = std::max(*worst_rise, corrected - previous);
                          previous = corrected;
                        });
  *balance_error /= scale;
  *energy_excursion /= scale;
  *worst_rise /= scale;
}

cs::Mechanism<double> undamped(cs::Mechanism<double> m) {
  for (auto& d : m.directions)
    for (auto& q : d.modes) q.damping = 0;
  for (auto& c : m.cables) c.bL = 0;
  for (auto& d : m.drives) d.damping = 0;
  return m;
}

// Rest tensions that balance: T_i g_i . e_j summed to zero (the paper's: F1 from F2 = 30 N).
cs::DynamicVector<double> balancedTensions(const cs::Mechanism<double>& m) {
  cs::MechanismData<double> data(m);
  const cs::MechanismLayout l(m);
  cs::computeCables(m, data, cs::DynamicVector<double>::Zero(l.states()), cs::MechanismInput<double>(m));
  cs::DynamicVector<double> T = cs::DynamicVector<double>::Constant(l.cables, 30.0);
  if (l.cables == 2) T[0] = -30.0 * data.cables[1].pull[0] / data.cables[0].pull[0];
  return T;
}

// The initial state: the pre-loaded rest with the tip 1 mm off in every direction and the
// drives turning.
template <int Size>
Eigen::Matrix<double, Size, 1> disturbedRest(const cs::Mechanism<double>& m) {
  const cs::MechanismLayout l(m);
  Eigen::Matrix<double, Size, 1> x = cs::mechanismRest(m, balancedTensions(m)).state;
  for (int j = 0; j < l.directions; ++j) x[l.mode(j, 0)] += 1e-3 * (j + 1);
  for (int i = 0; i < l.cables; ++i) x[l.rate(l.drive(i))] = 0.3 * (i % 2 ? -1 : 1);
  return x;
}

// Currents, a moving cart and a tip force, or (forced = false) none: one input type, so
// that the integrator is compiled once per state size.
struct TestInputs {
  bool forced = true;
  void operator()(double t, cs::MechanismInput<double>& u) const {
    if (!forced) return;
    for (Eigen::Index i = 0; i < u.currents.size(); ++i) u.currents[i] = 0.5 * std::sin(7 * t + i);
    for (Eigen::Index j = 0; j < u.cart.size(); ++j) {
      const double w = 2 * (j + 1);
      u.cart[j] = 0.002 * std::sin(w * t);
      u.cart_rate[j] = 0.002 * w * std::cos(w * t);
      u.cart_acceleration[j] = -0.002 * w * w * std::sin(w * t);
      u.tip_force[j] = 0.3 * std::cos(3 * t);
    }
  }
};

template <int Size>
void checkPresetEnergy(const cs::Mechanism<double>& m) {
  double balance = 0, excursion = 0, rise = 0;
  // Undamped, no input: only the length term changes E.
  const cs::Mechanism<double> free = undamped(m);
  checkEnergy<TestInputs, Size>(free, disturbedRest<Size>(free), {false}, 10.0, true, &balance, &excursion, &rise);
  std::printf("%s, undamped: balance residual %.2e of E, E itself strays by %.2e\n", m.name.c_str(), balance, excursion);
  // 10 s at rtol 1e-12: the residual is the integrator's error (2-7e-10 measured).
  EXPECT_LT(balance, 2e-9) << m.name;
  // Without the length term the balance would be off by E's own excursion (7e-4 to 1.1e-3).
  EXPECT_GT(excursion, 1e-4) << m.name;
  // Damped, no input, 2 s: E less the length work only decreases.
  checkEnergy<TestInputs, Size>(m, disturbedRest<Size>(m), {false}, 2.0, false, &balance, &excursion, &rise);
  std::printf("%s, damped: balance residual %.2e, largest rise %.2e\n", m.name.c_str(), balance, rise);
  EXPECT_LT(balance, 1e-11) << m.name;  // 1-4e-12 measured
  EXPECT_LE(rise, 1e-15) << m.name;
  // Everything on for 2 s: currents, a moving cart, a tip force.
  checkEnergy<TestInputs, Size>(m, disturbedRest<Size>(m), {true}, 2.0, false, &balance, &excursion, &rise);
  std::printf("%s, forced: balance residual %.2e\n", m.name.c_str(), balance);
  EXPECT_LT(balance, 3e-11) << m.name;  // 5-8e-12 measured
}

TEST(Mechanism, EnergyBalanceOfThePaperStand) { checkPresetEnergy<6>(cs::paperStand()); }
TEST(Mechanism, EnergyBalanceOfTheThreeModeCantilever) { checkPresetEnergy<10>(cs::paperStandModal(3)); }
TEST(Mechanism, EnergyBalanceOfTheQuill) { checkPresetEnergy<12>(cs::quill4()); }

// In position mode the servos hold phi'' = 0: their work replaces the currents' in the
// balance. dE/dt along the flow by central differences in time (the state along its
// rate, the cart along its motion) against mechanismPower's rate, at a disturbed rest
// with the cart moving and a tip force, on every kind of preset.
TEST(Mechanism, InPositionModeTheServosWorkIsTheEnergysRate) {
  for (const cs::Mechanism<double>& m : {cs::paperStand(), cs::paperStandModal(3), cs::quill4()}) {
    const cs::MechanismLayout l(m);
    cs::MechanismData<double> data(m);
    cs::MechanismInput<double> u(m);
    TestInputs{}(0.37, u);
    u.drive_mode = cs::DriveMode::position;
    Eigen::VectorXd x = cs::mechanismRest(m, balancedTensions(m)).state, dx(l.states());
    for (int j = 0; j < l.directions; ++j) x[l.mode(j, 0)] += 1e-3 * (j + 1), x[l.rate(l.mode(j, 0))] = 0.01;
    for (int i = 0; i < l.cables; ++i) x[l.rate(l.drive(i))] = 0.3 * (i % 2 ? -1 : 1);
    cs::mechanismRhs(m, data, x, u, dx);
    const double rate = cs::mechanismPower(m, data, x, u).rate();
    const auto energyAt = [&](double h) {
      cs::MechanismInput<double> v = u;
      v.cart += h * u.cart_rate;
      const Eigen::VectorXd y = x + h * dx;
      cs::computeCables(m, data, y, v);
      return cs::mechanismEnergy(m, data, y).total();
    };
    const double h = 1e-5;  // [s]
    const double fd = (energyAt(h) - energyAt(-h)) / (2 * h);
    std::printf("%s, position mode: dE/dt %.9e W, central difference %.9e W\n", m.name.c_str(), rate, fd);
    // The difference's rounding, which grows as 1 / h (3e-8 W at h = 1e-7 s), dominates
    // its truncation: 1e-10 to 4e-10 W measured of rates near 0.5 W.
    EXPECT_NEAR(fd, rate, 2e-9) << m.name;
  }
}

template <int Size>
void checkJacobian(const cs::Mechanism<double>& m) {
  cs::MechanismSystem<Size, TestInputs> sys(m);
  Eigen::Matrix<double, Size, 1> x = disturbedRest<Size>(m);
  const double t = 0.37;
  const Eigen::Matrix<double, Size, Size> J = cs::jacobian<Size>(
      [&](const Eigen::Matrix<cs::JacobianScalar, Size, 1>& xa) {
        Eigen::Matrix<cs::JacobianScalar, Size, 1> d;
        sys.rhs(t, xa, d);
        return d;
      },
      x);
  double worst = 0;
  for (int k = 0; k < Size; ++k) {
    const double h = 1e-5 * std::max(1e-3, std::abs(x[k]));
    Eigen::Matrix<double, Size, 1> xp = x, xm = x, dp, dm;
    xp[k] += h, xm[k] -= h;
    sys.rhs(t, xp, dp), sys.rhs(t, xm, dm);
    const Eigen::Matrix<double, Size, 1> fd = (dp - dm) / (2 * h);
    worst = std::max(worst, (fd - J.col(k)).norm() / std::max(1.0, J.col(k).norm()));
  }
  // Central differences' truncation error (h^2 f''' / 6) and rounding (eps |f| / h).
  std::printf("%s: Jacobian against central differences %.2e\n", m.name.c_str(), worst);
  EXPECT_LT(worst, 2e-8) << m.name;  // 4-5e-9 measured
}

TEST(Mechanism, JacobiansAgreeWithCentralDifferences) {
  checkJacobian<6>(cs::paperStand());
  checkJacobian<10>(cs::paperStandModal(3));
  checkJacobian<12>(cs::quill4());
}

// The analytic static stiffness against the linearisation (automatic differentiation of
// the equations of motion): the tip columns of d q_jn'' / d q_kl.
template <int Size>
void checkStiffness(const cs::Mechanism<double>& m) {
  const cs::MechanismLayout l(m);
  cs::MechanismSystem<Size, TestInputs> sys(m, {false});
  Eigen::Matrix<double, Size, 1> x = cs::mechanismRest(m, balancedTensions(m)).state;
  // Off the rest, so that the cables are not at their symmetric positions.
  for (int j = 0; j < l.directions; ++j) x[l.mode(j, 0)] += 4e-3 * (j + 1);
  cs::MechanismData<double> data(m);
  cs::computeCables(m, data, x, cs::MechanismInput<double>(m));
  const cs::TipStiffness<double> K = cs::tipStiffness(m, data);
  const Eigen::Matrix<double, Size, Size> A = cs::jacobian<Size>(
      [&](const Eigen::Matrix<cs::JacobianScalar, Size, 1>& xa) {
        Eigen::Matrix<cs::JacobianScalar, Size, 1> d;
        sys.rhs(0.0, xa, d);
        return d;
      },
      x);
  const Eigen::MatrixXd Kc = K.elastic + K.geometric;
  double worst = 0;
  for (int j = 0; j < l.directions; ++j)
    for (int k = 0; k < l.directions; ++k)
      for (int n = 0; n < l.modes; ++n) {
        const auto& mode = m.directions[static_cast<std::size_t>(j)].modes[static_cast<std::size_t>(n)];
        const double from_A = -mode.mass * A(l.rate(l.mode(j, n)), l.mode(k, 0)) -
                              (j == k && n == 0 ? mode.stiffness : 0.0);
        EXPECT_NEAR(from_A, Kc(j, k), 1e-14 * Kc.norm()) << m.name << " " << j << k << n;  // rounding
        worst = std::max(worst, std::abs(from_A - Kc(j, k)) / Kc.norm());
      }
  std::printf("%s: static stiffness against the linearisation %.2e; K_g/K_e %.2e\n", m.name.c_str(), worst,
              K.geometric.norm() / K.elastic.norm());
  // The tension-dependent term (T / kL of the elastic one, ~1e-3) is far above that bound:
  // the comparison would catch its loss.
  EXPECT_GT(K.geometric.norm(), 1e-4 * K.elastic.norm()) << m.name;
}

TEST(Mechanism, StaticStiffnessIsTheLinearisations) {
  checkStiffness<6>(cs::paperStand());
  checkStiffness<10>(cs::paperStandModal(3));
  checkStiffness<12>(cs::quill4());
}

// The world-frame Hessian of chi, formed (cableHessian) and applied to a vector
// (cableHessianTimes), against central differences of the analytic world gradient
// R (g_h, g_v, g_w), with D off the pulley plane (w != 0) as when the quill's tip crosses it.
TEST(Mechanism, CableHessianIsTheGradientsCentralDifference) {
  const cs::Mechanism<double> m = cs::quill4();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst = 0;
  for (int i = 0; i < m.cableCount(); ++i) {
    const cs::PulleyFrame<double> f = cs::pulleyFrame(m, i);
    const Eigen::Matrix3d R = cs::pulleyRotation(f);
    const double rho = m.cables[static_cast<std::size_t>(i)].radius - m.tip_radius;
    const Eigen::Vector3d D(0.4 + 0.05 * u(rng), 0.03 * u(rng), 0.02 * u(rng));
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    auto gradient = [&](const Eigen::Vector3d& P) {  // P: the tip's world offset
      const Eigen::Vector3d d = D + R.transpose() * P;
      const cs::CableShape<double> c = cs::cableShape<double>(d[0], d[1], d[2], rho);
      return Eigen::Vector3d(R * Eigen::Vector3d(c.g_h, c.g_v, c.g_w));
    };
    const double h = 1e-6;
    const Eigen::Vector3d fd = (gradient(h * x) - gradient(-h * x)) / (2 * h);
    const cs::CableShape<double> c = cs::cableShape<double>(D[0], D[1], D[2], rho);
    const Eigen::Vector3d times = cs::cableHessianTimes(f, c, rho, x);
    worst = std::max(worst, (times - fd).norm() / fd.norm());
    EXPECT_LT((cs::cableHessian(f, c, rho) * x - times).norm(), 1e-14 * times.norm());
  }
  std::printf("cable Hessian against central differences of the gradient: %.2e\n", worst);
  EXPECT_LT(worst, 2e-10);  // 2.5e-11 measured; the rounding of the gradient, 1e-16/h, bounds it near 1e-10
}

// At the paper's rest the cables' stiffness is that of plant.hpp's locked-drive equations.
TEST(Mechanism, PaperStandStiffnessIsTheLockedCables) {
  const cs::Parameters<double> p;
  const cs::PreloadedRest<double> rest = cs::preloadedRest(p);
  const cs::Mechanism<double> m = cs::paperStand(p);
  cs::MechanismData<double> data(m);
  Eigen::Matrix<double, 6, 1> x = rest.state;
  cs::computeCables(m, data, x, cs::MechanismInput<double>(m));
  const double K = (cs::tipStiffness(m, data).total())(0, 0);
  // -d x_n''/d x_n m of the locked-cable plant, by a central difference.
  const double h = 1e-7;
  auto acc = [&](double xn) {
    return cs::lockedCablesRhs(p, cs::TipState<double>(xn, 0.0), cs::CartInput<double>{},
                               rest.state[cs::idx::phi1], rest.state[cs::idx::phi2])[1];
  };
  EXPECT_NEAR(K, -(acc(h) - acc(-h)) / (2 * h) * p.m, 1e-6 * K);
}

TEST(Mechanism, FloatAndAutoDiffAgreeWithDouble) {
  const cs::Mechanism<double> m = cs::quill4();
  Eigen::Matrix<double, 12, 1> x = disturbedRest<12>(m);
  cs::MechanismInput<double> u(m);
  TestInputs{}(0.2, u);
  cs::MechanismData<double> data(m);
  Eigen::Matrix<double, 12, 1> d;
  cs::mechanismRhs(m, data, x, u, d);

  const cs::Mechanism<float> mf = m.cast<float>();
  cs::MechanismData<float> df(mf);
  Eigen::Matrix<float, 12, 1> dfl;
  cs::mechanismRhs(mf, df, Eigen::Matrix<float, 12, 1>(x.cast<float>()), u.cast<float>(), dfl);
  // float carries 24 bits: a few ulps of the largest term (the cable forces, ~30 N, on
  // ~1e-3 kg m^2 rotors).
  EXPECT_LT((dfl.cast<double>() - d).norm(), 1e-4 * d.norm());

  using AD = cs::JacobianScalar;  // the Jacobian tests' scalar: compiled once
  const cs::Mechanism<AD> ma = m.cast<AD>();
  cs::MechanismData<AD> da(ma);
  Eigen::Matrix<AD, 12, 1> xa = x.cast<AD>();
  xa[4] = AD::variable(x[4], 0);  // q_x
  Eigen::Matrix<AD, 12, 1> dad;
  cs::mechanismRhs(ma, da, xa, u.cast<AD>(), dad);
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(cs::value(dad[k]), d[k], 1e-12 * (1 + std::abs(d[k])));
}

TEST(Mechanism, LayoutNamesAndUnitsDeriveFromTheDescription) {
  const cs::Mechanism<double> q = cs::quill4();
  const cs::MechanismLayout l(q);
  EXPECT_EQ(l.positions(), 6);
  EXPECT_EQ(l.states(), 12);
  EXPECT_EQ(cs::stateName(q, l.mode(1, 0)), "q_z1");
  EXPECT_EQ(cs::stateName(q, l.rate(l.drive(3))), "dphi4");
  EXPECT_EQ(cs::stateUnit(q, l.rate(l.mode(0, 0))), "m/s");
  EXPECT_EQ(cs::stateUnit(q, l.drive(2)), "rad");
  const cs::Mechanism<double> c = cs::paperStandModal(2);
  EXPECT_EQ(cs::stateName(c, 3), "q_x2");
  EXPECT_THROW(cs::MechanismSystem<6>{c}, std::invalid_argument);
}

// The presets' layouts at compile time are their descriptions', and the loop sizes they
// give are the ones counted by hand: 2 (N + d M) plant states in torque mode, 2 d M in
// position mode, N + d filters; a continuous observer's estimate as long as its gain.
TEST(Mechanism, ThePresetsCompileTimeLayoutsAreTheirDescriptions) {
  using cs::DriveMode;
  static_assert(cs::paperStandLayout.plantStates(DriveMode::torque) == 6 &&
                    cs::paperStandLayout.plantStates(DriveMode::position) == 2 && cs::paperStandLayout.filters() == 3,
                "the stand's loop sizes at compile time");
  struct Preset {
    cs::Mechanism<double> m;
    cs::MechanismLayout layout;
    int torque, position, filters;
  };
  const Preset presets[] = {{cs::paperStand(), cs::paperStandLayout, 6, 2, 3},
                            {cs::paperStandModal(3), cs::paperStandModalLayout(3), 10, 6, 3},
                            {cs::quill4(), cs::quill4Layout, 12, 4, 6}};
  for (const Preset& p : presets) {
    EXPECT_TRUE(cs::MechanismLayout(p.m) == p.layout) << p.m.name;
    EXPECT_EQ(p.layout.plantStates(DriveMode::torque), p.torque) << p.m.name;
    EXPECT_EQ(p.layout.plantStates(DriveMode::position), p.position) << p.m.name;
    EXPECT_EQ(p.layout.filters(), p.filters) << p.m.name;
    cs::MechanismCascadeSettings settings;
    settings.method = cs::TensionMethod::improved;
    const cs::MechanismCascade cascade(p.m, settings);
    for (const DriveMode mode : {DriveMode::torque, DriveMode::position})
      for (const bool tip_force : {false, true})
        EXPECT_EQ(p.layout.estimate(mode, tip_force),
                  cs::continuousObserverFor(cascade, cs::observerPolesFor(p.m, {}, tip_force), mode).gain().rows())
            << p.m.name;
  }
  EXPECT_TRUE(cs::paperStandModalLayout(2) != cs::paperStandLayout);
  EXPECT_THROW(cs::paperStandModalLayout(0), std::invalid_argument);
}

void expectMessage(const cs::Mechanism<double>& m, const std::string& part) {
  try {
    cs::validate(m);
    ADD_FAILURE() << "no error for " << part;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(Mechanism, BadDescriptionsAreNamed) {
  cs::validate(cs::paperStand());
  cs::validate(cs::quill4());
  cs::Mechanism<double> m = cs::quill4();
  m.cables.pop_back(), m.drives.pop_back(), m.cables.pop_back(), m.drives.pop_back();
  expectMessage(m, "2 cables cannot hold a tip in 2 direction(s): at least d + 1 = 3");
  m = cs::quill4();
  m.cables[3].anchor = m.cables[1].anchor;
  expectMessage(m, "cables 2 and 4 have coincident anchors at (0.6, 0.8, 0) m");
  m = cs::paperStand();
  m.cables[0].anchor = m.tip_rest;  // zero length
  expectMessage(m, "cable 1 horizontal distance from drive to tip at rest [m] must be > 0, got 0");
  m = cs::paperStand();
  m.cables[1].anchor = cs::Vector3<double>(0.004, 0.95, 0);  // shorter than the pulleys' offset
  expectMessage(m, "cable 2 free length squared at rest L^2 [m^2] must be > 0, got -");
  m = cs::paperStandModal(2);
  m.directions[0].modes[1].mass = -1;
  expectMessage(m, "mode q_x2 modal mass [kg] must be > 0, got -1");
  m.directions[0].modes[1].mass = 1, m.directions[0].modes[1].stiffness = 0;
  expectMessage(m, "mode q_x2 modal stiffness [N/m] must be > 0, got 0");
  m = cs::paperStand();
  m.drives[1].inertia = 0;
  expectMessage(m, "drive 2 rotor inertia [kg m^2] must be > 0, got 0");
  m = cs::paperStand();
  m.directions[0].modes.clear();
  expectMessage(m, "direction 'x' mode count M must be >= 1, got 0");
  m = cs::quill4();
  m.directions[1].axis = cs::Vector3<double>(0.6, 0, 0.8);
  expectMessage(m, "direction 'z' axis . axis of direction 'x' must be 0, got 0.6");
  m = cs::paperStand();
  m.cables[0].winding = 2;
  expectMessage(m, "cable 1 winding must be +1 or -1, got 2");
  EXPECT_THROW(cs::cantileverModes({}, 0), std::invalid_argument);
  // Geometry that stops existing during a run names the cable and where the tip is.
  const cs::Mechanism<double> p = cs::paperStand();
  cs::MechanismData<double> data(p);
  Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();
  x[2] = 0.7;  // beyond drive 2
  try {
    cs::computeCables(p, data, x, cs::MechanismInput<double>(p));
    ADD_FAILURE() << "no error beyond the drive";
  } catch (const std::domain_error& e) {
    EXPECT_NE(std::string(e.what()).find("impossible cable 2 geometry: (h, v, w) = (-0.1, 0.15, 0)"),
              std::string::npos) << e.what();
  }
  // The real-time form says so instead, its output untouched; where the cables reach it
  // is mechanismRhs itself.
  const cs::MechanismInput<double> u(p);
  Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Constant(7.0);
  EXPECT_FALSE(cs::reachingMechanismRhs(p, data, x, u, d));
  EXPECT_EQ(d, (Eigen::Matrix<double, 6, 1>::Constant(7.0)));
  x[2] = 1e-3, x[5] = 0.1;
  Eigen::Matrix<double, 6, 1> thrown;
  cs::mechanismRhs(p, data, x, u, thrown);
  EXPECT_TRUE(cs::reachingMechanismRhs(p, data, x, u, d));
  EXPECT_EQ(d, thrown);
  // Rest tensions that do not balance.
  const cs::DynamicVector<double> unbalanced = cs::DynamicVector<double>::LinSpaced(4, 30, 60);
  EXPECT_THROW(cs::mechanismRest(cs::quill4(), unbalanced), std::invalid_argument);
}

}  // namespace
