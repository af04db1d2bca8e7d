// Trajectories: C1/C2/C3 moves and the log chirp, their derivatives and breakpoints.
#include <cablestiff/excitation.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

using namespace cablestiff;

namespace {

// Central differences of the reference's derivative k at t.
template <class Traj>
double fd(const Traj& traj, int k, double t, double h = 1e-6) {
  const auto get = [&](double tt) {
    const Reference r = traj.evaluate(tt);
    const double v[4] = {r.x, r.dx, r.ddx, r.dddx};
    return v[k];
  };
  return (get(t + h) - get(t - h)) / (2 * h);
}

template <class Traj>
void expectDerivativesConsistent(const Traj& traj, const std::vector<double>& times, double rel) {
  for (double t : times) {
    const Reference r = traj.evaluate(t);
    const double d[4] = {r.x, r.dx, r.ddx, r.dddx};
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(fd(traj, k, t), d[k + 1], rel * std::abs(d[k + 1]) + 1e-12)
          << "t = " << t << ", derivative " << k + 1;
  }
}

}  // namespace

TEST(MoveSequence, DefaultIsTheTrackingScenario) {
  const MoveSequence m = defaultMoves();
  EXPECT_NEAR(m.duration(), 1.7, 1e-12);
  EXPECT_EQ(m.evaluate(0.1).x, 0.0);
  EXPECT_NEAR(m.evaluate(0.3).x, 1e-3, 1e-15);
  EXPECT_NEAR(m.evaluate(0.25).x, 0.5e-3, 1e-15);  // half way at T/2
  EXPECT_NEAR(m.evaluate(0.9).x, -1e-3, 1e-15);
  EXPECT_NEAR(m.evaluate(1.7).x, 0.0, 1e-15);
  // C1: velocity continuous, acceleration jumps by 4 D / T^2 at the move's start, middle and end.
  const double a = 4 * 1e-3 / (0.1 * 0.1);
  EXPECT_EQ(m.evaluate(0.2, Side::left).ddx, 0.0);
  EXPECT_NEAR(m.evaluate(0.2, Side::right).ddx, a, 1e-9);
  EXPECT_NEAR(m.evaluate(0.25, Side::left).ddx, a, 1e-9);
  EXPECT_NEAR(m.evaluate(0.25, Side::right).ddx, -a, 1e-9);
  EXPECT_NEAR(m.evaluate(0.25).dx, 2 * 1e-3 / 0.1, 1e-12);  // peak velocity 2 D / T
  EXPECT_NEAR(m.evaluate(0.3, Side::left).ddx, -a, 1e-9);
  EXPECT_EQ(m.evaluate(0.3, Side::right).ddx, 0.0);
}

TEST(MoveSequence, BreakpointsWithinRoundingCountAsTheBreakpoint) {
  // 0.2 + 0.1 + 0.4 + 0.2 + 0.4 = 1.3000000000000003 in binary; the sample instant 1.3
  // must see the last move starting.
  const MoveSequence m = defaultMoves();
  EXPECT_NEAR(m.evaluate(1.3, Side::right).ddx, 4 * 1e-3 / 0.01, 1e-9);
  EXPECT_EQ(m.evaluate(1.3, Side::left).ddx, 0.0);
  const auto b = m.breakpoints();
  EXPECT_EQ(b.size(), 11u);  // 7 segment starts, 3 mid-points, the end
}

TEST(MoveSequence, SmoothProfilesHaveConsistentDerivatives) {
  for (MoveProfile p : {MoveProfile::c1, MoveProfile::c2, MoveProfile::c3}) {
    const MoveSequence m = defaultMoves(p);
    expectDerivativesConsistent(m, {0.213, 0.262, 0.291, 0.75, 0.84, 1.33, 1.38}, 1e-6);
  }
  // C2 jerk jumps at the ends, C3 jerk is continuous there (zero).
  const MoveSequence c2 = defaultMoves(MoveProfile::c2), c3 = defaultMoves(MoveProfile::c3);
  EXPECT_NEAR(c2.evaluate(0.2, Side::right).dddx, 60 * 1e-3 / 1e-3, 1e-6);
  EXPECT_EQ(c3.evaluate(0.2, Side::right).dddx, 0.0);
  EXPECT_EQ(c3.evaluate(0.2, Side::right).ddx, 0.0);
}

