// Closed-loop scenarios (docs/control.md; paper sections 4.1.2, 4.2.2): tracking
// figures, convergence of the sampled loop, what the cables buy, robustness, and the
// sampled cascade on the modal beam (spillover, docs/mechanisms.md).
#include <cablestiff/analysis/loop_linearization.hpp>
#include <cablestiff/analysis/sampled_loop.hpp>
#include <cablestiff/analysis/spillover.hpp>
#include <cablestiff/mechanism/loop_linearization.hpp>
#include <cablestiff/mechanism/presets.hpp>
#include <cablestiff/mechanism/tip_paths.hpp>
#include <cablestiff/sim/closed_loop.hpp>
#include <cablestiff/sim/mechanism_loop.hpp>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <initializer_list>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace cablestiff;

namespace {

const Parameters<double> P;

ClosedLoopResult run(DriveMode mode, bool continuous, const MoveSequence& traj = defaultMoves(),
                     double Ts = 1e-3, bool compensate = false, ServoReading reading = ServoReading::command) {
  ClosedLoopOptions o;
  o.mode = mode;
  o.continuous = continuous;
  o.controller.sample_period = Ts;
  o.controller.half_sample_compensation = compensate;
  o.controller.servo_reading = reading;
  return simulate(P, traj, o);
}

std::string sci(double v) {
  std::ostringstream os;
  os << std::scientific << v;
  return os.str();
}

double maxDifference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

}  // namespace

// The figures below are deterministic; their spread is the default integrator's distance
// from an rtol 1e-12 run (Tracking.DefaultIntegratorEqualsATightToleranceRunTo1e9m:
// 4.7e-12 m sampled torque, 1.9e-11 m sampled position, 1.2e-10 m continuous torque), and
// each bound is about four times it. A 2 % change of the cables' stiffness moves them by
// far more (docs/verification.md, "A mutation the tests catch").
TEST(Tracking, SampledTorqueModeWithObserverIsWithinThePapersFigure) {
  // Paper 4.2.2: peak TCP error about 5e-5 m in torque mode.
  const ClosedLoopResult torque = run(DriveMode::torque, false);
  const ClosedLoopResult position = run(DriveMode::position, false);
  EXPECT_LE(torque.peakError(), 5e-5);
  EXPECT_NEAR(torque.peakError(), 4.155094327e-05, 2e-11);
  EXPECT_NEAR(torque.rmsError(), 9.492326083e-06, 2e-11);
  // Position mode comes out slightly more precise with ideal servos and the consistent
  // sampled controller (docs/control.md; the paper's ordering is not asserted).
  EXPECT_NEAR(position.peakError(), 3.312109341e-05, 8e-11);
  EXPECT_NEAR(position.rmsError(), 9.418704989e-06, 8e-11);
  // The laws seeing the drives at the previous ramp's end instead (ServoReading::rampEnd):
  // one-sample-old drive feedback that, on this stand, cancels most of the hold error; a
  // tenth of the peak.
  const ClosedLoopResult ramp_end = run(DriveMode::position, false, defaultMoves(), 1e-3, false, ServoReading::rampEnd);
  EXPECT_NEAR(ramp_end.peakError(), 3.131648597e-06, 8e-11);
  EXPECT_NEAR(ramp_end.rmsError(), 7.881988268e-07, 8e-11);
  RecordProperty("sampled_torque_peak_m", sci(torque.peakError()));
  RecordProperty("sampled_position_peak_m", sci(position.peakError()));
  std::printf("sampled peak error: torque %.9e m, position %.9e m\n", torque.peakError(),
              position.peakError());
  // The pre-load holds within 0.16 N (a cable force moves by its stiffness kL / L_i times
  // the tip's spread, 16432 N / 1 m x 2e-11 m: 1e-6 N is the bound), neither cable slackens.
  EXPECT_NEAR(ClosedLoopResult::minOf(torque.F2), 29.88678439, 1e-6);
  EXPECT_NEAR(ClosedLoopResult::maxOf(torque.F2), 30.15671669, 1e-6);
  EXPECT_TRUE(torque.slack.empty());
  EXPECT_TRUE(position.slack.empty());
  EXPECT_TRUE(ramp_end.slack.empty());
  EXPECT_GT(ClosedLoopResult::minOf(torque.F1), 0.0);
}

TEST(Tracking, ContinuousLoopIsExactWhereTheInversionIs) {
  // Position mode: the inversion is exact.
  EXPECT_LT(run(DriveMode::position, true).peakError(), 1e-9);
  // Torque mode on C3 moves: the jerk feed-forward is exact.
  const ClosedLoopResult c3 = run(DriveMode::torque, true, defaultMoves(MoveProfile::c3));
  EXPECT_LT(c3.peakError(), 1e-9);
  // Torque mode on the C1 default: the impulsive jerk cannot be fed forward.
  const ClosedLoopResult c1 = run(DriveMode::torque, true);
  EXPECT_NEAR(c1.peakError(), 3.59814382e-05, 5e-10);
  // The pre-load holds exactly in the continuous loop.
  for (double F : c1.F2) EXPECT_NEAR(F, 30.0, 1e-6);
  EXPECT_GT(ClosedLoopResult::minOf(c1.F1), 0.0);
  EXPECT_TRUE(c1.slack.empty());
}

TEST(Tracking, SampledLoopConvergesToTheContinuousOne) {
  const ClosedLoopResult cont = run(DriveMode::torque, true);
  std::vector<double> plain, compensated;
  for (double Ts : {1e-3, 5e-4, 2e-4, 1e-4}) {
    plain.push_back(maxDifference(run(DriveMode::torque, false, defaultMoves(), Ts).error, cont.error));
    compensated.push_back(maxDifference(run(DriveMode::torque, false, defaultMoves(), Ts, true).error, cont.error));
    std::printf("Ts = %.0e s: max |e_sampled - e_continuous| = %.4e m, with half-sample compensation %.4e m\n",
                Ts, plain.back(), compensated.back());
  }
  for (std::size_t i = 1; i < plain.size(); ++i) {
    EXPECT_LT(plain[i], plain[i - 1]);
    EXPECT_LT(compensated[i], compensated[i - 1]);
  }
  // In proportion to Ts: 10x smaller at 10 kHz (at least 5x); as Ts^2 with the
  // compensation: 100x (at least 50x, i.e. clearly faster than the 10x of first order).
  EXPECT_GE(plain[0] / plain[3], 5.0);
  EXPECT_LE(plain[0] / plain[3], 20.0);
  EXPECT_GE(compensated[0] / compensated[3], 50.0);
  RecordProperty("ratio_1kHz_10kHz", sci(plain[0] / plain[3]));
  RecordProperty("ratio_1kHz_10kHz_compensated", sci(compensated[0] / compensated[3]));
}

