// The controller step performs no heap allocation (it must fit a real-time loop):
// a replaced global operator new counts allocations while the step runs.
#include <cablestiff/control/controller.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// GCC sees free() of a pointer that came from operator new and warns, although the
// replaced operator new above obtained it from malloc.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

using namespace cablestiff;

template <DriveMode Mode>
long allocationsInSteps(bool compensate) {
  CascadeSettings s;
  s.half_sample_compensation = compensate;
  CascadeController<Mode> ctl(s);
  const MoveSequence traj = defaultMoves();
  ctl.initialise(0.0, traj);
  const auto rest = preloadedRest(Parameters<double>{}, 30.0);
  g_allocations = 0;
  g_counting = true;
  for (int k = 1; k <= 1700; ++k) {
    const double t = k * 1e-3;
    const double xn = traj.evaluate(t).x;  // a plausible measurement
    if constexpr (Mode == DriveMode::torque) {
      ctl.step(t, Eigen::Vector3d(rest.state[0], rest.state[1], xn), traj);
    } else {
      ctl.step(t, Eigen::Matrix<double, 1, 1>(xn), traj);
    }
  }
  g_counting = false;
  return g_allocations;
}

TEST(RealTime, TorqueModeStepDoesNotAllocate) {
  EXPECT_EQ(allocationsInSteps<DriveMode::torque>(false), 0);
  EXPECT_EQ(allocationsInSteps<DriveMode::torque>(true), 0);
}

TEST(RealTime, PositionModeStepDoesNotAllocate) {
  EXPECT_EQ(allocationsInSteps<DriveMode::position>(false), 0);
  EXPECT_EQ(allocationsInSteps<DriveMode::position>(true), 0);
}

TEST(RealTime, TheCounterSeesAnAllocation) {
  g_allocations = 0;
  g_counting = true;
  void* p = ::operator new(32);  // a direct call, which the compiler may not elide
  g_counting = false;
  ::operator delete(p);
  EXPECT_GE(g_allocations, 1);
}