TEST(MoveSequence, ThroughPointsAndBadInput) {
  const auto m = MoveSequence::throughPoints({{0.1, 0.0}, {0.3, 2e-3}, {0.5, 2e-3}});
  EXPECT_NEAR(m.duration(), 0.5, 1e-15);
  EXPECT_NEAR(m.evaluate(0.2).x, 1e-3, 1e-15);
  EXPECT_NEAR(m.evaluate(0.4).x, 2e-3, 1e-15);
  try {
    MoveSequence::throughPoints({{0.0, 0.0}, {0.3, 1e-3}, {0.3, 0.0}});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("times must increase: point 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(MoveSequence::throughPoints({{0.0, 0.0}, {-0.1, 1e-3}}), std::invalid_argument);
  EXPECT_THROW(MoveSequence::throughPoints({{0.0, 0.0}, {std::nan(""), 1e-3}}), std::invalid_argument);
  EXPECT_THROW(MoveSequence().hold(-0.1), std::invalid_argument);
  EXPECT_THROW(MoveSequence().move(1e-3, 0.0), std::invalid_argument);
  EXPECT_THROW(MoveSequence().move(std::nan(""), 0.1), std::invalid_argument);
  EXPECT_THROW((void)MoveSequence(std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(defaultMoves().evaluate(std::nan("")), std::invalid_argument);
}

// A trajectory from a lambda in one line: the view calls it, its side reaches a function
// that takes one, its breakpoints come sorted, a bad duration is refused.
TEST(FunctionTrajectory, ALambdaIsATrajectoryInOneLine) {
  const double a = 1e-3, w = 2 * M_PI * 5;  // [m], [rad/s]
  const auto sine = trajectoryOf(
      [=](double t) {
        return Reference{a * std::sin(w * t), a * w * std::cos(w * t), -a * w * w * std::sin(w * t),
                         -a * w * w * w * std::cos(w * t)};
      },
      0.4);
  const TrajectoryRef view = sine;
  EXPECT_EQ(view.duration(), 0.4);
  EXPECT_TRUE(view.breakpoints().empty());
  EXPECT_EQ(view.evaluate(0.05).x, a * std::sin(w * 0.05));
  expectDerivativesConsistent(sine, {0.013, 0.1, 0.271}, 1e-8);  // central differences at h = 1e-6 s
  const auto step = trajectoryOf([](double t, Side side) { return Reference{t > 0.2 || (t == 0.2 && side == Side::right) ? 1e-3 : 0.0}; },
                                 0.5, {0.3, 0.2});
  EXPECT_EQ(step.breakpoints(), (std::vector<double>{0.2, 0.3}));
  EXPECT_EQ(step.evaluate(0.2, Side::left).x, 0.0);
  EXPECT_EQ(step.evaluate(0.2, Side::right).x, 1e-3);
  EXPECT_THROW(trajectoryOf([](double) { return Reference{}; }, -1.0), std::invalid_argument);
  EXPECT_THROW(trajectoryOf([](double) { return Reference{}; }, INFINITY), std::invalid_argument);
}

TEST(LogChirp, DerivativesFadesAndFrequency) {
  const LogChirp c;
  EXPECT_NO_THROW(c.validate());
  EXPECT_DOUBLE_EQ(c.duration(), 120.0);
  expectDerivativesConsistent(c, {0.2, 0.37, 5.0, 50.0, 99.7}, 1e-5);
  // Instantaneous frequency f0 e^{beta t}: 50 Hz at the end of the sweep, the geometric
  // mean halfway.
  EXPECT_NEAR(c.frequency(100.0), 50.0, 1e-12);
  EXPECT_NEAR(c.frequency(50.0), std::sqrt(0.1 * 50.0), 1e-12);
  EXPECT_EQ(c.evaluate(0.0).x, 0.0);
  EXPECT_EQ(c.evaluate(110.0).x, 0.0);
  const auto b = c.breakpoints();
  ASSERT_EQ(b.size(), 4u);
  EXPECT_DOUBLE_EQ(b[1], 0.5);
  EXPECT_DOUBLE_EQ(b[2], 99.5);
  // Full amplitude between the fades.
  double peak = 0;
  for (double t = 10; t < 20; t += 1e-3) peak = std::max(peak, std::abs(c.evaluate(t).x));
  EXPECT_NEAR(peak, 0.01, 1e-6);
  LogChirp bad;
  bad.f1 = 0.05;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = LogChirp{};
  bad.fade = 60;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(LinearChirp, DerivativesAndFrequency) {
  LinearChirp c;
  c.f0 = 1, c.f1 = 21, c.sweep = 20;
  EXPECT_NO_THROW(c.validate());
  expectDerivativesConsistent(c, {0.2, 0.37, 5.0, 13.0, 19.7}, 1e-5);
  // Instantaneous frequency 1 + t Hz: successive zero crossings are 1 / (2 f) apart.
  std::vector<double> cross;
  for (double t = 10; cross.size() < 2; t += 1e-7)
    if (c.evaluate(t).x * c.evaluate(t + 1e-7).x <= 0) cross.push_back(t);
  EXPECT_NEAR(1 / (2 * (cross[1] - cross[0])), c.frequency(0.5 * (cross[0] + cross[1])), 1e-3);
  EXPECT_NEAR(c.frequency(10), 11, 1e-12);
}

TEST(SteppedSine, StepsAreWholePeriodsAndTheSignalIsSmooth) {
  SteppedSineSettings s;
  s.amplitude = 2e-3;
  const SteppedSine u({2.0, 7.5}, s);
  ASSERT_EQ(u.steps().size(), 2u);
  for (const auto& st : u.steps()) {
    const double periods = (st.measure_end - st.measure_begin) * st.f;
    EXPECT_NEAR(periods, std::round(periods), 1e-9) << st.f;
    EXPECT_GE(periods, s.measure_periods);
    EXPECT_GE(st.measure_end - st.measure_begin, s.measure_time - 1e-12);
    EXPECT_GE(st.measure_begin - st.begin, s.settle_time + s.fade_periods / st.f - 1e-12);
  }
  EXPECT_DOUBLE_EQ(u.steps()[1].begin, u.steps()[0].end);
  EXPECT_DOUBLE_EQ(u.duration(), u.steps()[1].end);
  // Full amplitude while measured, rest at the step boundary.
  const auto& st = u.steps()[1];
  double peak = 0;
  for (double t = st.measure_begin; t < st.measure_end; t += 1e-4) peak = std::max(peak, std::abs(u.evaluate(t).x));
  EXPECT_NEAR(peak, 2e-3, 1e-8);
  const Reference b = u.evaluate(st.begin);
  EXPECT_EQ(b.x, 0.0);
  EXPECT_NEAR(u.evaluate(st.begin + 1e-7).dx, 0.0, 1e-9);
  expectDerivativesConsistent(u, {0.1, 1.0, st.begin + 0.05, st.measure_begin + 0.33, st.end - 0.1}, 1e-5);
  EXPECT_EQ(u.breakpoints().size(), 7u);
  EXPECT_THROW(SteppedSine({}), std::invalid_argument);
  EXPECT_THROW(SteppedSine({1.0, -2.0}), std::invalid_argument);
  SteppedSineSettings bad;
  bad.measure_periods = 0.5;
  EXPECT_THROW(SteppedSine({1.0}, bad), std::invalid_argument);
  EXPECT_THROW(SteppedSine::logarithmic(1.0, 0.5, 4), std::invalid_argument);
}