TEST(Tracking, PositionModeConvergesToTheContinuousLoopInEitherServoReading) {
  // Both readings of the drives at a sample converge to the continuous loop (where the
  // drives sit at the filter states) in proportion to Ts: about 10x closer at 10 kHz than
  // at 1 kHz. The ratios are deterministic; their spread, the integrator's 2e-11 m over the
  // 10 kHz distances 3.0e-6 m (command) and 3.6e-7 m (ramp end), is 1e-5 and 5e-4 of them:
  // held to 1e-3 and 2e-3.
  const ClosedLoopResult cont = run(DriveMode::position, true);
  for (ServoReading reading : {ServoReading::command, ServoReading::rampEnd}) {
    double d[2];
    for (int i = 0; i < 2; ++i)
      d[i] = maxDifference(run(DriveMode::position, false, defaultMoves(), i ? 1e-4 : 1e-3, false, reading).error,
                           cont.error);
    const bool command = reading == ServoReading::command;
    std::printf("position mode, drives seen at the %s: max |e_sampled - e_continuous| %.6e m at 1 kHz, %.6e m at "
                "10 kHz, ratio %.6f\n",
                command ? "command" : "ramp's end", d[0], d[1], d[0] / d[1]);
    EXPECT_NEAR(d[0] / d[1], command ? 10.990 : 8.799, command ? 1e-3 : 2e-3);
  }
}

TEST(Tracking, PositionModeWithTheChordSlopeConvergesFaster) {
  // The half-sample compensation commands the servos with the chord slope
  // phi_d' + Ts/2 phi_d'' while the laws see phi_d' (docs/control.md): second order, 93x
  // closer to the continuous loop at 10 kHz than at 1 kHz (the plain reading: 10.99x),
  // and 32x closer than the plain reading at 1 kHz. The 1 kHz distance is pinned at four
  // times the integrator's 2e-11 m; the ratio's spread, that over the 1.1e-8 m at
  // 10 kHz, is 0.2: held to 0.5.
  const ClosedLoopResult cont = run(DriveMode::position, true);
  double d[2];
  for (int i = 0; i < 2; ++i)
    d[i] = maxDifference(run(DriveMode::position, false, defaultMoves(), i ? 1e-4 : 1e-3, true).error, cont.error);
  std::printf("position mode, chord slope: max |e_sampled - e_continuous| %.6e m at 1 kHz, %.6e m at 10 kHz, "
              "ratio %.6f\n",
              d[0], d[1], d[0] / d[1]);
  EXPECT_NEAR(d[0], 1.021297e-06, 8e-11);
  EXPECT_NEAR(d[0] / d[1], 92.98, 0.5);
}

TEST(Tracking, PositionModeHoldsThePreloadAtTheSamplesAndRipplesBetweenThem) {
  // At a sample the servos jump to the new command and the laws saw the drives there, so
  // the cable force is F2d up to what the tip estimate's error in position and rate makes
  // of it through the cable's stiffness and damping (1.5e-5 N; held to 5e-5 N); along the
  // ramp between the samples it drifts by 0.0894 N (pinned to 1e-6 N, the cable-force
  // figures' bound). Records at Ts / 10.
  ClosedLoopOptions o;
  o.mode = DriveMode::position;
  o.record_period = o.controller.sample_period / 10;
  const ClosedLoopResult r = simulate(P, defaultMoves(), o);
  const double Ts = o.controller.sample_period;
  double at_samples = 0, between = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    const double d = std::abs(r.F2[i] - 30.0);
    const bool sample = std::abs(r.t[i] - Ts * std::round(r.t[i] / Ts)) < 1e-9 * Ts;
    double& worst = sample ? at_samples : between;
    worst = std::max(worst, d);
  }
  std::printf("position mode: largest |F2 - F2d| %.3e N at the samples, %.6e N between them\n", at_samples,
              between);
  EXPECT_LT(at_samples, 5e-5);
  EXPECT_NEAR(between, 8.944410e-02, 1e-6);
}

TEST(Tracking, DefaultIntegratorEqualsATightToleranceRunTo1e9m) {
  // Speed is not bought with accuracy: the default integrator (explicit Runge-Kutta,
  // rtol 1e-7) against CVODE BDF at rtol 1e-12, the tracking error series of the default
  // trajectory, torque and position mode, sampled and continuous.
  const MoveSequence traj = defaultMoves();
  for (DriveMode mode : {DriveMode::torque, DriveMode::position})
    for (bool continuous : {false, true}) {
      ClosedLoopOptions o;
      o.mode = mode;
      o.continuous = continuous;
      const ClosedLoopResult fast = simulate(P, traj, o);
      o.integrator.method = IntegratorMethod::bdf;
      o.integrator.rtol = 1e-12;
      o.integrator.atol = 1e-15;
      o.integrator.max_steps = 1000000;
      const ClosedLoopResult tight = simulate(P, traj, o);
      ASSERT_EQ(fast.error.size(), tight.error.size());
      const double d = maxDifference(fast.error, tight.error);
      const std::string name = std::string(mode == DriveMode::torque ? "torque" : "position") +
                               (continuous ? "_continuous" : "_sampled");
      std::printf("%s: default integrator vs rtol 1e-12: max difference %.3e m (peak error %.3e m)\n",
                  name.c_str(), d, tight.peakError());
      RecordProperty(name + "_difference_m", sci(d));
      EXPECT_LT(d, 1e-9) << name;
    }
}

