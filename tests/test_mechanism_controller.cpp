// The sampled observer and controller of any mechanism (include/cablestiff/mechanism/
// observer.hpp, controller.hpp): on the paper's stand against the stand's own
// (control/observer.hpp, controller.hpp), a second implementation of the same design;
// the error poles where they are placed; what a step reports; the errors bad input gets.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cablestiff/control/controller.hpp"
#include "cablestiff/mechanism/cantilever.hpp"
#include "cablestiff/mechanism/continuous_observer.hpp"
#include "cablestiff/mechanism/controller.hpp"
#include "cablestiff/mechanism/presets.hpp"
#include "cablestiff/mechanism/sampled_loop.hpp"
#include "cablestiff/mechanism/tip_paths.hpp"
#include "support/error_message.hpp"

namespace cs = cablestiff;

namespace {

// The call throws std::invalid_argument whose message contains `text`.
#define EXPECT_THAT_MESSAGE(call, text) EXPECT_NE(messageOf(call).find(text), std::string::npos) << messageOf(call)

// The paper's laws have no tension window: the comparisons with the stand's controller
// leave the generic one room.
cs::MechanismControllerSettings unbounded(double Ts = 1e-3) {
  cs::MechanismControllerSettings s;
  s.cascade.bounds = {0, 1000, 30};
  s.sample_period = Ts;
  return s;
}

// The paper's distribution where it applies (N = d + 1), else the improved closed form.
cs::MechanismControllerSettings settingsFor(const cs::Mechanism<double>& m) {
  cs::MechanismControllerSettings s;
  if (m.cableCount() > m.directionCount() + 1) s.cascade.method = cs::TensionMethod::improved;
  return s;
}

// The reference at rest, for both controllers.
struct AtRest {
  cs::Reference evaluate(double /*t*/, cs::Side /*side*/ = cs::Side::right) const { return {0, 0, 0, 0}; }
  void operator()(double /*t*/, cs::TipReference& r) const {
    r.x.setZero(), r.dx.setZero(), r.ddx.setZero(), r.dddx.setZero();
  }
};

// The one-mode design on the paper's stand is the stand's own: the same Jacobian of the
// RK4 step (the generic equations in the cart's frame equal the stand's with the cart at
// rest) through the same decoupled construction.
TEST(MechanismObserver, OnThePapersStandItIsTheStandsDesign) {
  const cs::Parameters<double> p;
  const Eigen::MatrixXd stand =
      cs::placeObserverPoles<cs::LuenbergerObserver<cs::DriveMode::torque>>(p, cs::ObserverPoles{}, 30.0, 1e-3);
  const cs::MechanismController generic(cs::paperStand(p));
  const double diff = (stand - generic.observer().gain()).cwiseAbs().maxCoeff() / stand.cwiseAbs().maxCoeff();
  // With a tip-force estimate: the stand's DisturbanceObserver, by the same Sylvester
  // design in the same scaled states.
  const Eigen::MatrixXd stand_force =
      cs::placeObserverPoles<cs::DisturbanceObserver<cs::DriveMode::torque>>(p, cs::ObserverPoles{}, 30.0, 1e-3);
  const cs::MechanismController generic_force(cs::paperStand(p), {}, cs::observerPolesFor(cs::paperStand(p), {}, true));
  ASSERT_EQ(generic_force.observer().gain().rows(), stand_force.rows());
  const double diff_force = (stand_force - generic_force.observer().gain()).cwiseAbs().maxCoeff() /
                            stand_force.cwiseAbs().maxCoeff();
  std::printf("observer gain on the paper's stand against the stand's: %.2e relative; with the tip force %.2e\n",
              diff, diff_force);
  EXPECT_LT(diff, 1e-13);  // rounding: 2.4e-15 measured
  EXPECT_LT(diff_force, 1e-12);
}

// The error dynamics (observerErrorDynamics) have the eigenvalues placed: sampled, those
// of (I - L C) Phi at exp(s Ts) of each pair (and of each tip-force pole); continuous
// (Ts = 0, ContinuousMechanismObserver), those of A - L C at s itself. For the decoupled (one mode)
// and the Sylvester (more modes, or the force) designs, one and two directions, in torque
// mode (every state estimated) and in position mode (the structure's alone).
TEST(MechanismObserver, ErrorPolesAreWhereTheyArePlaced) {
  cs::Mechanism<double> quill_modal = cs::quill4();
  quill_modal.name = "four-cable quill on the 2-mode cantilever";
  for (cs::TipDirection<double>& d : quill_modal.directions) d.modes = cs::cantileverModes(cs::CantileverData{}, 2);
  for (const double Ts : {1e-3, 0.0})
  for (const cs::DriveMode mode : {cs::DriveMode::torque, cs::DriveMode::position})
  for (const cs::Mechanism<double>& m :
       {cs::paperStand(), cs::paperStandModal(2), cs::paperStandModal(3), cs::quill4(), quill_modal})
    for (bool force : {false, true}) {
      const bool torque = mode == cs::DriveMode::torque, sampled = Ts > 0;
      // The stand's own designs: OnThePapersStandItIsTheStandsDesign and (continuous)
      // MechanismLoop.WithAContinuousObserverOnThePapersStandItIsThePapersLoop.
      if (torque && !force && m.modeCount() == 1 && m.cableCount() == 2) continue;
      const cs::MechanismObserverPoles poles = cs::observerPolesFor(m, {}, force);
      cs::MechanismControllerSettings s = settingsFor(m);
      s.drive_mode = mode;
      Eigen::VectorXd T;
      cs::MechanismCascade(m, s.cascade).restFilter(&T);
      const Eigen::MatrixXd L = sampled ? cs::MechanismController(m, s, poles).observer().gain()
                                        : cs::continuousObserverFor(cs::MechanismCascade(m, s.cascade), poles, mode).gain();
      const Eigen::VectorXcd z = cs::observerErrorDynamics(m, T, Ts, L, mode).eigenvalues();
      const int n = static_cast<int>(z.size());
      const auto image = [&](std::complex<double> p) { return sampled ? std::exp(p * Ts) : p; };
      std::vector<std::complex<double>> targets;
      std::vector<double> w;
      if (torque) w.assign(poles.drives.data(), poles.drives.data() + poles.drives.size());
      for (Eigen::Index j = 0; j < poles.directions.size(); ++j) {
        w.push_back(poles.directions[j]);
        for (Eigen::Index k = 0; k < poles.modes.size(); ++k) w.push_back(poles.modes[k]);
        if (force) targets.push_back(image(-poles.tip_force));
      }
      for (double wi : w)  // each pair's conjugates
        for (int sign : {1, -1}) {
          std::complex<double> p = cs::secondOrderPole(wi, poles.zeta);
          targets.push_back(image(sign < 0 ? std::conj(p) : p));
        }
      ASSERT_EQ(static_cast<int>(targets.size()), n) << m.name;
      std::vector<bool> used(static_cast<std::size_t>(n), false);
      double worst = 0;
      for (const std::complex<double>& target : targets) {  // each matched to one eigenvalue
        int best = -1;
        for (int k = 0; k < n; ++k)
          if (!used[static_cast<std::size_t>(k)] && (best < 0 || std::abs(z[k] - target) < std::abs(z[best] - target)))
            best = k;
        used[static_cast<std::size_t>(best)] = true;
        // Sampled: the distance of z; continuous: relative to |s|.
        worst = std::max(worst, std::abs(z[best] - target) / (sampled ? 1.0 : std::abs(target)));
      }
      std::printf("%s, %s mode%s, %s: observer error poles within %.2e of their %s\n", m.name.c_str(),
                  torque ? "torque" : "position", force ? ", tip force estimated" : "",
                  sampled ? "sampled" : "continuous", worst, sampled ? "images" : "places (relative)");
      // Sampled: up to 2.1e-10 measured; with the force 1.8e-9 (3 modes) and 3.7e-9 (the
      // quill, whose two directions place the same poles: a double eigenvalue moves by about
      // the square root of the rounding it sees). Continuous, relative to |s|: up to 5.3e-10;
      // with the force 9.4e-9 (3 modes: seven poles in one companion block).
      EXPECT_LT(worst, force ? (sampled ? 1e-8 : 3e-8) : (sampled ? 1e-9 : 2e-9)) << m.name;
    }
}

// Each controller in its own sampled loop on the same plant (the generic equations,
// mechanismFlow): the generic controller on paperStand() against the stand's
// CascadeController, torque or position mode. Both observers take their RK4 step in the
// world frame, so the two are the same arithmetic but for its order. Both plants take the
// same 8 RK4 steps per sample: what is compared is the controllers, and the test stays
// short under the sanitizers.
struct LoopCase {
  bool delay = false, half_sample = false, ideal = false;
  double tip_force = 0;  ///< on the plant [N]; the generic observer estimates it where it is not 0
  cs::ServoReading reading = cs::ServoReading::command;  ///< position mode
};
struct LoopDifference {
  double command = 0;  ///< torque mode: currents [A]; position mode: servo angles [rad]
  double rates = 0;    ///< position mode: servo rates [rad/s]
  double tcp = 0;      ///< [m]
  double largest_command = 0, largest_rate = 0;  ///< of the stand's commands
};
template <cs::DriveMode Mode, class StandObserver = cs::LuenbergerObserver<Mode>, class Traj, class TipRef>
LoopDifference againstTheStandsController(const Traj& traj, const TipRef& tip, double offset, double Ts,
                                          const LoopCase& lc = {}) {
  constexpr bool torque = Mode == cs::DriveMode::torque;
  const cs::Mechanism<double> plant = cs::paperStand();
  cs::MechanismControllerSettings generic_settings = unbounded(Ts);
  generic_settings.drive_mode = Mode;
  generic_settings.servo_reading = lc.reading;
  generic_settings.computation_delay = lc.delay;
  generic_settings.half_sample_compensation = lc.half_sample;
  cs::MechanismController generic(plant, generic_settings, cs::observerPolesFor(plant, {}, lc.tip_force != 0));
  cs::CascadeSettings settings;
  settings.sample_period = Ts;
  settings.servo_reading = lc.reading;
  settings.computation_delay = lc.delay;
  settings.half_sample_compensation = lc.half_sample;
  using Stand = cs::CascadeController<Mode, StandObserver>;
  Stand stand(cs::Parameters<double>{}, settings);
  const auto tip_force = [&](double /*t*/, Eigen::VectorXd& f) { f[0] = lc.tip_force; };
  generic.initialise(0.0, tip);
  stand.initialise(0.0, traj);
  cs::MechanismData<double> data(plant);
  Eigen::VectorXd x = generic.observer().restState();
  x[2] += offset;
  Eigen::VectorXd xs = x;
  cs::MechanismCommand held = generic.command();  // the stand's command in the generic form
  LoopDifference d;
  const int samples = static_cast<int>(std::lround(1.7 / Ts));
  for (int k = 1; k <= samples; ++k) {
    const double t = k * Ts;
    const cs::DriveCommand& sc = stand.command();
    held.currents << sc.currents.i1, sc.currents.i2;
    held.servo_angles << sc.servo.phi1, sc.servo.phi2;
    held.servo_rates << sc.servo.dphi1, sc.servo.dphi2;
    x = cs::mechanismFlow(plant, data, generic.command(), tip, t - Ts, x, Ts, 8, tip_force);
    xs = cs::mechanismFlow(plant, data, held, tip, t - Ts, xs, Ts, 8, tip_force);
    const cs::Reference cart = traj.evaluate(t);
    typename Stand::ObserverType::ModelState world;  // the stand's x_n is absolute
    if constexpr (torque)
      world = xs;
    else
      world << xs[2], xs[5];
    world[torque ? 2 : 0] += cart.x;
    world[torque ? 5 : 1] += cart.dx;
    const typename Stand::Measurement q = world.template head<Stand::NQ>();
    const cs::MechanismCommand& g =
        lc.ideal ? generic.stepIdeal(t, x, tip) : generic.step(t, Eigen::VectorXd(x.segment(3 - Stand::NQ, Stand::NQ)), tip);
    const cs::DriveCommand& c = lc.ideal ? stand.stepIdeal(t, world, traj) : stand.step(t, q, traj);
    EXPECT_TRUE(g.status.regular() && !g.infeasible && c.status.regular()) << t;
    const Eigen::Vector2d command = torque ? Eigen::Vector2d(c.currents.i1, c.currents.i2)
                                           : Eigen::Vector2d(c.servo.phi1, c.servo.phi2);
    const Eigen::Vector2d rates(c.servo.dphi1, c.servo.dphi2);
    d.command = std::max(d.command, ((torque ? g.currents : g.servo_angles) - command).cwiseAbs().maxCoeff());
    d.rates = std::max(d.rates, (g.servo_rates - rates).cwiseAbs().maxCoeff());
    d.tcp = std::max(d.tcp, std::abs(x[2] - xs[2]));
    d.largest_command = std::max(d.largest_command, command.cwiseAbs().maxCoeff());
    d.largest_rate = std::max(d.largest_rate, rates.cwiseAbs().maxCoeff());
  }
  return d;
}

// From an offset at rest and along the paper's moves (C1: the acceleration jumps) and
// the C3 moves, at Ts and Ts/2, with the computation delay, with half-sample
// compensation, with ideal measurement (stepIdeal: the true state), and with the
// tip-force estimate (the stand's DisturbanceObserver) under a constant 0.5 N on the tip
// (the stand's cables run steeply: 0.5 N along x takes some 12 N off cable 1).
TEST(MechanismController, OnThePapersStandItIsTheStandsController) {
  constexpr cs::DriveMode T = cs::DriveMode::torque;
  const LoopDifference rest = againstTheStandsController<T>(AtRest{}, AtRest{}, 1e-4, 1e-3);
  const cs::MoveSequence c3 = cs::defaultMoves(cs::MoveProfile::c3), c1 = cs::defaultMoves(cs::MoveProfile::c1);
  const cs::MovesAlong tip3{c3, Eigen::VectorXd::Ones(1)}, tip1{c1, Eigen::VectorXd::Ones(1)};
  const LoopDifference smooth = againstTheStandsController<T>(c3, tip3, 0.0, 1e-3);
  const LoopDifference half_period = againstTheStandsController<T>(c3, tip3, 0.0, 0.5e-3);
  const LoopDifference jumps = againstTheStandsController<T>(c1, tip1, 0.0, 1e-3);
  const LoopDifference delay = againstTheStandsController<T>(c1, tip1, 0.0, 1e-3, {true, false});
  const LoopDifference half_sample = againstTheStandsController<T>(c1, tip1, 0.0, 1e-3, {false, true});
  const LoopDifference half_sample3 = againstTheStandsController<T>(c3, tip3, 0.0, 1e-3, {false, true});
  const LoopDifference ideal = againstTheStandsController<T>(c1, tip1, 0.0, 1e-3, {false, false, true});
  const LoopDifference force = againstTheStandsController<T, cs::DisturbanceObserver<T>>(
      c1, tip1, 0.0, 1e-3, {false, false, false, 0.5});
  const std::pair<const char*, const LoopDifference*> cases[] = {
      {"0.1 mm off at rest", &rest},       {"C3 moves", &smooth},
      {"C3 moves at Ts/2", &half_period},  {"the paper's C1 moves", &jumps},
      {"C1, computation delay", &delay},   {"C1, half-sample compensation", &half_sample},
      {"C3, half-sample compensation", &half_sample3}, {"C1, ideal measurement", &ideal},
      {"C1 under 0.5 N, the tip force estimated", &force}};
  for (const auto& [name, d] : cases) {
    std::printf("generic against the stand's controller, %s: %.2e A, %.2e m (currents up to %.2f A)\n", name,
                d->command, d->tcp, d->largest_command);
    // Rounding: 5.0-5.8e-12 A of currents up to 3.3 A, 1.2-5.0e-16 m of the TCP.
    EXPECT_LT(d->command, 3e-11) << name;
    EXPECT_LT(d->tcp, 1e-14) << name;
  }
}

// Position mode in the same way, against CascadeController<position>: the servos read at
// the command (the fixed-point trapezoidal step) and at the ramps' end, from an offset at
// rest, along the C1 and C3 moves, at Ts/2, with the chord-slope compensation, with ideal
// measurement and with the tip-force estimate under 0.5 N.
TEST(MechanismController, InPositionModeOnThePapersStandItIsTheStandsController) {
  constexpr cs::DriveMode P = cs::DriveMode::position;
  const cs::MoveSequence c3 = cs::defaultMoves(cs::MoveProfile::c3), c1 = cs::defaultMoves(cs::MoveProfile::c1);
  const cs::MovesAlong tip3{c3, Eigen::VectorXd::Ones(1)}, tip1{c1, Eigen::VectorXd::Ones(1)};
  LoopCase ramp_end, chord, chord_ramp_end, ideal, force;
  ramp_end.reading = chord_ramp_end.reading = cs::ServoReading::rampEnd;
  chord.half_sample = chord_ramp_end.half_sample = true;
  ideal.ideal = true;
  force.tip_force = 0.5;
  const LoopDifference cases[] = {
      againstTheStandsController<P>(AtRest{}, AtRest{}, 1e-4, 1e-3),
      againstTheStandsController<P>(c3, tip3, 0.0, 1e-3),
      againstTheStandsController<P>(c3, tip3, 0.0, 0.5e-3),
      againstTheStandsController<P>(c1, tip1, 0.0, 1e-3),
      againstTheStandsController<P>(c1, tip1, 0.0, 1e-3, ramp_end),
      againstTheStandsController<P>(c1, tip1, 0.0, 1e-3, chord),
      againstTheStandsController<P>(c3, tip3, 0.0, 1e-3, chord_ramp_end),
      againstTheStandsController<P>(c1, tip1, 0.0, 1e-3, ideal),
      againstTheStandsController<P, cs::DisturbanceObserver<P>>(c1, tip1, 0.0, 1e-3, force)};
  const char* const names[] = {"0.1 mm off at rest",
                               "C3 moves",
                               "C3 moves at Ts/2",
                               "the paper's C1 moves",
                               "C1, the servos read at the ramps' end",
                               "C1, chord-slope compensation",
                               "C3, chord slope, read at the ramps' end",
                               "C1, ideal measurement",
                               "C1 under 0.5 N, the tip force estimated"};
  for (int k = 0; k < 9; ++k) {
    const LoopDifference& d = cases[k];
    std::printf("generic against the stand's servo controller, %s: %.2e rad, %.2e rad/s, %.2e m "
                "(angles up to %.3f rad, rates up to %.3f rad/s)\n",
                names[k], d.command, d.rates, d.tcp, d.largest_command, d.largest_rate);
    // Rounding and the servo iteration's stop at 1e-14 rad: 2.8-4.7e-14 rad of angles up
    // to 0.22 rad, 2.9-4.4e-12 rad/s of rates up to 2.9 rad/s, 2.7-4.6e-16 m of the TCP.
    EXPECT_LT(d.command, 2e-13) << names[k];
    EXPECT_LT(d.rates, 2e-11) << names[k];
    EXPECT_LT(d.tcp, 2e-15) << names[k];
  }
}

// The generic sampled loop (runSampledMechanismLoop: RK4 plant, 128 steps per sample)
// on paperStand() along the paper's default moves gives the paper pipeline's tracking
// figures (simulate: the stand's plant under SUNDIALS, its own controller), as the
// frozen summary (tests/data/summary_paper_stand.json) and Tracking.* hold them. The
// stand's runs are 4.7e-12 m (torque) and 1.9e-11 m (position) from their rtol 1e-12
// runs (test_scenarios.cpp); the bounds are those tests'.
TEST(MechanismController, TheGenericSampledLoopGivesThePapersTrackingFigures) {
  const cs::MoveSequence moves = cs::defaultMoves();
  const cs::MovesAlong tip{moves, Eigen::VectorXd::Ones(1)};
  const auto peak = [&](cs::DriveMode mode, cs::ServoReading reading) {
    cs::MechanismControllerSettings s = unbounded();
    s.drive_mode = mode;
    s.servo_reading = reading;
    const cs::Mechanism<double> stand = cs::paperStand();
    return cs::mechanismRunFigures(cs::runSampledMechanismLoop(stand, cs::MechanismController(stand, s), tip,
                                                               moves.duration()),
                                   stand)
        .peak_error;
  };
  const double torque = peak(cs::DriveMode::torque, cs::ServoReading::command);
  const double position = peak(cs::DriveMode::position, cs::ServoReading::command);
  const double ramp_end = peak(cs::DriveMode::position, cs::ServoReading::rampEnd);
  std::printf("generic sampled loop, peak TCP error: torque %.9e m, position %.9e m, at the ramps' end %.9e m\n",
              torque, position, ramp_end);
  EXPECT_NEAR(torque, 4.155094327e-05, 2e-11);
  EXPECT_NEAR(position, 3.312109341e-05, 8e-11);
  EXPECT_NEAR(ramp_end, 3.131648597e-06, 1e-11);  // 2.7e-12 measured
}

// A user's own observer in the generic controller (isSampledMechanismObserver): the
// stand's LuenbergerObserver (control/observer.hpp: its own equations, RK4 and design)
// behind MechanismObserver's members, in the stand's world frame inside, x_n = w + x.
class StandsObserverInAMechanism {
 public:
  explicit StandsObserverInAMechanism(double Ts)
      : model_(cs::paperStand()),
        stand_(cs::Parameters<double>{}, cs::ObserverPoles{}, cs::CascadeSettings{}.F2d, Ts),
        rest_(stand_.restState()),
        x_(rest_) {}
  const cs::Mechanism<double>& model() const { return model_; }
  double samplePeriod() const { return stand_.samplePeriod(); }
  cs::DriveMode driveMode() const { return cs::DriveMode::torque; }
  int measurementSize() const { return measured; }
  const Eigen::VectorXd& estimate() const { return x_; }
  const Eigen::VectorXd& restState() const { return rest_; }
  const Eigen::VectorXd& tipForce() const { return no_force_; }
  void setEstimate(const Eigen::VectorXd& x) { x_ = x; }
  void setTipForce(const Eigen::VectorXd&) {}
  void clearTipForce() {}
  bool step(const Eigen::Ref<const Eigen::VectorXd>& y, const cs::MechanismIntervalInputs& in, double h) {
    toWorld(in);
    stand_.step(Eigen::Vector3d(y[0], y[1], y[2] + in.cart[2].x[0]), inputs_, h);
    return fromWorld(in);
  }
  bool predict(const cs::MechanismIntervalInputs& in, double h) {
    toWorld(in);
    stand_.predict(inputs_, h);
    return fromWorld(in);
  }
  int steps = 0;     // step() and predict() calls
  int measured = 3;  // what measurementSize() says

