// Closed loop, fast checks: the derivative chain, the observer's convergence, slack
// recording, recorders and laws of one's own, and bad input (the long scenario figures
// are in test_scenarios.cpp).
#include <cablestiff/analysis/compliance.hpp>
#include <cablestiff/analysis/feasibility.hpp>
#include <cablestiff/analysis/law_linearization.hpp>
#include <cablestiff/analysis/variants.hpp>
#include <cablestiff/sim/closed_loop.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

using namespace cablestiff;

namespace {
const Parameters<double> P;
}

TEST(Cascade, SecondDerivativesAreExactAlongTheFlow) {
  // Continuous torque loop with exact model and ideal measurement: the model's flow is the
  // true flow, so phi_d'' must equal the time derivative of phi_d' along the solution.
  ClosedLoopOptions o;
  o.continuous = true;
  o.ideal_measurement = true;
  const MoveSequence traj = defaultMoves(MoveProfile::c3);
  const CascadeModel<double> model(P, ControlGains{}, 30.0);
  const ContinuousTorqueLoop<MoveSequence> loop{P, model, LuenbergerObserver<DriveMode::torque>(P, ObserverPoles{}, 30.0),
                                                &traj, true};
  const double h = 1e-5;
  {
    for (double t : {0.23, 0.27, 0.75, 0.86}) {
      const auto out = integrate(loop, 0.0, Eigen::Matrix<double, 15, 1>(initialLoopState(P, o)),
                                 {t - h, t, t + h}, traj.breakpoints(), o.integrator);
      const auto at = [&](int j) {
        const auto& x = out.x[j];
        return evaluateCascade(model, FilterState<double>(x.template segment<3>(6)),
                               PlantState<double>(x.template head<6>()),
                               referenceAs<double>(traj.evaluate(out.t[j])), DriveMode::torque, false);
      };
      const auto mid = at(1);
      const double fd1 = (at(2).rates[0] - at(0).rates[0]) / (2 * h);
      const double fd2 = (at(2).rates[1] - at(0).rates[1]) / (2 * h);
      EXPECT_NEAR(mid.ddphi1d, fd1, 1e-5 * std::abs(mid.ddphi1d) + 1e-6) << "t = " << t;
      EXPECT_NEAR(mid.ddphi2d, fd2, 1e-5 * std::abs(mid.ddphi2d) + 1e-6) << "t = " << t;
    }
  }
}

class ObserverConvergence : public ::testing::TestWithParam<bool> {};

TEST_P(ObserverConvergence, FromAWrongInitialEstimate) {
  ClosedLoopOptions o;
  o.continuous = GetParam();
  o.duration = 0.15;  // the reference rests until 0.2 s
  Eigen::VectorXd x0 = initialLoopState(P, o);
  x0[9 + idx::xn] += 2e-4;     // estimate 0.2 mm off
  x0[9 + idx::phi1] += 5e-3;   // and 5 mrad
  x0[9 + idx::dxn] -= 0.01;
  o.initial_state = x0;
  const ClosedLoopResult r = simulate(P, defaultMoves(), o);
  const std::size_t n = r.t.size() - 1;
  EXPECT_GT(std::abs(r.estimate[idx::xn][0] - r.x_n[0]), 1e-4);
  EXPECT_LT(std::abs(r.estimate[idx::xn][n] - r.x_n[n]), 1e-9);
  EXPECT_LT(std::abs(r.estimate[idx::phi1][n] - r.phi1[n]), 1e-8);
  // The tracking error the wrong start causes decays too (slowest loop pole -2.9 rad/s).
  EXPECT_LT(std::abs(r.error[n]), 0.2 * r.peakError());
}

INSTANTIATE_TEST_SUITE_P(ContinuousAndSampled, ObserverConvergence, ::testing::Values(true, false),
                         [](const auto& info) { return std::string(info.param ? "Continuous" : "Sampled"); });

// The zero crossing of a recorded force between records i-1 and i, linearly interpolated.
double interpolatedCrossing(const std::vector<double>& t, const std::vector<double>& F, std::size_t i) {
  return t[i - 1] + (t[i] - t[i - 1]) * F[i - 1] / (F[i - 1] - F[i]);
}