// The generic sampled loop (mechanism/controller.hpp on paperStand()) with its plant
// under the stand's integrator in the stand's coordinates (simulateSampledMechanismLoop:
// x_n absolute, restarted at the samples and the moves' breakpoints) against simulate()'s
// sampled loop, in torque mode and in position mode read at the command and at the ramps'
// end: the peak and rms TCP errors and cable 2's force range.
// - Under a tight integrator (ARKODE at rtol 1e-12, atol 1e-16) the two are the same loop
//   to rounding.
// - Under the default one (rtol 1e-7, atol 1e-10; summary.json's), torque mode's figures
//   stay within 1e-9 of simulate()'s and of the frozen summary (measured 1.9e-10 to
//   7.7e-10). In position mode the integrator's own error is 3e-7 to 9e-7 of the errors
//   (the peak's 1.9e-11 m, DefaultIntegratorEqualsATightToleranceRunTo1e9m), and the two
//   controllers' rounding (3e-14 rad of the servos) turns some of its accept-or-reject
//   decisions the other way: the figures then differ by up to 7.6e-8 relative, within a
//   quarter of that error (bound: half).
TEST(Tracking, TheGenericSampledLoopUnderTheStandsIntegratorIsTheStandsLoop) {
  const MoveSequence moves = defaultMoves();
  const MovesAlong tip{moves, Eigen::VectorXd::Ones(1)};
  const Mechanism<double> stand = paperStand();
  const auto rms = [](const std::vector<double>& e) {
    double s = 0;
    for (double v : e) s += v * v;
    return std::sqrt(s / static_cast<double>(e.size()));
  };
  IntegratorOptions tight = ClosedLoopOptions::defaultIntegrator();
  tight.rtol = 1e-12;
  tight.atol = 1e-16;
  tight.max_steps = 1000000;
  // simulate()'s figures and the generic loop's: peak, rms, F2 min, F2 max.
  const auto figures = [&](DriveMode mode, ServoReading reading, const IntegratorOptions& io) {
    ClosedLoopOptions o;
    o.mode = mode;
    o.controller.servo_reading = reading;
    o.integrator = io;
    const ClosedLoopResult r = simulate(P, moves, o);
    MechanismControllerSettings s;
    s.cascade.bounds = {0, 1000, 30};  // the paper's laws have no tension window
    s.drive_mode = mode;
    s.servo_reading = reading;
    const MechanismController controller(stand, s);
    const Series g = mode == DriveMode::torque
                         ? simulateSampledMechanismLoop<6>(stand, controller, tip, moves.duration(),
                                                           moves.breakpoints(), io)
                         : simulateSampledMechanismLoop<2>(stand, controller, tip, moves.duration(),
                                                           moves.breakpoints(), io);
    EXPECT_EQ(g.rows(), r.error.size());
    const MechanismRunFigures f = mechanismRunFigures(g, stand);
    return std::pair<std::vector<double>, std::vector<double>>{
        {r.peakError(), rms(r.error), ClosedLoopResult::minOf(r.F2), ClosedLoopResult::maxOf(r.F2)},
        {f.peak_error, rms(g["e_x"]), ClosedLoopResult::minOf(g["F2"]), ClosedLoopResult::maxOf(g["F2"])}};
  };
  struct Case {
    const char* name;
    DriveMode mode;
    ServoReading reading;
    std::vector<double> frozen;  // tests/data/summary_paper_stand.json, tracking.sampled.*
  };
  const Case cases[] = {
      {"torque", DriveMode::torque, ServoReading::command, {4.155094327e-05, 9.492326083e-06, 29.88678439, 30.15671669}},
      {"position", DriveMode::position, ServoReading::command, {3.312109341e-05, 9.418704989e-06}},
      {"position, ramp end", DriveMode::position, ServoReading::rampEnd, {3.131648597e-06, 7.881988268e-07}}};
  const char* names[] = {"peak error", "rms error", "F2 min", "F2 max"};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto [stand_default, generic_default] = figures(c.mode, c.reading, ClosedLoopOptions::defaultIntegrator());
    const auto [stand_tight, generic_tight] = figures(c.mode, c.reading, tight);
    for (int k = 0; k < 4; ++k) {
      const double at_tight = std::abs(generic_tight[k] - stand_tight[k]);
      const double at_default = std::abs(generic_default[k] / stand_default[k] - 1);
      const double integrator_error = std::abs(stand_default[k] / stand_tight[k] - 1);
      std::printf("generic sampled loop against simulate(), %s, %s: %.2e %s apart at rtol 1e-12; at the default "
                  "integrator %.12e against %.12e, %.2e relative (the integrator's own error %.2e)\n",
                  c.name, names[k], at_tight, k < 2 ? "m" : "N", generic_default[k], stand_default[k], at_default,
                  integrator_error);
      // Rounding: up to 4e-16 m (the errors) and 3.6e-12 N (the forces of 30 N) measured.
      EXPECT_LT(at_tight, k < 2 ? 1e-15 : 1e-11) << names[k];
      if (c.mode == DriveMode::torque) {
        EXPECT_LT(at_default, 1e-9) << names[k];
      } else {  // measured 0.009 to 0.24 of the integrator's error in the errors, less in the forces
        EXPECT_LT(at_default, integrator_error / 2) << names[k];
      }
      if (k < static_cast<int>(c.frozen.size())) {
        const double against_frozen = std::abs(generic_default[k] / c.frozen[k] - 1);
        std::printf("  against the frozen %.9e: %.2e relative\n", c.frozen[k], against_frozen);
        if (c.mode == DriveMode::torque) {
          EXPECT_LT(against_frozen, 1e-9) << names[k];
        }
      }
    }
  }
}

