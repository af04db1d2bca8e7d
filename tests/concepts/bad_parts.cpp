// Observers (a stand's, a mechanism loop's and a mechanism controller's), a controller, a
// recorder, a continuous law and a trajectory that do not model their concept, and a
// mechanism loop whose observer's header is missing (tests/check_concept_messages.cmake
// compiles this file once per case and expects the library's message for it).
#include <cablestiff/control/controller.hpp>
#if defined(RECORDER_WRONG_ARGUMENT) || defined(NEITHER_CONTROLLER_NOR_LAW)
#include <cablestiff/sim/closed_loop.hpp>
#elif defined(LAW_FOR_DOUBLE_ONLY)
#include <cablestiff/control/continuous_law.hpp>
#elif defined(MECHANISM_OBSERVER_WITHOUT_RATE) || defined(MECHANISM_OBSERVER_WITHOUT_CAST)
#include <cablestiff/mechanism/continuous_loop.hpp>
#include <cablestiff/mechanism/loop_linearization.hpp>
#include <cablestiff/mechanism/presets.hpp>
#elif defined(MECHANISM_SAMPLED_OBSERVER_WITHOUT_PREDICT)
#include <cablestiff/mechanism/controller.hpp>
#include <cablestiff/mechanism/presets.hpp>
#elif defined(MECHANISM_LOOP_WITHOUT_OBSERVER_HEADER)
#include <cablestiff/mechanism/continuous_loop.hpp>  // not continuous_observer.hpp
#endif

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
#elif defined(RECORDER_WRONG_ARGUMENT)
struct BadRecorder {  // takes the plant state, not the record
  void operator()(const PlantState<double>&) {}
};
#elif defined(NEITHER_CONTROLLER_NOR_LAW)
struct Neither {  // a controller's mode without its samplePeriod(), a law's without its size
  static constexpr DriveMode mode = DriveMode::torque;
};
#elif defined(NOT_A_TRAJECTORY)
struct BadTrajectory {  // a position without its derivatives, and no breakpoints
  double evaluate(double) const { return 0; }
  double duration() const { return 1; }
};
#elif defined(LAW_FOR_DOUBLE_ONLY)
struct BadLaw {  // its rate is not a template on the scalar: the loop could not be linearised
  static constexpr DriveMode mode = DriveMode::position;
  static constexpr int size = 0;
  DriveMotion<double> rate(double, const Eigen::Matrix<double, 0, 1>&, const Eigen::Matrix<double, 1, 1>&,
                           const ReferenceOf<double>&, Eigen::Matrix<double, 0, 1>&) const {
    return {};
  }
  Eigen::Matrix<double, 0, 1> restState() const { return {}; }
};
#elif defined(MECHANISM_OBSERVER_WITHOUT_RATE) || defined(MECHANISM_OBSERVER_WITHOUT_CAST)
struct BadMechanismObserver {  // the estimate's layout, but no rate(z, y, x, u, dz)
  Mechanism<double> m = paperStand();
  const Mechanism<double>& model() const { return m; }
  int size() const { return 6; }
  int measurementSize() const { return 3; }
  DriveMode driveMode() const { return DriveMode::torque; }
  Eigen::VectorXd restEstimate() const { return Eigen::VectorXd::Zero(6); }
  void modelState(const Eigen::VectorXd&, Eigen::VectorXd&) const {}
};
#if defined(MECHANISM_OBSERVER_WITHOUT_CAST)
struct OwnMechanismObserver : BadMechanismObserver {  // a loop's observer, which a linearisation cannot cast to jets
  void rate(const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
            const Eigen::Ref<const Eigen::VectorXd>&, const MechanismInput<double>&, Eigen::Ref<Eigen::VectorXd>) const {}
};
#endif
#elif defined(MECHANISM_SAMPLED_OBSERVER_WITHOUT_PREDICT)
struct BadSampledObserver {  // everything a sampled controller asks of its observer but predict(in, h)
  Mechanism<double> m = paperStand();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6), f;
  const Mechanism<double>& model() const { return m; }
  double samplePeriod() const { return 1e-3; }
  DriveMode driveMode() const { return DriveMode::torque; }
  int measurementSize() const { return 3; }
  const Eigen::VectorXd& estimate() const { return x; }
  const Eigen::VectorXd& restState() const { return x; }
  const Eigen::VectorXd& tipForce() const { return f; }
  void setEstimate(const Eigen::VectorXd& v) { x = v; }
  void setTipForce(const Eigen::VectorXd&) {}
  void clearTipForce() {}
  bool step(const Eigen::Ref<const Eigen::VectorXd>&, const MechanismIntervalInputs&, double) { return true; }
};
#endif

int main() {
#if defined(COMMAND_BY_VALUE)
  return SampledControllerCheck<BadController, TrajectoryRef>::value ? 0 : 1;
#elif defined(RECORDER_WRONG_ARGUMENT)
  return RecorderCheck<BadRecorder>::value ? 0 : 1;
#elif defined(LAW_FOR_DOUBLE_ONLY)
  return ContinuousLawCheck<BadLaw>::value ? 0 : 1;
#elif defined(NEITHER_CONTROLLER_NOR_LAW)
  Neither part;
  return simulate(Parameters<double>{}, defaultMoves(), part).t.empty() ? 0 : 1;
#elif defined(MECHANISM_OBSERVER_WITHOUT_RATE)
  return sizeof(MechanismLoop<6, 3, HeldTipReference, DriveMode::torque, 6, BadMechanismObserver>) > 0 ? 0 : 1;
#elif defined(MECHANISM_OBSERVER_WITHOUT_CAST)
  const MechanismCascade cascade(paperStand());
  return linearizeMechanismLoop<6, 3, DriveMode::torque, 6>(paperStand(), cascade, OwnMechanismObserver{}).A.size() > 0
             ? 0
             : 1;
#elif defined(MECHANISM_SAMPLED_OBSERVER_WITHOUT_PREDICT)
  return sizeof(BasicMechanismController<BadSampledObserver>) > 0 ? 0 : 1;
#elif defined(MECHANISM_LOOP_WITHOUT_OBSERVER_HEADER)
  const auto at_rest = [](double, TipReference& r) { r.x.setZero(); };
  return sizeof(MechanismLoop<6, 3, decltype(at_rest), DriveMode::torque, 6>) > 0 ? 0 : 1;
#elif defined(NOT_A_TRAJECTORY)
  const BadTrajectory bad;
  const TrajectoryRef view = bad;
  return view.duration() > 0 ? 0 : 1;
#else
  return sizeof(CascadeController<DriveMode::torque, Bad>) > 0 ? 0 : 1;
#endif
}