 private:
  void toWorld(const cs::MechanismIntervalInputs& in) {
    ++steps;
    for (int s = 0; s < 3; ++s) {
      inputs_.cart[s] = {in.cart[s].x[0], in.cart[s].dx[0], 0.0};
      inputs_.drive[s] = {in.currents[0], in.currents[1]};
    }
    cs::PlantState<double> world = x_;
    world[2] += in.cart[0].x[0];
    world[5] += in.cart[0].dx[0];
    stand_.setEstimate(world);
  }
  bool fromWorld(const cs::MechanismIntervalInputs& in) {
    x_ = stand_.estimate();
    x_[2] -= in.cart[2].x[0];
    x_[5] -= in.cart[2].dx[0];
    return x_.allFinite();
  }

  cs::Mechanism<double> model_;
  cs::LuenbergerObserver<cs::DriveMode::torque> stand_;
  cs::IntervalInputs<cs::DriveMode::torque> inputs_;
  Eigen::VectorXd rest_, x_, no_force_;
};
}  // namespace
// An explicit instantiation for one's own observer compiles: the constructors that build
// the library's observer are left out of it.
template class cablestiff::BasicMechanismController<StandsObserverInAMechanism>;
namespace {
static_assert(cs::isSampledMechanismObserver<StandsObserverInAMechanism>);
static_assert(cs::isSampledMechanismObserver<cs::MechanismObserver>);
static_assert(!cs::isSampledMechanismObserver<cs::ContinuousMechanismObserver>);

// The generic controller with that observer is the generic controller with its own: the
// same design (the gains agree to 6.6e-16, OnThePapersStandItIsTheStandsDesign) by a
// second implementation. Along the paper's C1 moves (the acceleration jumps), run by
// runSampledMechanismLoop, every recorded column agrees to rounding.
TEST(MechanismController, TakesAnObserverOfOnesOwn) {
  const cs::Mechanism<double> stand = cs::paperStand();
  const cs::MechanismControllerSettings s = unbounded();
  const cs::MovesAlong tip{cs::defaultMoves(cs::MoveProfile::c1), Eigen::VectorXd::Ones(1)};
  using Own = cs::BasicMechanismController<StandsObserverInAMechanism>;
  const Own own(stand, s, StandsObserverInAMechanism(1e-3));
  const cs::Series a = cs::runSampledMechanismLoop(stand, own, tip, 1.7, 8);
  const cs::Series b = cs::runSampledMechanismLoop(stand, cs::MechanismController(stand, s), tip, 1.7, 8);
  ASSERT_EQ(a.names(), b.names());
  ASSERT_EQ(a.rows(), 1701u);
  double worst = 0;
  for (std::size_t j = 0; j < a.cols(); ++j) {
    double diff = 0, scale = 0;
    for (std::size_t k = 0; k < a.rows(); ++k) {
      diff = std::max(diff, std::abs(a.column(j)[k] - b.column(j)[k]));
      scale = std::max(scale, std::abs(b.column(j)[k]));
    }
    std::printf("own observer against the library's, %s: %.2e of %.2e\n", a.names()[j].c_str(), diff, scale);
    worst = std::max(worst, diff / std::max(scale, 1e-300));
  }
  EXPECT_LT(worst, 2e-11);  // rounding: 4.6e-12 of the TCP error, 3.1e-12 of the currents

  // Each sample steps the observer once, a late one in pieces of at most Ts.
  Own ctl = own;
  ctl.initialise(0.0, tip);
  const Eigen::VectorXd y = ctl.observer().restState().head(3);
  EXPECT_TRUE(ctl.step(1e-3, y, tip).status.regular());
  EXPECT_EQ(ctl.observer().steps, 1);
  EXPECT_TRUE(ctl.step(3.5e-3, y, tip).status.interval_off);
  EXPECT_EQ(ctl.observer().steps, 4);

  // One that does not fit the controller is refused, naming what differs.
  EXPECT_THAT_MESSAGE([&] { Own(stand, unbounded(0.5e-3), StandsObserverInAMechanism(1e-3)); },
                      "the observer was designed for a sample period of 0.001 s, the controller samples at 0.0005 s");
  cs::MechanismControllerSettings position = s;
  position.drive_mode = cs::DriveMode::position;
  EXPECT_THAT_MESSAGE([&] { Own(stand, position, StandsObserverInAMechanism(1e-3)); },
                      "the observer is designed for torque mode, the controller runs in position mode");
  EXPECT_THAT_MESSAGE([&] { Own(cs::paperStandModal(2), s, StandsObserverInAMechanism(1e-3)); },
                      "has 2 cables, 1 directions and 1 modes, the controller's");
  StandsObserverInAMechanism short_measurement(1e-3);
  short_measurement.measured = 2;
  EXPECT_THAT_MESSAGE([&] { Own(stand, s, short_measurement); },
                      "measures 2 entries and estimates 6 states (rest state 6) and 0 tip forces; the controller of "
                      "'paper stand' in torque mode measures 3, estimates 6 states and 1 tip forces or none");
}

// What a step reports: a measurement that is not a number is not used (the observer
// predicts), a time that does not advance computes nothing, a late sample is flagged and
// integrated over its interval.
TEST(MechanismController, StepReportsWhatItCouldNotUse) {
  cs::MechanismController ctl(cs::quill4(), settingsFor(cs::quill4()));
  const AtRest rest;
  ctl.initialise(0.0, rest);
  const Eigen::VectorXd y0 = Eigen::VectorXd(ctl.observer().restState()).head(6);
  EXPECT_TRUE(ctl.step(1e-3, y0, rest).status.regular());

  Eigen::VectorXd bad = y0;
  bad[4] = std::numeric_limits<double>::quiet_NaN();
  const cs::MechanismCommand& rejected = ctl.step(2e-3, bad, rest);
  EXPECT_TRUE(rejected.status.measurement_rejected);
  EXPECT_TRUE(ctl.observer().estimate().allFinite());

  const Eigen::VectorXd before = ctl.command().currents;
  const cs::MechanismCommand& repeated = ctl.step(2e-3, y0, rest);
  EXPECT_TRUE(repeated.status.sample_repeated);
  EXPECT_EQ(repeated.currents, before);
  EXPECT_DOUBLE_EQ(ctl.lastSampleTime(), 2e-3);

  const cs::MechanismCommand& late = ctl.step(4.5e-3, y0, rest);
  EXPECT_TRUE(late.status.interval_off);
  EXPECT_FALSE(late.status.measurement_rejected);
  EXPECT_DOUBLE_EQ(ctl.lastSampleTime(), 4.5e-3);

  Eigen::VectorXd far = y0;
  far[4] = 0.7;  // the tip 0.7 m along x: beyond drive 2
  EXPECT_TRUE(ctl.step(5.5e-3, far, rest).status.measurement_rejected);
  EXPECT_TRUE(ctl.step(6.5e-3, Eigen::VectorXd(y0.head(5)), rest).status.measurement_rejected);

  // The true state instead: used where it can be the estimate, rejected otherwise.
  const Eigen::VectorXd x0 = ctl.observer().restState();
  EXPECT_TRUE(ctl.stepIdeal(7.5e-3, x0, rest).status.regular());
  EXPECT_EQ(ctl.observer().estimate(), x0);
  Eigen::VectorXd nan_state = x0;
  nan_state[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(ctl.stepIdeal(8.5e-3, nan_state, rest).status.measurement_rejected);
  EXPECT_TRUE(ctl.stepIdeal(9.5e-3, Eigen::VectorXd(x0.head(6)), rest).status.measurement_rejected);
  EXPECT_TRUE(ctl.observer().estimate().allFinite());

  // Position mode measures the deflections alone: a NaN or a measurement of the torque
  // mode's length is not used.
  cs::MechanismControllerSettings servo = settingsFor(cs::quill4());
  servo.drive_mode = cs::DriveMode::position;
  cs::MechanismController positioned(cs::quill4(), servo);
  positioned.initialise(0.0, rest);
  EXPECT_TRUE(positioned.step(1e-3, Eigen::Vector2d(0, 0), rest).status.regular());
  EXPECT_TRUE(positioned.step(2e-3, Eigen::Vector2d(std::nan(""), 0), rest).status.measurement_rejected);
  EXPECT_TRUE(positioned.step(3e-3, y0, rest).status.measurement_rejected);
  EXPECT_TRUE(positioned.observer().estimate().allFinite());

  // A reference that jumps out of the cables' reach (its right limit at 10.5 ms 5 m along
  // x): the step is undone, nothing thrown.
  const auto jump = [](double t, cs::Side side, cs::TipReference& r) {
    r.x.setZero(), r.dx.setZero(), r.ddx.setZero(), r.dddx.setZero();
    if (t > 10.5e-3 || (t == 10.5e-3 && side == cs::Side::right)) r.x[0] = 5.0;
  };
  const Eigen::VectorXd filters = ctl.filters();
  const cs::MechanismCommand& out_of_reach = ctl.step(10.5e-3, y0, jump);
  EXPECT_TRUE(out_of_reach.status.estimate_invalid);
  EXPECT_EQ(ctl.filters(), filters);
  EXPECT_DOUBLE_EQ(ctl.lastSampleTime(), 9.5e-3);

  // A reference along one direction on the quill's two: undone, nothing read past its end.
  const cs::MovesAlong one_direction{cs::defaultMoves(), Eigen::VectorXd::Ones(1)};
  EXPECT_TRUE(ctl.step(10.5e-3, y0, one_direction).status.estimate_invalid);
  EXPECT_EQ(ctl.filters(), filters);
  EXPECT_DOUBLE_EQ(ctl.lastSampleTime(), 9.5e-3);
  EXPECT_TRUE(ctl.step(10.5e-3, y0, rest).status.regular());  // the right one again
}

// A tip force the window cannot give: the step says so and holds the filters and the
// currents.
TEST(MechanismController, InfeasibleTensionsHoldTheCommand) {
  cs::MechanismControllerSettings s;
  s.cascade.bounds = {29.95, 30.05, 30};
  cs::MechanismController ctl(cs::paperStand(), s);
  const AtRest rest;
  ctl.initialise(0.0, rest);
  const Eigen::VectorXd filters = ctl.filters(), currents = ctl.command().currents;
  const Eigen::VectorXd y = (Eigen::VectorXd(3) << ctl.observer().restState().head(2), 1e-3).finished();
  const cs::MechanismCommand& cmd = ctl.step(1e-3, y, rest);
  EXPECT_TRUE(cmd.infeasible);
  EXPECT_EQ(ctl.filters(), filters);
  EXPECT_EQ(cmd.currents, currents);

  // Position mode: the servos stop where their ramps have taken them at the sample
  // (bumpless), the filters held; a second such sample leaves them there.
  cs::MechanismControllerSettings servo = s;
  servo.drive_mode = cs::DriveMode::position;
  cs::MechanismController positioned(cs::paperStand(), servo);
  const auto moving = [](double t, cs::TipReference& r) {  // 1 mm/s along x
    r.x.setConstant(1e-3 * t), r.dx.setConstant(1e-3), r.ddx.setZero(), r.dddx.setZero();
  };
  positioned.initialise(0.0, moving);
  const cs::MechanismCommand before = positioned.command();
  const Eigen::VectorXd servo_filters = positioned.filters();
  ASSERT_GT(before.servo_rates.cwiseAbs().maxCoeff(), 0.0);
  const cs::MechanismCommand& held = positioned.step(1e-3, Eigen::VectorXd::Constant(1, 1e-3), moving);
  EXPECT_TRUE(held.infeasible);
  EXPECT_EQ(positioned.filters(), servo_filters);
  EXPECT_EQ(held.servo_rates, Eigen::VectorXd::Zero(2));
  const Eigen::VectorXd stopped = before.servo_angles + 1e-3 * before.servo_rates;
  EXPECT_EQ(held.servo_angles, stopped);
  const cs::MechanismCommand& again = positioned.step(2e-3, Eigen::VectorXd::Constant(1, 1e-3), moving);
  EXPECT_TRUE(again.infeasible);
  EXPECT_EQ(again.servo_angles, stopped);

  // In a run, the first such sample ends it with the time, the wrench and the bounds.
  const cs::MovesAlong moves{cs::defaultMoves(cs::MoveProfile::c3), Eigen::VectorXd::Ones(1)};
  try {
    cs::runSampledMechanismLoop(cs::paperStand(), cs::MechanismController(cs::paperStand(), s), moves, 1.7);
    ADD_FAILURE() << "no error for a window of 0.1 N";
  } catch (const cs::InfeasibleTensionsAt& e) {
    std::printf("%s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("no cable tensions within [29.95, 30.05] N give the tip force ("),
              std::string::npos);
    EXPECT_GT(e.time(), 0.0);
    EXPECT_EQ(e.bounds().max, 30.05);
    EXPECT_EQ(e.wrench().size(), 1);
  }
}

TEST(MechanismController, BadInputNamesTheValue) {
  cs::MechanismController quill(cs::quill4(), settingsFor(cs::quill4()));
  EXPECT_THAT_MESSAGE([&] { quill.initialise(0.0, cs::MovesAlong{cs::defaultMoves(), Eigen::VectorXd::Ones(1)}); },
                      "mechanism 'four-cable quill' moves in 2 directions, the reference at the start gives 1 (x_d), "
                      "1, 1 and 1 entries");
  const cs::Mechanism<double> stand = cs::paperStand();
  cs::MechanismObserverPoles poles = cs::observerPolesFor(stand);
  Eigen::VectorXd T;
  cs::MechanismCascade(stand).restFilter(&T);
  cs::MechanismObserverPoles three = poles;
  three.drives = Eigen::Vector3d(378, 454, 400);
  EXPECT_THAT_MESSAGE([&] { cs::MechanismObserver(stand, T, 1e-3, three); }, "3 observer poles for the drives, it has 2");
  cs::MechanismObserverPoles zero = poles;
  zero.directions[0] = 0;
  EXPECT_THAT_MESSAGE([&] { cs::MechanismObserver(stand, T, 1e-3, zero); }, "direction 'x' must be positive and finite, got 0 rad/s");
  cs::MechanismObserverPoles modal = cs::observerPolesFor(cs::paperStandModal(2));
  modal.modes[0] = -1;
  EXPECT_THAT_MESSAGE([&] { cs::MechanismObserver(cs::paperStandModal(2), T, 1e-3, modal); }, "mode 2 must be positive and finite, got -1 rad/s");
  cs::MechanismObserverPoles damped = poles;
  damped.zeta = 1;
  EXPECT_THAT_MESSAGE([&] { cs::MechanismObserver(stand, T, 1e-3, damped); }, "zeta must be in [0, 1), got 1");
  EXPECT_THAT_MESSAGE([&] { cs::MechanismObserver(stand, T, 0.0, poles); }, "sample period must be positive and finite, got 0 s");
  EXPECT_THAT_MESSAGE([&] { cs::MechanismObserver(stand, T, 1e-3, Eigen::MatrixXd::Zero(6, 2)); }, "the observer gain is 6 x 2, its torque-mode states and measurement need 6 x 3");
  Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(6, 3);
  nan(4, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT_MESSAGE([&] { cs::MechanismObserver(stand, T, 1e-3, nan); }, "observer gain entry 10 is not finite");
  EXPECT_THAT_MESSAGE([&] { cs::MechanismObserver(stand, Eigen::Vector2d(30, 50), 1e-3, poles); }, "the rest tensions leave a net force");

  const cs::MechanismObserver other(cs::paperStandModal(2), T, 1e-3, cs::observerPolesFor(cs::paperStandModal(2)));
  EXPECT_THAT_MESSAGE([&] { cs::MechanismController(stand, {}, other); }, "has 2 cables, 1 directions and 2 modes, the controller's 'paper stand' 2, 1 and 1");
  const cs::MechanismObserver slow(stand, T, 2e-3, poles);
  EXPECT_THAT_MESSAGE([&] { cs::MechanismController(stand, {}, slow); }, "designed for a sample period of 0.002 s, the controller samples at 0.001 s");
  cs::MechanismControllerSettings s;
  s.sample_period = -1e-3;
  EXPECT_THAT_MESSAGE([&] { cs::MechanismController(stand, s); }, "sample period must be positive and finite, got -0.001 s");
  s = {};
  s.interval_tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT_MESSAGE([&] { cs::MechanismController(stand, s); }, "interval tolerance must be >= 0");
  s = {};
  s.computation_delay = s.half_sample_compensation = true;
  EXPECT_THAT_MESSAGE([&] { cs::MechanismController(stand, s); }, "computation delay and half-sample compensation exclude each other");
  // An estimate or a force of the wrong length.
  cs::MechanismObserver o(stand, T, 1e-3, poles);
  EXPECT_THAT_MESSAGE([&] { o.setEstimate(Eigen::VectorXd::Zero(5)); }, "an estimate has 6 states, got 5");
  EXPECT_THAT_MESSAGE([&] { o.setTipForce(Eigen::VectorXd::Zero(1)); }, "tip-force estimate has 0 entries, got 1");
  EXPECT_FALSE(o.step(Eigen::Vector2d(0, 0), cs::MechanismIntervalInputs(2, 1), 1e-3));
  EXPECT_EQ(o.estimate(), o.restState());
  // Inputs not sized for the model, or for another drive mode: no step.
  cs::MechanismIntervalInputs short_cart(2, 1);
  short_cart.cart[1].x.resize(0);
  EXPECT_FALSE(o.step(Eigen::Vector3d(0, 0, 0), short_cart, 1e-3));
  cs::MechanismIntervalInputs servo_inputs(2, 1);
  servo_inputs.drive_mode = cs::DriveMode::position;
  EXPECT_FALSE(o.predict(servo_inputs, 1e-3));
  EXPECT_EQ(o.estimate(), o.restState());

  // Position mode: its gain's size, the observer's mode, no computation delay, a command
  // of the wrong size in a flow.
  EXPECT_THAT_MESSAGE([&] { cs::MechanismObserver(stand, T, 1e-3, Eigen::MatrixXd::Zero(2, 3), cs::DriveMode::position); },
                      "the observer gain is 2 x 3, its position-mode states and measurement need 2 x 1");
  cs::MechanismControllerSettings servo;
  servo.drive_mode = cs::DriveMode::position;
  EXPECT_THAT_MESSAGE([&] { cs::MechanismController(stand, servo, o); },
                      "the observer is designed for torque mode, the controller runs in position mode");
  servo.computation_delay = true;
  EXPECT_THAT_MESSAGE([&] { cs::MechanismController(stand, servo); }, "computation delay is modelled in torque mode");
  cs::MechanismCommand wrong = cs::MechanismController(stand).command();
  wrong.drive_mode = cs::DriveMode::position;
  wrong.servo_angles.resize(1);
  cs::MechanismData<double> data(stand);
  EXPECT_THAT_MESSAGE([&] { cs::mechanismFlow(stand, data, wrong, AtRest{}, 0.0, o.restState(), 1e-3, 4); },
                      "a command for 2 drives has 2 currents, 1 servo angles and 2 servo rates");
}

}  // namespace