// simulateSampledMechanismLoop against runSampledMechanismLoop on the four-cable quill
// along the faded circle, both drive modes: SUNDIALS at rtol 1e-12 in the world frame and
// 128 fixed RK4 steps per sample in the cart's frame, two integrations of the same loop,
// agree to rounding in every recorded column (measured: TCP errors 3.6e-16 m of 1.2e-5 m,
// cable forces 9.2e-12 N of 30 N, currents 3.3e-12 A of 2.3 A).
TEST(Tracking, TheSampledLoopUnderSundialsIsTheRk4OneOnTheQuill) {
  const Mechanism<double> quill = quill4();
  IntegratorOptions tight = loopIntegrator();
  tight.rtol = 1e-12;
  tight.atol = 1e-16;
  tight.max_steps = 1000000;
  for (DriveMode mode : {DriveMode::torque, DriveMode::position}) {
    SCOPED_TRACE(driveModeName(mode));
    MechanismControllerSettings s;
    s.cascade.method = TensionMethod::improved;
    s.drive_mode = mode;
    const MechanismController controller(quill, s);
    const FadedCircle circle;
    const Series sundials = mode == DriveMode::torque
                                ? simulateSampledMechanismLoop<12>(quill, controller, circle, 1.0, {}, tight)
                                : simulateSampledMechanismLoop<4>(quill, controller, circle, 1.0, {}, tight);
    const Series rk4 = runSampledMechanismLoop(quill, controller, circle, 1.0);
    ASSERT_EQ(sundials.names(), rk4.names());
    ASSERT_EQ(sundials.rows(), 1001u);
    for (std::size_t j = 0; j < rk4.cols(); ++j) {
      const std::string& name = rk4.names()[j];
      double diff = 0;
      for (std::size_t k = 0; k < rk4.rows(); ++k) diff = std::max(diff, std::abs(sundials.column(j)[k] - rk4.column(j)[k]));
      const double bound = name[0] == 'e' ? 1e-15 : name[0] == 'F' ? 3e-11 : 1e-11;  // m, N, A
      EXPECT_LT(diff, bound) << name;
    }
  }
}

TEST(Tracking, TheCablesBuyAnOrderOfMagnitude) {
  // The beam alone with its cart on the same trajectory: x_n lags and rings.
  const MoveSequence traj = defaultMoves();
  const BeamAloneSystem<detail::CartFollowing<MoveSequence>> beam{P, {&traj}};
  std::vector<double> times;
  for (int i = 0; i <= 1700; ++i) times.push_back(i * 1e-3);
  const auto out = integrate(beam, 0.0, Eigen::Vector2d::Zero(), times, traj.breakpoints(),
                             ClosedLoopOptions::defaultIntegrator());
  double beam_peak = 0;
  for (std::size_t i = 0; i < times.size(); ++i)
    beam_peak = std::max(beam_peak, std::abs(traj.evaluate(times[i]).x - out.x[i][0]));
  const double torque_peak = run(DriveMode::torque, false).peakError();
  std::printf("beam alone peak error %.4e m, sampled torque mode %.4e m (%.1fx)\n", beam_peak,
              torque_peak, beam_peak / torque_peak);
  EXPECT_GE(beam_peak, 10 * torque_peak);
}

namespace {

struct Robustness {
  double continuous_peak, sampled_peak, max_real, max_modulus, min_force;
};

// Controller and observer on `model`, plant nominal, everything started from the loop's
// own rest.
Robustness robustness(const Parameters<double>& model) {
  ClosedLoopOptions o;
  o.controller_model = model;
  const Eigen::VectorXd rest = loopEquilibrium(P, o);
  Robustness r{};
  const Eigen::VectorXcd ev = linearizeLoop(P, o, rest).eigenvalues();
  r.max_real = ev.real().maxCoeff();
  // The sampled loop's one-sample map: its fixed point by Newton from the continuous
  // rest, then its spectrum.
  const SampledLoopRest sampled = sampledLoopRest(P, o);
  const Eigen::VectorXd& z = sampled.state;
  r.max_modulus = sampled.spectral_radius;
  o.continuous = true;
  o.initial_state = rest;
  const ClosedLoopResult c = simulate(P, defaultMoves(), o);
  o.continuous = false;
  o.initial_state = z;
  const ClosedLoopResult d = simulate(P, defaultMoves(), o);
  r.continuous_peak = c.peakError();
  r.sampled_peak = d.peakError();
  r.min_force = std::min({ClosedLoopResult::minOf(c.F1), ClosedLoopResult::minOf(c.F2),
                          ClosedLoopResult::minOf(d.F1), ClosedLoopResult::minOf(d.F2)});
  EXPECT_TRUE(c.slack.empty() && d.slack.empty());
  return r;
}

double Parameters<double>::*const kModelParameters[11] = {
    &Parameters<double>::m,  &Parameters<double>::k,   &Parameters<double>::b,
    &Parameters<double>::kL, &Parameters<double>::bL,  &Parameters<double>::I1,
    &Parameters<double>::I2, &Parameters<double>::kt1, &Parameters<double>::kt2,
    &Parameters<double>::bM1, &Parameters<double>::bM2};
const char* const kNames[11] = {"m", "k", "b", "kL", "bL", "I1", "I2", "kt1", "kt2", "bM1", "bM2"};

void expectRobust(const std::string& label, const Robustness& r, double nominal_peak) {
  std::printf("%-28s continuous peak %.4e m  sampled peak %.4e m  max Re %.4f  max |z| %.6f  min F %.3f N\n",
              label.c_str(), r.continuous_peak, r.sampled_peak, r.max_real, r.max_modulus, r.min_force);
  EXPECT_LT(r.max_real, 0.0) << label;
  EXPECT_LT(r.max_modulus, 1.0) << label;
  EXPECT_GT(r.min_force, 0.0) << label;
  EXPECT_LE(r.continuous_peak, 2 * nominal_peak) << label;
}

}  // namespace

TEST(Robustness, EachParameterOffByTenPercentAlone) {
  const Robustness nominal = robustness(P);
  expectRobust("nominal", nominal, nominal.continuous_peak);
  for (int i = 0; i < 11; ++i)
    for (double f : {1.1, 0.9}) {
      Parameters<double> model = P;
      model.*kModelParameters[i] *= f;
      expectRobust(std::string(kNames[i]) + (f > 1 ? " +10%" : " -10%"), robustness(model),
                   nominal.continuous_peak);
    }
}

