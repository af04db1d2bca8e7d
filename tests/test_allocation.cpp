// The controller step performs no heap allocation (it must fit a real-time loop):
// the C library's allocation functions, replaced, count allocations while the step runs
// (operator new and Eigen's dynamic matrices both reach them).
#include <cablestiff/control/controller.hpp>
#include <cablestiff/mechanism/cascade.hpp>
#include <cablestiff/mechanism/controller.hpp>
#include <cablestiff/mechanism/dynamics.hpp>
#include <cablestiff/mechanism/presets.hpp>
#include <cablestiff/mechanism/tension_distribution.hpp>
#include <cablestiff/mechanism/tip_paths.hpp>

#include <gtest/gtest.h>

#include <cmath>

#include "support/allocation_counter.hpp"

using namespace cablestiff;

// Steps of the default trajectory with a plausible measurement; every 100th sample comes
// 0.5 Ts late and every 250th measurement is NaN (the late and the rejecting paths).
template <DriveMode Mode, template <DriveMode> class ObserverOf = LuenbergerObserver>
long allocationsInSteps(bool compensate) {
  CascadeSettings s;
  s.half_sample_compensation = compensate;
  CascadeController<Mode, ObserverOf<Mode>> ctl(Parameters<double>{}, s);
  const MoveSequence traj = defaultMoves();
  ctl.initialise(0.0, traj);
  const auto rest = preloadedRest(Parameters<double>{}, 30.0);
  allocation_counter::allocations = 0;
  allocation_counter::counting = true;
  for (int k = 1; k <= 1700; ++k) {
    const double t = k * 1e-3 + (k % 100 == 0 ? 0.5e-3 : 0.0);
    const double xn = k % 250 == 0 ? std::nan("") : traj.evaluate(t).x;
    if constexpr (Mode == DriveMode::torque) {
      ctl.step(t, Eigen::Vector3d(rest.state[0], rest.state[1], xn), traj);
    } else {
      ctl.step(t, Eigen::Matrix<double, 1, 1>(xn), traj);
    }
  }
  allocation_counter::counting = false;
  return allocation_counter::allocations;
}

TEST(RealTime, TorqueModeStepDoesNotAllocate) {
  EXPECT_EQ(allocationsInSteps<DriveMode::torque>(false), 0);
  EXPECT_EQ(allocationsInSteps<DriveMode::torque>(true), 0);
  EXPECT_EQ((allocationsInSteps<DriveMode::torque, DisturbanceObserver>(false)), 0);
  EXPECT_EQ((allocationsInSteps<DriveMode::torque, DisturbanceObserver>(true)), 0);
}

TEST(RealTime, PositionModeStepDoesNotAllocate) {
  EXPECT_EQ(allocationsInSteps<DriveMode::position>(false), 0);
  EXPECT_EQ(allocationsInSteps<DriveMode::position>(true), 0);
  EXPECT_EQ((allocationsInSteps<DriveMode::position, DisturbanceObserver>(false)), 0);
  EXPECT_EQ((allocationsInSteps<DriveMode::position, DisturbanceObserver>(true)), 0);
}

// A mechanism's equations with its workspace, and a tension distribution (including the
// improved form's exact search, which an infeasible wrench reaches) allocate nothing.
TEST(RealTime, MechanismEquationsAndTensionDistributionDoNotAllocate) {
  const Mechanism<double> m = quill4();
  MechanismData<double> data(m);
  MechanismInput<double> u(m);
  Eigen::Matrix<double, 12, 1> x = Eigen::Matrix<double, 12, 1>::Zero(), dx;
  Eigen::MatrixXd A(2, 4);
  Eigen::VectorXd w(2), f(4);
  TensionDistributor improved(4, 2, TensionMethod::improved);
  allocation_counter::allocations = 0;
  allocation_counter::counting = true;
  int feasible = 0;
  for (int k = 0; k < 100; ++k) {
    x[4] = 1e-4 * k;
    mechanismRhs(m, data, x, u, dx);
    structureMatrix(m, data, A);
    w << 3.0 * k, -1.5 * k;  // up to 300 N: beyond the 100 N cables for the last ones
    feasible += improved.distribute(A, w, f);
  }
  allocation_counter::counting = false;
  EXPECT_EQ(allocation_counter::allocations, 0);
  EXPECT_GT(feasible, 10);
  EXPECT_LT(feasible, 90);
}