class SlackEvents : public ::testing::TestWithParam<bool> {};

TEST_P(SlackEvents, LowPreloadSlackensACableAtTheRootOfItsForce) {
  // F2d = 0.2 N: the moves swing the cable forces by about 0.5 N. The slack intervals come
  // from root finding on the elastic forces; records every 0.1 ms bracket each end, and
  // the linear interpolation of the recorded force puts the crossing within 2 us of it.
  ClosedLoopOptions o;
  o.continuous = GetParam();
  o.controller.F2d = 0.2;
  o.record_period = 1e-4;
  const ClosedLoopResult r = simulate(P, defaultMoves(), o);
  ASSERT_FALSE(r.slack.empty());
  for (std::size_t k = 0; k < r.slack.size(); ++k) {
    const SlackInterval& s = r.slack[k];
    ASSERT_TRUE(s.cable == 1 || s.cable == 2);
    EXPECT_LT(s.t_begin, s.t_end);
    if (k) {
      EXPECT_LE(r.slack[k - 1].t_begin, s.t_begin);
    }
    const std::vector<double>& F = s.cable == 1 ? r.F1 : r.F2;
    for (double edge : {s.t_begin, s.t_end}) {
      if (edge >= r.t.back()) continue;
      const std::size_t i = std::upper_bound(r.t.begin(), r.t.end(), edge) - r.t.begin();
      ASSERT_GT(i, 0u);
      EXPECT_NE(F[i - 1] > 0, F[i] > 0) << "cable " << s.cable << " at " << edge;
      EXPECT_NEAR(interpolatedCrossing(r.t, F, i), edge, 2e-6) << "cable " << s.cable;
    }
    for (std::size_t i = 0; i < r.t.size(); ++i)
      if (r.t[i] > s.t_begin && r.t[i] < s.t_end) {
        EXPECT_LE(F[i], 0.0) << "t = " << r.t[i];
      }
  }
  std::printf("%s loop, F2d = 0.2 N: %zu slack intervals, the first cable %d %.7f-%.7f s\n",
              o.continuous ? "continuous" : "sampled", r.slack.size(), r.slack.front().cable,
              r.slack.front().t_begin, r.slack.front().t_end);
  // The feasibility report finds the first slack record right after the event.
  const Feasibility f = feasibility(r);
  EXPECT_FALSE(f.cablesStayTaut());
  EXPECT_EQ(f.first_slack_cable, r.slack.front().cable);
  EXPECT_GE(f.first_slack_t, r.slack.front().t_begin);
  EXPECT_LE(f.first_slack_t, r.slack.front().t_begin + o.record_period);
  o.throw_on_slack = true;
  try {
    simulate(P, defaultMoves(), o);
    FAIL() << "no exception";
  } catch (const SlackCableError& e) {
    EXPECT_EQ(e.time(), r.slack.front().t_begin);
    EXPECT_EQ(e.cable(), r.slack.front().cable);
  }
}

TEST_P(SlackEvents, TensionOnlyCablesNeverPushAndReportTheirSlack) {
  Parameters<double> plant = P;
  plant.cable_law = CableLaw::tensionOnly;
  ClosedLoopOptions o;
  o.controller_model = P;  // the controller's model keeps bilateral cables
  o.continuous = GetParam();
  o.controller.F2d = 0.2;
  const ClosedLoopResult r = simulate(plant, defaultMoves(), o);
  ASSERT_FALSE(r.slack.empty());
  EXPECT_GE(ClosedLoopResult::minOf(r.F1), 0.0);
  EXPECT_GE(ClosedLoopResult::minOf(r.F2), 0.0);
  std::size_t slack_records = 0;
  for (const SlackInterval& s : r.slack)
    for (std::size_t i = 0; i < r.t.size(); ++i)
      if (r.t[i] > s.t_begin && r.t[i] < s.t_end) {
        EXPECT_EQ(s.cable == 1 ? r.F1[i] : r.F2[i], 0.0) << "t = " << r.t[i];
        ++slack_records;
      }
  EXPECT_GT(slack_records, 0u);
  std::printf("tension-only, %s loop: %zu slack intervals (%zu records slack), min F1 %.3g N, min F2 %.3g N\n",
              o.continuous ? "continuous" : "sampled", r.slack.size(), slack_records,
              ClosedLoopResult::minOf(r.F1), ClosedLoopResult::minOf(r.F2));
}