TEST(Robustness, TwentySeededRandomCombinationsWithinTenPercent) {
  const double nominal = robustness(P).continuous_peak;
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int c = 0; c < 20; ++c) {
    Parameters<double> model = P;
    for (auto field : kModelParameters) model.*field *= 1 + u(rng);
    expectRobust("random combination " + std::to_string(c), robustness(model), nominal);
  }
}

namespace {

// The test's independent reference for the plant over one sample: the SUNDIALS Integrator
// (CVODE BDF) at rtol 1e-13, what the robustness test integrated with before the map
// moved into the library.
struct SundialsFlow {
  template <class System>
  Eigen::Matrix<double, System::size, 1> operator()(const System& sys,
                                                    const Eigen::Matrix<double, System::size, 1>& x0,
                                                    double duration) const {
    IntegratorOptions opt;
    opt.rtol = 1e-13;
    opt.atol = 1e-16;
    Integrator<System> cv(sys, 0.0, x0, opt);
    return cv.advanceTo(duration);
  }
};

// max_j |A_j - B_j|_inf / max(1, |B_j|_inf) over the columns j.
double columnRelativeDifference(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  double d = 0;
  for (Eigen::Index j = 0; j < B.cols(); ++j)
    d = std::max(d, (A.col(j) - B.col(j)).lpNorm<Eigen::Infinity>() / std::max(1.0, B.col(j).lpNorm<Eigen::Infinity>()));
  return d;
}

}  // namespace

