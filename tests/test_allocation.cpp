// The controller step performs no heap allocation (it must fit a real-time loop):
// a replaced global operator new counts allocations while the step runs.
#include <cablestiff/control/controller.hpp>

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

TEST(RealTime, TheCounterSeesAnAllocation) {
  allocation_counter::allocations = 0;
  allocation_counter::counting = true;
  void* p = ::operator new(32);  // a direct call, which the compiler may not elide
  allocation_counter::counting = false;
  ::operator delete(p);
  EXPECT_GE(allocation_counter::allocations, 1);
}