INSTANTIATE_TEST_SUITE_P(ContinuousAndSampled, SlackEvents, ::testing::Values(true, false),
                         [](const auto& info) { return std::string(info.param ? "Continuous" : "Sampled"); });

TEST(ClosedLoop, BadSamplePeriodAndInitialStateThrow) {
  ClosedLoopOptions o;
  for (double Ts : {0.0, -1e-3, std::nan(""), std::numeric_limits<double>::infinity()}) {
    o.controller.sample_period = Ts;
    EXPECT_THROW(simulate(P, defaultMoves(), o), std::invalid_argument) << Ts;
  }
  o = ClosedLoopOptions{};
  o.initial_state = Eigen::VectorXd::Zero(4);
  EXPECT_THROW(simulate(P, defaultMoves(), o), std::invalid_argument);
  o = ClosedLoopOptions{};
  o.controller.gains.tcp.omega = -60;
  EXPECT_THROW(simulate(P, defaultMoves(), o), std::invalid_argument);
  o = ClosedLoopOptions{};
  o.record_period = 0;
  EXPECT_THROW(simulate(P, defaultMoves(), o), std::invalid_argument);
}

// A controller of one's own that is the cascade behind the SampledControllerCheck
// interface alone: the loop must run it exactly as it runs the cascade (the same plant
// records bit for bit), with the cascade's internals not recorded.
template <DriveMode Mode>
class WrappedCascade {
 public:
  static constexpr DriveMode mode = Mode;
  using Measurement = typename CascadeController<Mode>::Measurement;
  WrappedCascade(const Parameters<double>& model, const CascadeSettings& s) : c_(model, s) {}
  template <class Traj>
  void initialise(double t0, const Measurement&, const Traj& traj) {
    c_.setState(t0, c_.observer().restState(), restFilters(), traj);
  }
  template <class Traj>
  const DriveCommand& step(double t, const Measurement& q, const Traj& traj) {
    return c_.step(t, q, traj);
  }
  const DriveCommand& command() const { return c_.command(); }
  double samplePeriod() const { return c_.samplePeriod(); }

 private:
  FilterState<double> restFilters() const {
    const auto rest = preloadedRest(c_.model().p, c_.settings().F2d);
    return {rest.state[idx::phi1], rest.state[idx::phi2], 0.0};
  }
  CascadeController<Mode> c_;
};

TEST(ClosedLoop, AControllerOfOnesOwnRunsAsTheCascadeDoes) {
  for (DriveMode mode : {DriveMode::torque, DriveMode::position}) {
    ClosedLoopOptions o;
    o.mode = mode;
    o.sensors.position_noise = 1e-7;  // the same seeded noise in both runs
    const ClosedLoopResult cascade = simulate(P, defaultMoves(), o);
    ClosedLoopResult own;
    if (mode == DriveMode::torque) {
      WrappedCascade<DriveMode::torque> c(P, o.controller);
      own = simulate(P, defaultMoves(), c, o);
    } else {
      WrappedCascade<DriveMode::position> c(P, o.controller);
      own = simulate(P, defaultMoves(), c, o);
    }
    ASSERT_EQ(own.t.size(), cascade.t.size());
    EXPECT_EQ(own.x_n, cascade.x_n);
    EXPECT_EQ(own.F1, cascade.F1);
    EXPECT_EQ(own.phi1, cascade.phi1);
    EXPECT_TRUE(std::isnan(own.phi1d.back()) && std::isnan(own.estimate[2].back()));
  }
}

TEST(ClosedLoop, AControllerOfOnesOwnIsRefusedWhatOnlyTheCascadeHas) {
  ClosedLoopOptions o;
  WrappedCascade<DriveMode::torque> c(P, o.controller);
  o.continuous = true;
  EXPECT_THROW(simulate(P, defaultMoves(), c, o), std::invalid_argument);
  o.continuous = false;
  o.ideal_measurement = true;
  EXPECT_THROW(simulate(P, defaultMoves(), c, o), std::invalid_argument);
}

