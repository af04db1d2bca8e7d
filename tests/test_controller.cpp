// The sampled controller as a real loop runs it (docs/control.md, "The sampled-data
// loop"): the real interval since the last sample, a status instead of an exception, and
// a controller that copies.
#include <cablestiff/control/continuous_loop.hpp>
#include <cablestiff/control/controller.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace cablestiff;

namespace {

const Parameters<double> P;
constexpr double Ts = 1e-3;

// A torque-mode controller with the plant held at the pre-loaded rest and the filters
// displaced from their rest values by d1 (phi1d) and d2 (phi2d) [rad] at t = 0.
CascadeController<DriveMode::torque> displacedFilters(double d1, double d2) {
  CascadeController<DriveMode::torque> ctl(P, CascadeSettings{});
  const auto rest = preloadedRest(P, 30.0);
  const FilterState<double> c(rest.state[idx::phi1] + d1, rest.state[idx::phi2] + d2, 0.0);
  ctl.setState(0.0, rest.state, c, RestingReference{});
  return ctl;
}

}  // namespace

TEST(CascadeController, RealTimeStepAtRestHoldsTheHoldingCurrents) {
  CascadeController<DriveMode::torque> ctl(P, CascadeSettings{});
  const RestingReference rest;
  const auto r = preloadedRest(P, 30.0);
  ctl.initialise(0.0, Eigen::Vector3d(r.state.head<3>()), rest);
  EXPECT_NEAR(ctl.command().currents.i1, r.holding.i1, 1e-9);  // bumpless: holding currents at once
  EXPECT_NEAR(ctl.command().currents.i2, r.holding.i2, 1e-9);
  for (int k = 1; k <= 5; ++k) {
    const auto& cmd = ctl.step(k * Ts, Eigen::Vector3d(r.state.head<3>()), rest);
    EXPECT_TRUE(cmd.status.regular());
    EXPECT_NEAR(cmd.currents.i1, r.holding.i1, 1e-9);
    EXPECT_NEAR(cmd.currents.i2, r.holding.i2, 1e-9);
  }
}

// With the plant at rest both filters obey c' = -(kL / bL) (c - c_rest) (eqs. 24 and 33
// with e2 = 0): over a late sample h = 1.5 Ts the continuous solution decays by
// exp(-a h), a = kL / bL = 125.4 /s, the trapezoidal rule by (1 - a h / 2) / (1 + a h / 2),
// which differs from it by (a h)^3 / 12 = 5.5e-4 of the displacement. Stepping by Ts
// instead would miss by 5 % of it.
TEST(CascadeController, ALateSampleIsIntegratedOverItsRealInterval) {
  const double d1 = 0.01, d2 = 0.02, h = 1.5 * Ts, a = P.kL / P.bL;
  CascadeController<DriveMode::torque> ctl = displacedFilters(d1, d2);
  const auto rest = preloadedRest(P, 30.0);
  const DriveCommand& cmd = ctl.stepIdeal(h, rest.state, RestingReference{});
  EXPECT_TRUE(cmd.status.interval_off);
  EXPECT_FALSE(cmd.status.measurement_rejected);
  const double trapezoid = (1 - a * h / 2) / (1 + a * h / 2), exact = std::exp(-a * h);
  const double got1 = (ctl.filters()[0] - rest.state[idx::phi1]) / d1;
  const double got2 = (ctl.filters()[1] - rest.state[idx::phi2]) / d2;
  EXPECT_NEAR(got1, trapezoid, 1e-12);
  EXPECT_NEAR(got2, trapezoid, 1e-12);
  EXPECT_NEAR(got1, exact, 1.1 * std::pow(a * h, 3) / 12);
  EXPECT_NEAR(got2, exact, 1.1 * std::pow(a * h, 3) / 12);
  EXPECT_EQ(ctl.filters()[2], 0.0);  // e2 = 0: the integral stays
  EXPECT_EQ(ctl.lastSampleTime(), h);
}

TEST(CascadeController, TheIntervalIsFlaggedBeyondItsTolerance) {
  const auto rest = preloadedRest(P, 30.0);
  for (const double h : {0.95 * Ts, 1.05 * Ts, 1.0999 * Ts, 1.1001 * Ts, 0.5 * Ts, 2 * Ts}) {
    CascadeController<DriveMode::torque> ctl(P, CascadeSettings{});
    ctl.reset();
    const DriveCommand& cmd = ctl.step(h, Eigen::Vector3d(rest.state.head<3>()), RestingReference{});
    EXPECT_EQ(cmd.status.interval_off, std::abs(h - Ts) > 0.1 * Ts) << h;
  }
}