TEST(SampledLoopMap, EigenOnlyMapAndJacobianAgreeWithSundialsAtRtol1e13) {
  // The nominal loop at its rest (where nothing moves), the same loop with phi1 1e-2 rad,
  // x_n 1 mm and x_n' 5 cm/s off it and the estimated x_n 1 mm the other way (so that the
  // observer corrects), and the loop with the controller's cable stiffness 10% high at its
  // own rest (2e-2 away from the continuous loop's).
  LoopSettings nominal, stiff;
  stiff.controller_model = P;
  stiff.controller_model->kL *= 1.1;
  const SampledLoopRest rest = sampledLoopRest(P, nominal), stiff_rest = sampledLoopRest(P, stiff);
  Eigen::VectorXd off = rest.state;
  off[idx::phi1] += 1e-2, off[idx::xn] += 1e-3, off[idx::dxn] += 0.05, off[9 + idx::xn] -= 1e-3;
  const struct {
    const char *name, *key;
    const LoopSettings& o;
    Eigen::VectorXd z;
  } cases[] = {{"nominal rest", "nominal_rest", nominal, rest.state},
               {"off rest", "off_rest", nominal, off},
               {"kL +10% rest", "kL_rest", stiff, stiff_rest.state}};
  for (const auto& c : cases) {
    const Eigen::VectorXd next = sampledLoopMap(P, c.o, c.z);
    const double map_d = (next - sampledLoopMap(P, c.o, c.z, SundialsFlow{})).lpNorm<Eigen::Infinity>();
    const Eigen::MatrixXd J = sampledLoopMapJacobian(P, c.o, c.z);
    const Eigen::MatrixXd Js = sampledLoopMapJacobian(P, c.o, c.z, SundialsFlow{});
    const double jac_d = columnRelativeDifference(J, Js);
    const double rho = J.eigenvalues().cwiseAbs().maxCoeff(), rho_s = Js.eigenvalues().cwiseAbs().maxCoeff();
    std::printf("%-13s |map - sundials| %.2e  |J - J_sundials| %.2e of a column  rho %.12f, sundials %.12f\n",
                c.name, map_d, jac_d, rho, rho_s);
    RecordProperty(std::string(c.key) + "_map_difference", sci(map_d));
    RecordProperty(std::string(c.key) + "_jacobian_difference", sci(jac_d));
    // The map in the state's units (rad, m, rad/s, m/s, m s): RK4 with 128 steps is within
    // ~1e-13 of the exact flow (below), CVODE at rtol 1e-13 within ~5e-13; 4.5e-13 is
    // achieved (off rest), 2e-12 allowed.
    EXPECT_LT(map_d, 2e-12) << c.name;
    // Both Jacobians difference their map alike (steps 1e-3 of the state, floor 1e-5):
    // CVODE's error, nearly the same at z +- h, leaves less than its 5e-13 over the step;
    // 9.2e-9 of a column is achieved, 3e-8 allowed. The spectral radii: 2.5e-10, 1e-9.
    EXPECT_LT(jac_d, 3e-8) << c.name;
    EXPECT_NEAR(rho, rho_s, 1e-9) << c.name;
  }
  // RK4's own error off rest: 128 steps against 256 (15/16 of the 128-step error, order
  // 4), and 64 steps against 256.
  const Eigen::VectorXd z256 = sampledLoopMap(P, nominal, off, Rk4SampleFlow{256});
  const double rk4_128 = (sampledLoopMap(P, nominal, off) - z256).lpNorm<Eigen::Infinity>();
  const double rk4_64 = (sampledLoopMap(P, nominal, off, Rk4SampleFlow{64}) - z256).lpNorm<Eigen::Infinity>();
  std::printf("RK4 off rest: 128 steps against 256 %.2e, 64 steps %.2e\n", rk4_128, rk4_64);
  EXPECT_LT(rk4_128, 4e-13);  // 1.1e-13 achieved
  // Order 4 exactly: (16 - 1/16) / (1 - 1/16) = 17; 17.1 achieved.
  EXPECT_NEAR(rk4_64 / rk4_128, 17.0, 1.0);
  // With the disturbance observer (16 states, the tip-force estimate last), off its rest.
  Eigen::VectorXd off_d = sampledLoopRest<DisturbanceObserver>(P, nominal).state;
  off_d.head<15>() = off;  // the tip-force estimate at its rest
  const Eigen::MatrixXd Jd = sampledLoopMapJacobian<DisturbanceObserver>(P, nominal, off_d);
  const double map_dist = (sampledLoopMap<DisturbanceObserver>(P, nominal, off_d) -
                           sampledLoopMap<DisturbanceObserver>(P, nominal, off_d, SundialsFlow{}))
                              .lpNorm<Eigen::Infinity>();
  const double jac_dist =
      columnRelativeDifference(Jd, sampledLoopMapJacobian<DisturbanceObserver>(P, nominal, off_d, SundialsFlow{}));
  std::printf("disturbance observer, off rest: |map - sundials| %.2e  |J - J_sundials| %.2e of a column\n",
              map_dist, jac_dist);
  // The tip-force estimate [N] follows the measured tip through the observer's force gain:
  // CVODE's ~4e-16 m in x_n shows there as ~3e-11 N (RK4's 128 steps: 5e-12 N, against
  // 1024). 2.3e-11 is achieved, 1e-10 allowed; over the differences' step the Jacobian's
  // 4.6e-7 of a column, 1.5e-6 allowed.
  EXPECT_LT(map_dist, 1e-10);
  EXPECT_LT(jac_dist, 1.5e-6);
  // Newton's fixed point away from the continuous rest (kL +10%) maps to itself to the
  // map's rounding (~1e-13 of the state; 2.5e-14 achieved).
  EXPECT_GT((stiff_rest.state - loopEquilibrium(P, stiff)).lpNorm<Eigen::Infinity>(), 1e-2);
  EXPECT_LT((sampledLoopMap(P, stiff, stiff_rest.state) - stiff_rest.state).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LT(stiff_rest.spectral_radius, 1.0);
}

TEST(SampledLoopMap, RefusesWhatItDoesNotModel) {
  LoopSettings o;
  const Eigen::VectorXd z = loopEquilibrium(P, o);
  LoopSettings position = o, delay = o, compensated = o;
  position.mode = DriveMode::position;
  delay.controller.computation_delay = true;
  compensated.controller.half_sample_compensation = true;
  for (const LoopSettings* s : {&position, &delay, &compensated})
    EXPECT_THROW(sampledLoopMap(P, *s, z), std::invalid_argument);
  EXPECT_THROW(sampledLoopMap(P, o, Eigen::VectorXd(z.head<7>())), std::invalid_argument);  // position mode's size
}

// Spillover: the paper's sampled cascade, built on its lumped beam (the generic
// controller of mechanism/controller.hpp on paperStand()), on the M-mode cantilever
// (analysis/spillover.hpp). On the stand itself the map is the stand's own one-sample map
// above: an independent implementation of the plant, the controller and the observer.
TEST(Spillover, OnTheStandItIsTheStandsSampledLoop) {
  const SampledLoopRest stand = sampledLoopRest(P, LoopSettings{});
  const SampledLoopRest generic = sampledMechanismLoopRest(paperStand(P), MechanismController(paperStand(P)));
  std::printf("stand's sampled loop: spectral radius %.12f, the generic controller on the generic plant %.12f\n",
              stand.spectral_radius, generic.spectral_radius);
  // Both Jacobians by central differences, each within ~5e-9 of a column.
  EXPECT_NEAR(generic.spectral_radius, stand.spectral_radius, 2e-8);
  // The same rest: the drives, the TCP (the stand's x_n is the generic deflection with the
  // cart at 0), the filters and the estimate.
  ASSERT_EQ(generic.state.size(), 15);
  for (int k = 0; k < 15; ++k) EXPECT_NEAR(generic.state[k], stand.state[k], 1e-12 * (1 + std::abs(stand.state[k]))) << k;
}

// Stable on the two- and three-mode beam, as the continuous loop is: the slowest pole,
// the integral's, is sampled at exp(s Ts) (the continuous loop from the generic cascade
// of mechanism/cascade.hpp, a second implementation of the same laws).
TEST(Spillover, TheStandsCascadeOnTheModalBeam) {
  const MechanismController lumped(paperStand(P));
  const SampledLoopRest two = sampledMechanismLoopRest(paperStandModal(2), lumped);
  const SampledLoopRest three = sampledMechanismLoopRest(paperStandModal(3), lumped);
  const MechanismCascade cascade(paperStand(P));
  const double s2 = largestRealPart(linearizeMechanismLoop<8, 3>(paperStandModal(2), cascade));
  const double s3 = largestRealPart(linearizeMechanismLoop<10, 3>(paperStandModal(3), cascade));
  std::printf("spillover, sampled: spectral radius M=2 %.9f (continuous exp(s Ts) %.9f), M=3 %.9f (%.9f)\n",
              two.spectral_radius, std::exp(s2 * 1e-3), three.spectral_radius, std::exp(s3 * 1e-3));
  // The sampled loop's pole moves from exp(s Ts) by O(Ts^2 |s|^2): 8e-7 measured.
  EXPECT_NEAR(two.spectral_radius, std::exp(s2 * 1e-3), 3e-6);
  EXPECT_NEAR(three.spectral_radius, std::exp(s3 * 1e-3), 3e-6);
  EXPECT_LT(two.spectral_radius, 1.0);
  EXPECT_LT(three.spectral_radius, 1.0);
}

// The sampled loop's frequency response (sampledMechanismResponse: the one-sample map
// linearised at its rest) against the nonlinear loop run in time: the lumped cascade on
// the two-mode cantilever from its rest, a reference of 1 um (or a tip force of 0.1 N)
// times sin(w t) from t = 0 (at f = 0: a constant one), the plant by the map's own 16 RK4
// steps per sample. At the samples of the last 2 s of 7 s, when the start has died out
// (the slowest pole, -2.9 1/s, leaves e^-14.5 = 5e-7 of it), the least-squares fit
// a cos + b sin + c of the TCP is the steady state eps (Im H cos + Re H sin). At f = 0 it
// is the mean, eps H, after 10 s (a step's slow part starts some 30 times larger than
// what remains), from the runs with +eps and -eps: their difference leaves no second
// order (the 0.1 N force's second order shifts G by 2.4e-5).
namespace {
// The check for one loop: H and G from the map against the loop in time at `frequencies`,
// to `bound` relative.
void sampledResponseAgainstTheLoopInTime(const SampledMechanismLoop& loop, std::initializer_list<double> frequencies,
                                         double bound) {
  const Mechanism<double>& plant = loop.plant();
  const SampledLoopRest rest = sampledMechanismLoopRest(loop);
  const MechanismLayout l(plant);
  const auto inTime = [&](double f, bool force, double sign) {
    const double w = 2 * 3.14159265358979323846 * f, eps = sign * (force ? 0.1 : 1e-6);
    const double phase = f > 0 ? 3.14159265358979323846 / 2 : 0.0;  // sin, or a constant
    const auto reference = [&](double t, TipReference& r) {
      const double a = force ? 0.0 : eps, c = std::cos(w * t - phase), s = std::sin(w * t - phase);
      r.x[0] = a * c, r.dx[0] = -a * w * s, r.ddx[0] = -a * w * w * c, r.dddx[0] = a * w * w * w * s;
    };
    const auto tip_force = [&](double t, Eigen::VectorXd& F) { F[0] = force ? eps * std::cos(w * t - phase) : 0.0; };
    MechanismController ctl = loop.controller();
    ctl.setState(0.0, loop.estimate(rest.state), loop.filters(rest.state), reference);
    MechanismData<double> data(plant);
    Eigen::VectorXd x = loop.plantState(rest.state), y(ctl.observer().measurementSize());
    Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
    TipReference r(1);
    bool regular = true;
    const int samples = f > 0 ? 7000 : 10000;
    for (int k = 1; k <= samples; ++k) {
      const double t = k * 1e-3;
      x = mechanismFlow(plant, data, ctl.command(), reference, t - 1e-3, x, 1e-3, 16, tip_force);
      measuredOutputs(l, x, y, ctl.settings().drive_mode);
      regular &= ctl.step(t, y, reference).status.regular();
      if (k <= samples - 2000) continue;
      reference(t, r);
      double tcp = (force ? 0.0 : r.x[0] - eps);
      for (int m = 0; m < l.modes; ++m) tcp += x[l.mode(0, m)];
      const Eigen::Vector3d row(std::cos(w * t), std::sin(w * t), 1.0);
      AtA += row * row.transpose();
      Atb += row * tcp;
    }
    EXPECT_TRUE(regular);
    if (f == 0) return std::complex<double>(Atb[2] / AtA(2, 2) / eps + (force ? 0.0 : 1.0), 0.0);
    const Eigen::Vector3d fit = AtA.ldlt().solve(Atb);
    return std::complex<double>(fit[1] / eps, fit[0] / eps);
  };
  for (double f : frequencies) {
    const SampledMechanismResponse response = sampledMechanismResponse(loop, rest, f);
    for (bool force : {false, true}) {
      const std::complex<double> H = force ? response.compliance(0, 0) : response.reference_to_tcp(0, 0);
      const std::complex<double> measured =
          f > 0 ? inTime(f, force, 1.0) : (inTime(f, force, 1.0) + inTime(f, force, -1.0)) / 2.0;
      const double error = std::abs(measured - H) / std::abs(H);
      std::printf("sampled %s at %.2f Hz: %.6e %+.6ei (in time %.6e %+.6ei), |H| %.4f dB, relative difference %.1e\n",
                  force ? "compliance [m/N]" : "reference to TCP", f, H.real(), H.imag(), measured.real(),
                  measured.imag(), 20 * std::log10(std::abs(H)), error);
      EXPECT_LT(error, bound);
    }
    // At f = 0 the integral holds the TCP on the reference, whatever the plant: H = 1 to
    // the map's Jacobian (~1e-9 of a column) through (I - Phi)^-1, whose integral pole
    // sits 0.003 from 1. A constant tip force the plain observer does not see leaves the
    // estimate off, and the integral holds the estimate (docs/stiffness.md): G(0) > 0.
    if (f == 0) {
      EXPECT_LT(std::abs(response.reference_to_tcp(0, 0) - 1.0), 1e-9);
    }
  }
}
}  // namespace

TEST(Spillover, SampledResponseIsTheLoopsSteadyStateInTime) {
  const Mechanism<double> plant = paperStandModal(2);
  const SampledMechanismLoop loop(plant, MechanismController(paperStand(P)), 16);
  sampledResponseAgainstTheLoopInTime(loop, {0.0, 5.0, 67.75}, 1e-6);  // 1.5e-9 to 3.2e-7 measured: the start's residue
  const SampledLoopRest rest = sampledMechanismLoopRest(loop);
  EXPECT_THROW(sampledMechanismResponse(loop, rest, -1.0), std::invalid_argument);
  // The map holds no command: a controller that delays or compensates it is refused, and
  // in position mode one that reads the servos at the ramps' end.
  MechanismControllerSettings delayed;
  delayed.computation_delay = true;
  EXPECT_THROW(SampledMechanismLoop(plant, MechanismController(paperStand(P), delayed)), std::invalid_argument);
  MechanismControllerSettings ramp_end;
  ramp_end.drive_mode = DriveMode::position;
  ramp_end.servo_reading = ServoReading::rampEnd;
  EXPECT_THROW(SampledMechanismLoop(plant, MechanismController(paperStand(P), ramp_end)), std::invalid_argument);
}

// The same in position mode (the servos read at the command): the map's state holds the
// plant's and the estimate's structure alone. Its slowest pole is the integral's, the
// continuous position loop's sampled at exp(s Ts), as in torque mode.
TEST(Spillover, InPositionModeTheSampledResponseIsTheLoopsSteadyStateInTime) {
  MechanismControllerSettings s;
  s.drive_mode = DriveMode::position;
  const SampledMechanismLoop loop(paperStandModal(2), MechanismController(paperStand(P), s), 16);
  const double radius = sampledMechanismLoopRest(loop).spectral_radius;
  const double pole = largestRealPart(
      linearizeMechanismLoop<4, 3, DriveMode::position>(paperStandModal(2), MechanismCascade(paperStand(P))));
  std::printf("position mode on the two-mode cantilever: spectral radius %.9f (continuous exp(s Ts) %.9f)\n", radius,
              std::exp(pole * 1e-3));
  // 2.5e-6 measured (torque mode 8e-7): the sampling's own shift of the loop's pole.
  EXPECT_NEAR(radius, std::exp(pole * 1e-3), 5e-6);
  sampledResponseAgainstTheLoopInTime(loop, {0.0, 5.0, 67.75}, 1e-8);  // 1.3e-11 to 2.7e-9 measured
}

// With a tip-force estimate the integral holds the true TCP under a constant force
// (docs/stiffness.md, "Disturbance observer"): the sampled loop's static compliance
// vanishes, on the stand and on the two-mode cantilever its observer does not know,
// where the plain observer leaves 3.39e-6 m/N (above). At 0.01 Hz the integral has not
// caught up: the stand's continuous loop there is 111.137 k stiff (summary.json,
// stiffness.gain_at_0_01_hz.disturbance_observer), 1.95405e-6 m/N; sampling at 1 kHz
// adds 7e-5 of it.
TEST(Spillover, ATipForceEstimateHoldsTheTipUnderAConstantForce) {
  const MechanismController controller(paperStand(P), {}, observerPolesFor(paperStand(P), {}, true));
  for (const Mechanism<double>& plant : {paperStand(P), paperStandModal(2)}) {
    const SampledMechanismLoop loop(plant, controller, 16);
    const SampledLoopRest rest = sampledMechanismLoopRest(loop);
    const SampledMechanismResponse zero = sampledMechanismResponse(loop, rest, 0.0);
    const SampledMechanismResponse slow = sampledMechanismResponse(loop, rest, 0.01);
    std::printf("%s, the tip force estimated: G(0) %.2e m/N, G(0.01 Hz) %.6e m/N, H(0) - 1 %.1e\n",
                plant.name.c_str(), std::abs(zero.compliance(0, 0)), std::abs(slow.compliance(0, 0)),
                std::abs(zero.reference_to_tcp(0, 0) - 1.0));
    EXPECT_LT(rest.spectral_radius, 1.0);
    EXPECT_LT(std::abs(zero.compliance(0, 0)), 1e-13);  // 1.8e-14 measured: rounding of 3.4e-6 through (I - Phi)^-1
    EXPECT_LT(std::abs(zero.reference_to_tcp(0, 0) - 1.0), 1e-9);
    EXPECT_NEAR(std::abs(slow.compliance(0, 0)), 1 / (111.1369574 * P.k), 3e-10);
  }
}

// The slowest real pole of a continuous loop's linearisation [1/s].
double slowestRealPole(const MechanismLoopLinearization& lin) {
  const Eigen::VectorXcd s = lin.A.eigenvalues();
  double slowest = -INFINITY;
  for (Eigen::Index k = 0; k < s.size(); ++k)
    if (std::abs(s[k].imag()) < 1e-9 * std::abs(s[k])) slowest = std::max(slowest, s[k].real());
  return slowest;
}

// A controller and an observer that know the modes (the model is the plant), measuring
// the drives and the TCP only, against the lumped ones on the M-mode cantilever: the
// sampled map at rest and the C3 moves in time.
TEST(Spillover, AControllerAndObserverThatKnowTheModes) {
  const MechanismController lumped(paperStand(P));
  const MoveSequence moves = defaultMoves(MoveProfile::c3);
  const MovesAlong tip{moves, Eigen::VectorXd::Ones(1)};
  const double s_int[2] = {
      slowestRealPole(linearizeMechanismLoop<8, 3>(paperStandModal(2), MechanismCascade(paperStandModal(2)))),
      slowestRealPole(linearizeMechanismLoop<10, 3>(paperStandModal(3), MechanismCascade(paperStandModal(3))))};
  for (int M : {2, 3}) {
    const Mechanism<double> plant = paperStandModal(M);
    const MechanismController modal(plant);
    const SampledLoopRest rest = sampledMechanismLoopRest(plant, modal);
    // The slowest pole is the integral's, sampled: the continuous loop's with every mode
    // measured (its slowest real pole) at exp(s Ts), as for the lumped cascade above.
    std::printf("M=%d: the continuous loop's integral pole %.4f 1/s, exp(s Ts) %.9f\n", M, s_int[M - 2],
                std::exp(s_int[M - 2] * 1e-3));
    EXPECT_NEAR(rest.spectral_radius, std::exp(s_int[M - 2] * 1e-3), 3e-6);
    const Eigen::VectorXcd z = rest.jacobian.eigenvalues();
    std::printf("M=%d, the modes known: spectral radius %.9f; poles above 40 Hz with |z| > 0.9:", M,
                rest.spectral_radius);
    for (Eigen::Index k = 0; k < z.size(); ++k) {
      const std::complex<double> s = std::log(z[k]) / 1e-3;
      if (std::abs(z[k]) > 0.9 && s.imag() > 2 * 3.14159265 * 40)
        std::printf(" %.2f Hz zeta %.4f;", std::abs(s) / (2 * 3.14159265358979), -s.real() / std::abs(s));
    }
    const MechanismRunFigures known = mechanismRunFigures(runSampledMechanismLoop(plant, modal, tip, 1.7), plant);
    const MechanismRunFigures blind = mechanismRunFigures(runSampledMechanismLoop(plant, lumped, tip, 1.7), plant);
    std::printf("\n  C3 moves: peak TCP error %.9e m (lumped %.9e m), cable forces %.3f..%.3f N (%.3f..%.3f N)\n",
                known.peak_error, blind.peak_error, known.force_min, known.force_max, blind.force_min, blind.force_max);
    EXPECT_LT(rest.spectral_radius, 1.0);
    // The runs are deterministic (RK4 plant): pinned to 1e-12 m, room for the order of the
    // arithmetic (rounding moves them by some 1e-16 m), so that what the controllers
    // measure of the plant's modes cannot change unseen.
    EXPECT_NEAR(known.peak_error, M == 2 ? 2.610711278e-05 : 4.377213809e-05, 1e-12);
    EXPECT_NEAR(blind.peak_error, M == 2 ? 4.783788407e-05 : 4.788174792e-05, 1e-12);
    // The model of the modes halves the peak error on two modes (0.55 measured) and still
    // lowers it on three (0.91).
    EXPECT_LT(known.peak_error, (M == 2 ? 0.65 : 0.97) * blind.peak_error);
    // And the cable forces swing less: 2.9 N against 7.9 N.
    EXPECT_LT(known.force_max - known.force_min, 0.45 * (blind.force_max - blind.force_min));
  }
}