// A reference whose acceleration and jerk turn NaN at 50.5 ms (the cart, which follows its
// position and velocity, does not see them): the controller's first non-finite command is
// at the 51 ms sample, and the run ends there naming it.
struct ReferenceTurningNaN {
  Reference evaluate(double t, Side = Side::right) const {
    Reference r{};
    if (t > 0.0505) r.ddx = r.dddx = std::nan("");
    return r;
  }
  std::vector<double> breakpoints() const { return {}; }
  double duration() const { return 0.1; }
};

TEST(ClosedLoop, ANonFiniteCommandEndsTheRunNamingItsTime) {
  for (DriveMode mode : {DriveMode::torque, DriveMode::position}) {
    ClosedLoopOptions o;
    o.mode = mode;
    try {
      simulate(P, ReferenceTurningNaN{}, o);
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("at t = 0.051 s"), std::string::npos) << what;
      EXPECT_NE(what.find(mode == DriveMode::torque ? "currents are not finite" : "servo command is not finite"),
                std::string::npos) << what;
    }
  }
}

// A recorder of one's own is handed what the default recorder (ClosedLoopResult) keeps,
// record for record, and with sample() every controller step of the sampled loop with
// the measurement it got: exact sensors read the plant's x_n, which the record at the
// same instant holds.
TEST(Recorder, SeesEveryRecordAndEverySample) {
  struct Mine {
    std::vector<double> t, x_n, F1, i1, f_hat, sample_t, measured_xn;
    void operator()(const LoopRecord& r) {
      t.push_back(r.t);
      x_n.push_back(r.plant[idx::xn]);
      F1.push_back(r.forces.left.force);
      i1.push_back(r.currents.i1);
      f_hat.push_back(r.f_tip_estimate);
    }
    void sample(const SampleRecord& s) {
      sample_t.push_back(s.t);
      measured_xn.push_back(s.measured[s.measured.size() - 1]);  // x_n is last in both modes
    }
  };
  for (bool continuous : {false, true}) {
    ClosedLoopOptions o;
    o.continuous = continuous;
    o.duration = 0.2;  // records every 1 ms, at the samples
    const ClosedLoopResult ref = simulate(P, defaultMoves(), o);
    Mine mine;
    const std::vector<SlackInterval> slack = simulate(P, defaultMoves(), o, mine);
    EXPECT_TRUE(slack.empty());
    EXPECT_EQ(mine.t, ref.t);
    EXPECT_EQ(mine.x_n, ref.x_n);
    EXPECT_EQ(mine.F1, ref.F1);
    EXPECT_EQ(mine.i1, ref.i1);
    ASSERT_EQ(mine.f_hat.size(), ref.t.size());
    EXPECT_TRUE(std::isnan(mine.f_hat.back()));  // the plain observer estimates no tip force
    if (continuous) {
      EXPECT_TRUE(mine.sample_t.empty());
      continue;
    }
    ASSERT_EQ(mine.sample_t.size(), 200u);  // 0.2 s at Ts = 1 ms, the first at 1 ms
    for (std::size_t k = 0; k < 200; ++k) {  // the sample at (k + 1) ms and the record there
      EXPECT_EQ(mine.sample_t[k], ref.t[k + 1]);
      EXPECT_EQ(mine.measured_xn[k], ref.x_n[k + 1]) << "t = " << ref.t[k + 1];
    }
  }
}

// The continuous loop hands each record over as the integrator reaches it and keeps no
// state series: a recorder that ends the run at its 10th record has seen progress told 9
// times (progress follows each record), not the whole run's 1701.
TEST(Recorder, TheContinuousLoopRecordsAsItIntegrates) {
  struct Stop {};
  ClosedLoopOptions o;
  o.continuous = true;
  int progress = 0, records = 0;
  o.progress = [&](double) { ++progress; };
  const auto stopAtTen = [&](const LoopRecord&) {
    if (++records == 10) throw Stop{};
  };
  EXPECT_THROW(simulate(P, defaultMoves(), o, stopAtTen), Stop);
  EXPECT_EQ(records, 10);
  EXPECT_EQ(progress, 9);
}