// The generic cascade's step, with the improved distribution and with the paper's.
TEST(RealTime, MechanismCascadeStepDoesNotAllocate) {
  for (TensionMethod method : {TensionMethod::improved, TensionMethod::preload}) {
    const Mechanism<double> m = method == TensionMethod::preload ? paperStand() : quill4();
    MechanismCascadeSettings s;
    s.method = method;
    MechanismCascade cascade(m, s);
    const Eigen::VectorXd c = cascade.restFilter();
    const MechanismLayout l(m);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(l.states());
    x.head(l.cables) = c.head(l.cables);
    TipReference r(l.directions);
    MechanismCascadeOutput out(l.cables, l.directions);
    allocation_counter::allocations = 0;
    allocation_counter::counting = true;
    for (int k = 0; k < 100; ++k) {
      x[l.mode(0, 0)] = 1e-6 * k;  // up to 0.1 mm: cable forces 30 +- 3 N
      r.dddx[0] = 0.1 * k;
      cascade.evaluate(c, x, r, out);
    }
    allocation_counter::counting = false;
    EXPECT_EQ(allocation_counter::allocations, 0);
    EXPECT_TRUE(out.feasible);
  }
}

// The generic sampled controller's step: on the quill (improved distribution, the
// decoupled observer) along the circle and on the three-mode cantilever (the paper's
// distribution, the Sylvester-designed observer) along the paper's C1 moves, the tip
// measured on its path; every 100th sample 0.5 Ts late, every 250th measurement NaN,
// every 7th the true state (the rest; stepIdeal); plain, with the computation delay, with
// half-sample compensation and with a tip-force estimate; in position mode with the
// servos read at the command (the servo iteration), and at the ramps' end with the chord
// slope and the tip-force estimate.
TEST(RealTime, MechanismControllerStepDoesNotAllocate) {
  for (int variant = 0; variant < 12; ++variant) {
    const bool quill = variant % 2 == 0;
    const int kind = variant / 2;
    const Mechanism<double> m = quill ? quill4() : paperStandModal(3);
    MechanismControllerSettings s;
    s.cascade.method = quill ? TensionMethod::improved : TensionMethod::preload;
    s.computation_delay = kind == 1;
    s.half_sample_compensation = kind == 2 || kind == 5;
    s.drive_mode = kind >= 4 ? DriveMode::position : DriveMode::torque;
    s.servo_reading = kind == 5 ? ServoReading::rampEnd : ServoReading::command;
    MechanismController ctl(m, s, observerPolesFor(m, {}, kind == 3 || kind == 5));
    const FadedCircle circle;
    const MovesAlong moves{defaultMoves(MoveProfile::c1), Eigen::VectorXd::Ones(1)};
    const auto reference = [&](double t, Side side, TipReference& r) { quill ? circle(t, r) : moves(t, side, r); };
    ctl.initialise(0.0, reference);
    const MechanismLayout l(m);
    Eigen::VectorXd y = Eigen::VectorXd::Zero(ctl.observer().measurementSize());
    ctl.observer().measure(ctl.observer().restState(), y);
    y.tail(l.directions).setZero();
    const Eigen::VectorXd rest = ctl.observer().restState();
    int regular = 0;
    allocation_counter::allocations = 0;
    allocation_counter::counting = true;
    for (int k = 1; k <= 1700; ++k) {
      const double t = k * 1e-3 + (k % 100 == 0 ? 0.5e-3 : 0.0);
      y[y.size() - l.directions] = k % 250 == 0 ? std::nan("") : 0.0;
      regular += (k % 7 == 0 ? ctl.stepIdeal(t, rest, reference) : ctl.step(t, y, reference)).status.regular();
    }
    allocation_counter::counting = false;
    EXPECT_EQ(allocation_counter::allocations, 0) << m.name;
    EXPECT_GT(regular, 1600) << m.name;  // the late and the rejected ones aside
  }
}

// The counter sees what the steps could allocate: an operator new, and an Eigen vector's
// storage (Eigen takes it from std::malloc, not operator new).
TEST(RealTime, TheCounterSeesAnAllocation) {
  allocation_counter::allocations = 0;
  allocation_counter::counting = true;
  void* p = ::operator new(32);  // a direct call, which the compiler may not elide
  allocation_counter::counting = false;
  ::operator delete(p);
  EXPECT_EQ(allocation_counter::allocations, 1);
  allocation_counter::allocations = 0;
  allocation_counter::counting = true;
  {
    Eigen::VectorXd v = Eigen::VectorXd::Constant(64, 1.0);
    volatile double sink = v.sum();
    (void)sink;
  }
  allocation_counter::counting = false;
  EXPECT_EQ(allocation_counter::allocations, 1);
}