TEST(CascadeController, ASampleThatDoesNotAdvanceComputesNothing) {
  CascadeController<DriveMode::torque> ctl = displacedFilters(0.01, 0.02);
  const auto rest = preloadedRest(P, 30.0);
  const Eigen::Vector3d q = rest.state.head<3>();
  const double i1 = ctl.step(Ts, q, RestingReference{}).currents.i1;
  const FilterState<double> c = ctl.filters();
  const Eigen::Matrix<double, 6, 1> est = ctl.observer().estimate();
  for (const double t : {Ts, 0.5 * Ts, std::numeric_limits<double>::quiet_NaN()}) {
    const DriveCommand& cmd = ctl.step(t, q, RestingReference{});
    EXPECT_TRUE(cmd.status.sample_repeated) << t;
    EXPECT_EQ(cmd.currents.i1, i1);
    EXPECT_EQ(ctl.filters(), c);
    EXPECT_EQ(ctl.observer().estimate(), est);
  }
  EXPECT_TRUE(ctl.step(2 * Ts, q, RestingReference{}).status.regular());
}

// A measurement with a non-finite component is not used: the observer predicts alone, as
// the same observer does when predicting over the interval by itself.
TEST(CascadeController, ANonFiniteMeasurementIsRejectedNotThrown) {
  CascadeController<DriveMode::torque> ctl = displacedFilters(0.01, 0.02);
  LuenbergerObserver<DriveMode::torque> alone = ctl.observer();
  const auto rest = preloadedRest(P, 30.0);
  IntervalInputs<DriveMode::torque> in;
  for (int i = 0; i < 3; ++i) in.cart[i] = CartInput<double>{}, in.drive[i] = ctl.command().currents;
  alone.predict(in, Ts);
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    CascadeController<DriveMode::torque> c = ctl;
    const DriveCommand& cmd = c.step(Ts, Eigen::Vector3d(rest.state[0], bad, rest.state[2]), RestingReference{});
    EXPECT_TRUE(cmd.status.measurement_rejected);
    EXPECT_EQ(c.observer().estimate(), alone.estimate());
    EXPECT_TRUE(std::isfinite(cmd.currents.i1) && std::isfinite(cmd.currents.i2));
  }
}

// A copy is a separate controller: stepped alike, both give bit-identical commands;
// stepping one leaves the other as it was.
TEST(CascadeController, CopiesAreIndependentControllers) {
  const MoveSequence traj = defaultMoves();
  CascadeController<DriveMode::position> a(P, CascadeSettings{});
  a.initialise(0.0, traj);
  for (int k = 1; k <= 300; ++k) a.step(k * Ts, Eigen::Matrix<double, 1, 1>(0.9 * traj.evaluate(k * Ts).x), traj);
  CascadeController<DriveMode::position> b = a;
  const CascadeController<DriveMode::position> frozen = a;
  for (int k = 301; k <= 600; ++k) {
    const Eigen::Matrix<double, 1, 1> q(0.9 * traj.evaluate(k * Ts).x);
    EXPECT_EQ(a.step(k * Ts, q, traj).servo.dphi1, b.step(k * Ts, q, traj).servo.dphi1);
  }
  EXPECT_EQ(a.filters(), b.filters());
  EXPECT_NE(frozen.filters(), a.filters());
  EXPECT_EQ(frozen.lastSampleTime(), 300 * Ts);
  CascadeController<DriveMode::position> moved = std::move(b);
  EXPECT_EQ(moved.filters(), a.filters());
}

// A late sample is predicted in pieces of at most Ts (here two of 0.75 Ts) and corrected
// once at its end: the same as the observer stepped by hand over those pieces.
TEST(CascadeController, ALateSampleIsPredictedInPiecesOfAtMostTs) {
  CascadeController<DriveMode::torque> ctl = displacedFilters(0.01, 0.02);
  LuenbergerObserver<DriveMode::torque> alone = ctl.observer();
  const auto rest = preloadedRest(P, 30.0);
  const Eigen::Vector3d q(rest.state[0] + 1e-4, rest.state[1], rest.state[2] + 1e-6);
  IntervalInputs<DriveMode::torque> in;
  for (int i = 0; i < 3; ++i) in.cart[i] = CartInput<double>{}, in.drive[i] = ctl.command().currents;
  alone.predict(in, 0.75 * Ts);
  alone.step(q, in, 0.75 * Ts);
  ctl.step(1.5 * Ts, q, RestingReference{});
  EXPECT_EQ(ctl.observer().estimate(), alone.estimate());
}