// The paper's cascade with its Luenberger observer written as a continuous law of one's
// own from the library's public pieces (docs/control.md, "The continuous loop"): its
// states are the filters and the estimate, its rate the cascade's and the observer's.
struct CascadeAsLaw {
  static constexpr DriveMode mode = DriveMode::torque;
  static constexpr int size = 9;
  using Obs = LuenbergerObserver<DriveMode::torque>;
  CascadeModel<double> model{P, ControlGains{}, 30.0};
  Obs observer{P, ObserverPoles{}, 30.0};
  template <class S>
  DriveCurrents<S> rate(double, const Eigen::Matrix<S, 9, 1>& c, const Eigen::Matrix<S, 3, 1>& q,
                        const ReferenceOf<S>& r, Eigen::Matrix<S, 9, 1>& dc) const {
    const auto& m = modelAs<S>(model);
    const Eigen::Matrix<S, 6, 1> est = c.template tail<6>();
    const PlantState<S> xm = Obs::modelState(est);
    const CascadeOutput<S> out = evaluateCascade(m, FilterState<S>(c.template head<3>()), xm, r, mode, false);
    const PlantState<S> model_rates =
        torqueModeRhs(m.p, xm, out.forces, Obs::withTipForce(CartInput<S>{r.x, r.dx, S(0)}, est), out.currents);
    dc.template head<3>() = out.rates;
    dc.template tail<6>() = observer.rate(Eigen::Matrix<S, 6, 1>(model_rates), est, q);
    return out.currents;
  }
  Eigen::Matrix<double, 9, 1> restState() const { return initialLoopState(P, LoopSettings{}).tail<9>(); }
};

// The continuous loop of a law of one's own runs the cascade written as a law exactly as
// the library's continuous loop runs it (the same operations in the same order: every
// record bit for bit), and linearises to the same Jacobian and compliance.
TEST(ContinuousLaw, TheCascadeAsALawRunsAndLinearisesAsTheLibrarysLoop) {
  ClosedLoopOptions o;
  o.continuous = true;
  o.duration = 0.4;
  const ClosedLoopResult ref = simulate(P, defaultMoves(), o);
  const ClosedLoopResult law = simulate(P, defaultMoves(), CascadeAsLaw{}, o);
  EXPECT_TRUE(law.continuous);
  EXPECT_EQ(law.t, ref.t);
  EXPECT_EQ(law.x_n, ref.x_n);
  EXPECT_EQ(law.phi1, ref.phi1);
  EXPECT_EQ(law.i1, ref.i1);
  EXPECT_EQ(law.i2, ref.i2);
  EXPECT_EQ(law.F2, ref.F2);
  EXPECT_TRUE(std::isnan(law.phi1d.back()));  // a law's internals are its own
  const Eigen::VectorXd rest = loopEquilibrium(P, o);
  const Eigen::VectorXd law_rest = lawLoopEquilibrium(P, CascadeAsLaw{}, initialLoopState(P, o));
  EXPECT_LT((law_rest - rest).lpNorm<Eigen::Infinity>(), 1e-14);  // Newton's stopping tolerance
  const Eigen::MatrixXd A = linearizeLoop(P, o, rest), A_law = linearizeLawLoop(P, CascadeAsLaw{}, rest);
  EXPECT_EQ(A_law, A);
  const LinearModel c = closedLoopComplianceModel(P, o, rest), c_law = lawComplianceModel(P, CascadeAsLaw{}, rest);
  for (double f : {0.0, 5.0, 30.0, 200.0}) EXPECT_EQ(c_law.at(f), c.at(f)) << f << " Hz";
}

