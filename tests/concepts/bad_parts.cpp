// Observers and a controller that do not model their concept (tests/check_concept_messages.cmake
// compiles this file once per case and expects the library's message for it).
#include <cablestiff/control/controller.hpp>

using namespace cablestiff;

#if defined(NO_TYPES)
struct Bad {};
#elif defined(NO_STEP)
struct Bad {  // the types and estimate access of a torque-mode observer, but no step
  static constexpr int NQ = 3, NS = 6, NX = 6;
  using State = Eigen::Matrix<double, 6, 1>;
  using Measurement = Eigen::Vector3d;
  using ModelState = State;
  const State& estimate() const { return x; }
  void setEstimate(const State& v) { x = v; }
  const State& restState() const { return x; }
  DriveCurrents<double> restInput() const { return {}; }
  static ModelState modelState(const State& v) { return v; }
  static double tipForce(const State&) { return 0; }
  State x = State::Zero();
};
#elif defined(WRONG_MODE)
using Bad = LuenbergerObserver<DriveMode::position>;  // in a torque-mode controller
#elif defined(COMMAND_BY_VALUE)
struct BadController {  // step returns a copy: the loop holds a reference to the command
  static constexpr DriveMode mode = DriveMode::torque;
  using Measurement = Eigen::Vector3d;
  template <class Traj>
  void initialise(double, const Measurement&, const Traj&) {}
  template <class Traj>
  DriveCommand step(double, const Measurement&, const Traj&) { return {}; }
  const DriveCommand& command() const { return held; }
  double samplePeriod() const { return 1e-3; }
  DriveCommand held;
};
#endif

int main() {
#if defined(COMMAND_BY_VALUE)
  return SampledControllerCheck<BadController, TrajectoryRef>::value ? 0 : 1;
#else
  return sizeof(CascadeController<DriveMode::torque, Bad>) > 0 ? 0 : 1;
#endif
}