TEST(CascadeController, WhatTheLawsCannotUseIsFlaggedNotThrown) {
  const auto rest = preloadedRest(P, 30.0);
  const Eigen::Vector3d q = rest.state.head<3>();
  {  // a time that is not finite
    CascadeController<DriveMode::torque> ctl(P, CascadeSettings{});
    EXPECT_TRUE(ctl.step(INFINITY, q, RestingReference{}).status.sample_repeated);
    EXPECT_TRUE(ctl.step(Ts, q, RestingReference{}).status.regular());
  }
  {  // a finite spike past the drives: rejected like a NaN
    CascadeController<DriveMode::torque> ctl(P, CascadeSettings{});
    const DriveCommand& cmd = ctl.step(Ts, Eigen::Vector3d(q[0], q[1], 1e6), RestingReference{});
    EXPECT_TRUE(cmd.status.measurement_rejected);
    EXPECT_TRUE(std::isfinite(cmd.currents.i1) && std::isfinite(cmd.currents.i2));
  }
  {  // an estimate the laws cannot use: the step is undone, the command held
    CascadeController<DriveMode::torque> ctl(P, CascadeSettings{});
    const double i1 = ctl.command().currents.i1;
    Eigen::Matrix<double, 6, 1> bad = rest.state;
    bad[idx::xn] = std::numeric_limits<double>::quiet_NaN();
    ctl.observer().setEstimate(bad);
    const DriveCommand& cmd = ctl.step(Ts, q, RestingReference{});
    EXPECT_TRUE(cmd.status.estimate_invalid);
    EXPECT_EQ(cmd.currents.i1, i1);
    EXPECT_EQ(ctl.lastSampleTime(), 0.0);
  }
}

TEST(CascadeController, AnObserverForAnotherSamplePeriodIsRejected) {
  CascadeSettings s;
  LuenbergerObserver<DriveMode::torque> continuous(P, ObserverPoles{}, 30.0);  // Ts = 0
  EXPECT_THROW((CascadeController<DriveMode::torque>(P, s, continuous)), std::invalid_argument);
  LuenbergerObserver<DriveMode::torque> sampled(P, ObserverPoles{}, 30.0, s.sample_period);
  EXPECT_NO_THROW((CascadeController<DriveMode::torque>(P, s, sampled)));
}

TEST(CascadeController, ANegativeIntervalToleranceIsRejected) {
  CascadeSettings s;
  s.interval_tolerance = -0.1;
  EXPECT_THROW(CascadeController<DriveMode::torque>(P, s), std::invalid_argument);
}

// Position mode at the command (ServoReading::command): at every sample the laws saw the
// drives at the filter states with their own rates, and the filter step is the implicit
// trapezoid of the filter equation with those drives at both ends,
// c_k = c_{k-1} + h/2 (f(c_{k-1}, m_{k-1}, r_{k-1}+) + f(c_k, m_k(c_k), r_k-)), evaluated
// here with the public filterRates; the residual is the iteration's round-off (measured
// 1.6e-17 of the state), held to its stopping tolerance, 1e-14. The previous ramp's end
// reading does not satisfy it (2.4e-5).
TEST(CascadeController, PositionModeAtTheCommandSolvesTheTrapezoidWithTheDrivesAtTheFilters) {
  const MoveSequence traj = defaultMoves();
  for (ServoReading reading : {ServoReading::command, ServoReading::rampEnd}) {
    CascadeSettings s;
    s.servo_reading = reading;
    CascadeController<DriveMode::position> ctl(P, s);
    ctl.initialise(0.0, traj);
    double worst = 0;
    for (int k = 1; k <= 700; ++k) {
      const double t = k * Ts;
      const FilterState<double> c0 = ctl.filters();
      const FilterState<double> f0 = ctl.lastOutput().rates;
      ctl.step(t, Eigen::Matrix<double, 1, 1>(0.9 * traj.evaluate(t).x), traj);
      const FilterState<double> c = ctl.filters();
      const CascadeOutput<double>& out = ctl.lastOutput();
      if (reading == ServoReading::command) {
        EXPECT_EQ(out.seen[idx::phi1], c[0]);
        EXPECT_EQ(out.seen[idx::phi2], c[1]);
        EXPECT_EQ(out.seen[idx::dphi1], out.rates[0]);
        EXPECT_EQ(out.seen[idx::dphi2], out.rates[1]);
      }
      PlantState<double> m = out.seen;  // the tip estimate at t_k; its drives replaced
      const FilterState<double> f1 =
          filterRates(ctl.model(), c, m, referenceAs<double>(traj.evaluate(t, Side::left)), true);
      const FilterState<double> residual = c - c0 - Ts / 2 * (f0 + f1);
      worst = std::max(worst, (residual.array().abs() / c.array().abs().max(1.0)).maxCoeff());
    }
    std::printf("%s: largest relative trapezoid residual with the drives at the filters %.3e\n",
                reading == ServoReading::command ? "command" : "ramp end", worst);
    if (reading == ServoReading::command) {
      EXPECT_LT(worst, 1e-14);
    } else {
      EXPECT_GT(worst, 1e-6);
    }
  }
}