// A position-mode law without states that holds the servos at the pre-loaded rest angles
// is the pre-stressed stand with its drives locked, which analysis/compliance.hpp models
// by its own linearisation (linearize.hpp's locked cables) and excite() integrates as its
// own system: both reach the position-mode equations with the same arguments, so the
// compliance and the run agree bit for bit (a law's loop that mislaid a state, the
// command or the tip-force column would not).
struct HoldTheDrives {
  static constexpr DriveMode mode = DriveMode::position;
  static constexpr int size = 0;
  double phi1, phi2;  // [rad]
  template <class S>
  DriveMotion<S> rate(double, const Eigen::Matrix<S, 0, 1>&, const Eigen::Matrix<S, 1, 1>&, const ReferenceOf<S>&,
                      Eigen::Matrix<S, 0, 1>&) const {
    return {S(phi1), S(0), S(phi2), S(0)};
  }
  Eigen::Matrix<double, 0, 1> restState() const { return {}; }
};

TEST(ContinuousLaw, HoldingTheServosIsThePrestressedStand) {
  const auto rest = preloadedRest(P, 30.0);
  const HoldTheDrives hold{rest.state[idx::phi1], rest.state[idx::phi2]};
  const LinearModel locked = complianceModel(Variant::prestressed, P);
  const LinearModel law = lawComplianceModel(P, hold, Eigen::Vector2d::Zero());
  for (double f : {0.0, 1.0, 10.0, 19.0, 50.0, 200.0}) EXPECT_EQ(law.at(f), locked.at(f)) << f << " Hz";
  const LogChirp chirp;
  ClosedLoopOptions o;
  o.duration = 2.0;
  const ClosedLoopResult run = simulate(P, chirp, hold, o);
  const Series ex = excite(Variant::prestressed, P, chirp, o);
  EXPECT_EQ(run.x_n, ex["x_n"]);
  EXPECT_EQ(run.F1, ex["F1"]);
  EXPECT_TRUE(std::isnan(run.i1.back()));  // ideal servos: no currents
}

// A law whose currents turn NaN after 50 ms: the run ends at the first evaluation past it
// with the time and the command, not with an integrator failure.
struct HoldThenFail {
  static constexpr DriveMode mode = DriveMode::torque;
  static constexpr int size = 0;
  DriveCurrents<double> hold;
  template <class S>
  DriveCurrents<S> rate(double t, const Eigen::Matrix<S, 0, 1>&, const Eigen::Matrix<S, 3, 1>&, const ReferenceOf<S>&,
                        Eigen::Matrix<S, 0, 1>&) const {
    return {S(hold.i1), S(t > 0.05 ? std::nan("") : hold.i2)};
  }
  Eigen::Matrix<double, 0, 1> restState() const { return {}; }
};

// What only the cascade has, or a sampled loop, is refused rather than ignored; so is a
// start of the wrong size.
TEST(ContinuousLaw, TheCascadesOptionsAndABadStartAreRefused) {
  const HoldThenFail law{preloadedRest(P, 30.0).holding};
  const auto refused = [&](const ClosedLoopOptions& o) {
    EXPECT_THROW(simulate(P, restingReference(), law, o), std::invalid_argument);
  };
  ClosedLoopOptions o;
  o.duration = 0.01;
  o.sensors.position_noise = 1e-6;
  refused(o);
  o = ClosedLoopOptions{};
  o.controller.current_limit1 = 5;
  refused(o);
  o = ClosedLoopOptions{};
  o.ideal_measurement = true;
  refused(o);
  o = ClosedLoopOptions{};
  o.controller_model = P;
  refused(o);
  o = ClosedLoopOptions{};
  o.initial_state = Eigen::VectorXd::Zero(7);  // the loop has the plant's 6
  refused(o);
  EXPECT_THROW(lawLoopEquilibrium(P, law, Eigen::VectorXd::Zero(7)), std::invalid_argument);
}

TEST(ContinuousLaw, ANonFiniteCommandEndsTheRunNamingItsTime) {
  ClosedLoopOptions o;
  o.duration = 0.1;
  o.integrator.max_step = 1e-4;  // [s]: the first evaluation past 50 ms is within 0.1 ms of it
  const HoldThenFail law{preloadedRest(P, 30.0).holding};
  try {
    simulate(P, restingReference(), law, o);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    const double t = std::stod(m.substr(m.find("at t = ") + 7));
    EXPECT_GT(t, 0.05) << m;
    EXPECT_LE(t, 0.05 + 1e-4) << m;
    EXPECT_NE(m.find("s the law's command is not finite: i1 = "), std::string::npos) << m;
    EXPECT_NE(m.find("i2 = nan A"), std::string::npos) << m;
  }
}

