// A user's translation unit of the build-cost budget (docs/performance.md, "Build cost"):
// it includes the simulator and runs the default trajectory in both drive modes on the
// stand's sampled loop, printing the peak tracking errors. scripts/compile-times.sh times
// it header-only and against cablestiff::compiled; the test runs it.
#include <cablestiff/sim/closed_loop.hpp>

#include <cstdio>

int main() {
  using namespace cablestiff;
  const Parameters<double> plant{};
  const MoveSequence moves = defaultMoves();
  ClosedLoopOptions o;
  for (DriveMode mode : {DriveMode::torque, DriveMode::position}) {
    o.mode = mode;
    const ClosedLoopResult r = simulate(plant, moves, o);
    std::printf("%s mode: peak tracking error %.4e m\n",
                mode == DriveMode::torque ? "torque" : "position", r.peakError());
  }
  return 0;
}