TEST(Feasibility, ExtremaWithTheirTimesOverTheFiniteEntries) {
  const std::vector<double> t{0.0, 0.1, 0.2, 0.3, 0.4};
  const std::vector<double> F1{3.0, 2.0, 2.5, -1.0, 4.0}, F2{5.0, 5.0, 4.0, 6.0, 7.0};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> i1{1.0, -7.0, 2.0, nan, 3.0}, i2(5, nan);
  const Feasibility f = feasibility(t, F1, F2, i1, i2);
  EXPECT_EQ(f.F1_min.value, -1.0);
  EXPECT_EQ(f.F1_min.t, 0.3);
  EXPECT_EQ(f.F2_min.value, 4.0);
  EXPECT_EQ(f.F2_min.t, 0.2);
  EXPECT_EQ(f.i1_peak.value, 7.0);
  EXPECT_EQ(f.i1_peak.t, 0.1);
  EXPECT_TRUE(std::isnan(f.i2_peak.value));  // no currents (ideal servos)
  EXPECT_EQ(f.first_slack_t, 0.3);
  EXPECT_EQ(f.first_slack_cable, 1);
  EXPECT_TRUE(f.withinCurrents(7.0, 1.0));
  EXPECT_FALSE(f.withinCurrents(6.9, 1.0));
  EXPECT_THROW(feasibility(t, F1, F2, i1, std::vector<double>(4, 0.0)), std::invalid_argument);
}

TEST(ClosedLoop, SensorNoiseAddsBoundedErrorAndTheObserverStaysStable) {
  // White x_n noise of 1 um and 10 um (the same seed: one sequence, scaled), sampled loop,
  // default moves. Stable: with 17-bit encoders the estimate error stays below the noise
  // level. Linear: with exact encoders the error the noise adds to the noise-free run's,
  // e - e0, scales with the noise, so its mean square grows 100-fold for 10x the noise;
  // measured 99.995 (torque) and 100.000 (position), the departure the cable geometry's
  // nonlinearity over 10 um: held to 0.05.
  for (DriveMode mode : {DriveMode::torque, DriveMode::position}) {
    const double sigma[3] = {0.0, 1e-6, 1e-5};
    std::vector<double> e[3];
    for (int k = 0; k < 3; ++k) {
      ClosedLoopOptions o;
      o.mode = mode;
      o.sensors.position_noise = sigma[k];
      e[k] = simulate(P, defaultMoves(), o).error;
      if (!k) continue;
      o.sensors.encoder_counts = 131072.0;
      const ClosedLoopResult r = simulate(P, defaultMoves(), o);
      double e2 = 0, peak = 0;
      for (std::size_t i = 0; i < r.t.size(); ++i) {
        const double d = r.estimate[2][i] - r.x_n[i];
        e2 += d * d;
        peak = std::max(peak, std::abs(d));
      }
      std::printf("%s, x_n noise %.0e m, 17-bit encoders: peak error %.4e m, RMS %.4e m; x_n estimate error RMS "
                  "%.3e m, peak %.3e m\n",
                  mode == DriveMode::torque ? "torque" : "position", sigma[k], r.peakError(), r.rmsError(),
                  std::sqrt(e2 / r.t.size()), peak);
      EXPECT_LT(std::sqrt(e2 / r.t.size()), sigma[k]);
      EXPECT_LT(peak, 3 * sigma[k]);
    }
    double ms1 = 0, ms2 = 0;
    for (std::size_t i = 0; i < e[0].size(); ++i) {
      ms1 += (e[1][i] - e[0][i]) * (e[1][i] - e[0][i]);
      ms2 += (e[2][i] - e[0][i]) * (e[2][i] - e[0][i]);
    }
    std::printf("%s: mean square of the added error grows %.4f-fold for 10x the noise\n",
                mode == DriveMode::torque ? "torque" : "position", ms2 / ms1);
    EXPECT_NEAR(ms2 / ms1, 100.0, 0.05) << "mean-square growth for 10x the noise";
  }
  ClosedLoopOptions c;
  c.continuous = true;
  c.sensors.position_noise = 1e-6;
  EXPECT_THROW(simulate(P, defaultMoves(), c), std::invalid_argument);
  c.continuous = false;
  c.sensors.position_noise = -1;
  EXPECT_THROW(simulate(P, defaultMoves(), c), std::invalid_argument);
}

TEST(ClosedLoop, CurrentLimitSaturatesIsReportedAndTheIntegralDoesNotWindUp) {
  // Drive 1 holds the pre-load with 2.0 A and needs 2.57 A on the default moves; limit it
  // to 2.2 A. After the last saturation (1.399 s) the loop with anti-windup recovers.
  const auto lateError = [](const ClosedLoopResult& r) {
    double e = 0;
    for (std::size_t i = 0; i < r.t.size(); ++i)
      if (r.t[i] > 1.45) e = std::max(e, std::abs(r.error[i]));
    return e;
  };
  ClosedLoopOptions o;
  o.controller.current_limit1 = 2.2;
  const ClosedLoopResult held = simulate(P, defaultMoves(), o);
  o.controller.anti_windup = false;
  const ClosedLoopResult wound = simulate(P, defaultMoves(), o);
  ASSERT_FALSE(held.saturation.empty());
  for (const SaturationInterval& s : held.saturation) EXPECT_EQ(s.drive, 1);
  for (double i : held.i1) EXPECT_LE(std::abs(i), 2.2);
  EXPECT_NEAR(feasibility(held).i1_peak.value, 2.2, 1e-12);
  std::printf("i1 limited to 2.2 A: %zu saturation intervals, the first %.3f-%.3f s; error after 1.45 s %.3e m "
              "with anti-windup, %.3e m without; peak %.3e m\n", held.saturation.size(), held.saturation.front().t_begin,
              held.saturation.front().t_end, lateError(held), lateError(wound), held.peakError());
  EXPECT_LT(2 * lateError(held), lateError(wound));
  ClosedLoopOptions bad;
  bad.controller.current_limit2 = 0.0;
  EXPECT_THROW(simulate(P, defaultMoves(), bad), std::invalid_argument);
  bad.controller.current_limit2 = std::nan("");
  EXPECT_THROW(simulate(P, defaultMoves(), bad), std::invalid_argument);
  ClosedLoopOptions c;
  c.continuous = true;
  c.controller.current_limit1 = 3.0;
  EXPECT_THROW(simulate(P, defaultMoves(), c), std::invalid_argument);
}

TEST(ClosedLoop, OneSampleComputationDelayIsKnownToTheObserver) {
  // The stand's bus delays the currents by one sample. The observer predicts with what the
  // drives got, so with the exact model its estimate stays exact; the tracking error grows.
  ClosedLoopOptions o;
  const ClosedLoopResult direct = simulate(P, defaultMoves(), o);
  o.controller.computation_delay = true;
  const ClosedLoopResult delayed = simulate(P, defaultMoves(), o);
  double est = 0;
  for (std::size_t i = 0; i < delayed.t.size(); ++i) est = std::max(est, std::abs(delayed.estimate[2][i] - delayed.x_n[i]));
  std::printf("one-sample delay: peak error %.4e m (without %.4e m), RMS %.4e m; x_n estimate error %.2e m\n",
              delayed.peakError(), direct.peakError(), delayed.rmsError(), est);
  EXPECT_LT(est, 1e-9);
  EXPECT_GT(delayed.peakError(), direct.peakError());
  EXPECT_LT(delayed.peakError(), 10 * direct.peakError());
  ClosedLoopOptions bad;
  bad.controller.computation_delay = true;
  bad.mode = DriveMode::position;
  EXPECT_THROW(simulate(P, defaultMoves(), bad), std::invalid_argument);
  bad.mode = DriveMode::torque;
  bad.continuous = true;
  EXPECT_THROW(simulate(P, defaultMoves(), bad), std::invalid_argument);
}
