// The generic cascade (include/cablestiff/mechanism/cascade.hpp) against the paper's own
// laws, its continuous loop on the four-cable quill, the loop's frequency responses and
// the paper's cascade on the modal beam (spillover).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <string>
#include <utility>
#include <vector>

// A loop without an observer compiled before the observer's header is seen leaves the
// loops with the library's observer below compiling (continuous_loop.hpp asks for the
// observer's definition of loops with one only).
#include "cablestiff/mechanism/continuous_loop.hpp"
namespace before_the_observer {
struct AtRest {
  void operator()(double /*t*/, cablestiff::TipReference& r) const { r.x.setZero(); }
};
static_assert(sizeof(cablestiff::MechanismLoop<6, 3, AtRest>) > 0);
}  // namespace before_the_observer

#include "cablestiff/analysis/compliance.hpp"
#include "cablestiff/analysis/linear.hpp"
#include "cablestiff/control/cascade.hpp"
#include "cablestiff/control/continuous_loop.hpp"
#include "cablestiff/mechanism/continuous_observer.hpp"
#include "cablestiff/mechanism/loop_linearization.hpp"
#include "cablestiff/jet.hpp"
#include "cablestiff/mechanism/presets.hpp"
#include "cablestiff/mechanism/tip_paths.hpp"
#include "cablestiff/sim/mechanism_loop.hpp"
#include "support/error_message.hpp"

namespace cs = cablestiff;

namespace {

// The generic cascade on the paper's stand is the paper's cascade (control/cascade.hpp):
// the same filter rates and currents at random states, references and filter states.
TEST(MechanismCascade, PaperStandIsThePapersCascade) {
  const cs::Parameters<double> p;
  const cs::CascadeModel<double> paper(p, cs::ControlGains{}, 30.0);
  cs::MechanismCascadeSettings settings;
  settings.bounds = {0, 1000, 30};  // the paper's laws have no window
  cs::MechanismCascade generic(cs::paperStand(p), settings);
  const cs::PreloadedRest<double> rest = cs::preloadedRest(p);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  cs::MechanismCascadeOutput out(2, 1);
  double worst_rate = 0, worst_current = 0;
  for (int trial = 0; trial < 200; ++trial) {
    cs::PlantState<double> m = rest.state;
    m[cs::idx::phi1] += 0.01 * U(rng), m[cs::idx::phi2] += 0.01 * U(rng), m[cs::idx::xn] += 3e-4 * U(rng);
    m[cs::idx::dphi1] = 0.5 * U(rng), m[cs::idx::dphi2] = 0.5 * U(rng), m[cs::idx::dxn] = 0.02 * U(rng);
    const cs::ReferenceOf<double> r{1e-3 * U(rng), 0.02 * U(rng), 0.5 * U(rng), 20 * U(rng)};
    const cs::FilterState<double> c(rest.state[cs::idx::phi1] + 0.01 * U(rng),
                                    rest.state[cs::idx::phi2] + 0.01 * U(rng), 1e-6 * U(rng));
    const cs::CascadeOutput<double> want =
        cs::evaluateCascade(paper, c, m, r, cs::DriveMode::torque, false);
    Eigen::Matrix<double, 6, 1> g;
    g << m[0], m[1], m[2] - r.x, m[3], m[4], m[5] - r.dx;
    cs::TipReference tr(1);
    tr.x << r.x, tr.dx << r.dx, tr.ddx << r.ddx, tr.dddx << r.dddx;
    generic.evaluate(c, g, tr, out);
    ASSERT_TRUE(out.feasible) << trial;  // every cable taut: 30 N +- 15 N
    for (int k = 0; k < 3; ++k)
      worst_rate = std::max(worst_rate, std::abs(out.rates[k] - want.rates[k]) / (1 + std::abs(want.rates[k])));
    worst_current = std::max({worst_current, std::abs(out.currents[0] - want.currents.i1),
                              std::abs(out.currents[1] - want.currents.i2)});
  }
  std::printf("generic against the paper's cascade: rates %.2e, currents %.2e A\n", worst_rate, worst_current);
  // The same laws in another order of arithmetic: 9e-15 and 2e-14 A measured.
  EXPECT_LT(worst_rate, 1e-13);
  EXPECT_LT(worst_current, 2e-13);  // [A]
}

cs::MechanismCascadeSettings quillSettings() {
  cs::MechanismCascadeSettings s;
  s.method = cs::TensionMethod::improved;  // [10, 100] N around 30 N
  return s;
}

// The cascade on jets against its own hand-derived derivatives, in torque mode at a state,
// filter state and reference off the rest (every state entry moved by up to 1e-4 of its
// unit, the filters by 1e-3): the paper's stand (preload distribution), the three-mode
// cantilever (the paper's laws on its modes) and the quill (improved closed form).
// - The slopes of the filter rates: -kL_i / bL_i in phi_id and integralSlopes() in the
//   integrals, to rounding (measured 0 and 3.7e-16 of the largest; bound 2e-15).
// - phi_id'' (out.accelerations: the exact derivative of phi_id' along the model's flow,
//   from the distribution's rate, the cables' Hessians and the modes' accelerations) is
//   the chain rule through the jets: d phi_id'/dt = J_x x' + J_c c' + J_r r', with x' the
//   model's equations (mechanismRhs) under the cascade's currents, c' the filter rates and
//   r' the reference's next derivatives, to rounding (measured 1.2e-16 to 8.2e-16 of the
//   largest |phi_id''|; bound 5e-15).
// - The values on jets are the double cascade's (measured up to 3.2e-15 relative; bound
//   2e-14).
TEST(MechanismCascade, OnJetsItsDerivativesAreItsOwnClosedForms) {
  struct Case {
    cs::Mechanism<double> model;
    cs::MechanismCascadeSettings settings;
    double pull;  // the reference's acceleration along each direction [m/s^2]
  };
  cs::MechanismCascadeSettings paper;
  paper.bounds = {0, 1000, 30};
  const Case cases[] = {{cs::paperStand(), paper, 0.5},
                        {cs::paperStandModal(3), paper, 0.5},
                        {cs::quill4(), quillSettings(), 3.0}};
  constexpr int K = 12 + 6 + 2;  // the quill's state, filters and one part of the reference
  using J = cs::Jet<double, K>;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.model.name);
    const cs::MechanismLayout l(c.model);
    const int N = l.cables, d = l.directions, n = l.states(), nc = N + d;
    ASSERT_LE(n + nc + d, K);
    cs::MechanismCascade plain(c.model, c.settings);
    Eigen::VectorXd T;
    Eigen::VectorXd filters = plain.restFilter(&T);
    Eigen::VectorXd x = cs::mechanismRest(c.model, T).state;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int k = 0; k < n; ++k) x[k] += 1e-4 * U(rng);
    for (int k = 0; k < nc; ++k) filters[k] += 1e-3 * U(rng);
    cs::TipReference r(d);
    for (int j = 0; j < d; ++j)
      r.x[j] = 1e-3 * U(rng), r.dx[j] = 1e-2 * U(rng), r.ddx[j] = c.pull * (j == 0 ? 1 : -1), r.dddx[j] = U(rng);
    cs::MechanismCascadeOutput out(N, d);
    plain.evaluate(filters, x, r, out);
    ASSERT_TRUE(out.feasible);
    Eigen::MatrixXd B(N, d);
    plain.integralSlopes(B);
    // The jets: the state's entries, the filters', then one part of the reference (x_d,
    // x_d' or x_d'') at a time.
    cs::BasicMechanismCascade<J> jets(c.model.cast<J>(), c.settings);
    cs::DynamicVector<J> xj(n), cj(nc);
    for (int k = 0; k < n; ++k) xj[k] = J::variable(x[k], k);
    for (int k = 0; k < nc; ++k) cj[k] = J::variable(filters[k], n + k);
    const auto run = [&](int part) {
      cs::BasicTipReference<J> rj(d);
      for (int j = 0; j < d; ++j) {
        rj.x[j] = part == 0 ? J::variable(r.x[j], n + nc + j) : J(r.x[j]);
        rj.dx[j] = part == 1 ? J::variable(r.dx[j], n + nc + j) : J(r.dx[j]);
        rj.ddx[j] = part == 2 ? J::variable(r.ddx[j], n + nc + j) : J(r.ddx[j]);
        rj.dddx[j] = J(r.dddx[j]);
      }
      cs::BasicMechanismCascadeOutput<J> o(N, d);
      jets.evaluate(cj, xj, rj, o);
      EXPECT_TRUE(o.feasible);
      return o;
    };
    const cs::BasicMechanismCascadeOutput<J> o[3] = {run(0), run(1), run(2)};
    // The model's flow under the cascade's currents, the cart at the reference.
    cs::MechanismData<double> data(c.model);
    cs::MechanismInput<double> u(c.model);
    u.currents = out.currents;
    u.cart = r.x, u.cart_rate = r.dx, u.cart_acceleration = r.ddx;
    Eigen::VectorXd dx(n);
    cs::mechanismRhs(c.model, data, x, u, dx);
    const Eigen::VectorXd* next[3] = {&r.dx, &r.ddx, &r.dddx};  // r' part by part
    double values = 0, own_slope = 0, integral_slope = 0, along = 0, largest_acc = 0, largest_slope = 0;
    for (int i = 0; i < N; ++i) {
      const auto& g = o[0].rates[i].derivatives();
      values = std::max(values, std::abs(o[0].rates[i].value() / out.rates[i] - 1));
      values = std::max(values, std::abs(o[0].currents[i].value() / out.currents[i] - 1));
      const cs::CableSpec<double>& spec = c.model.cables[static_cast<std::size_t>(i)];
      own_slope = std::max(own_slope, std::abs(g[n + i] + spec.kL / spec.bL));
      largest_slope = std::max(largest_slope, spec.kL / spec.bL);
      for (int j = 0; j < d; ++j) {
        integral_slope = std::max(integral_slope, std::abs(g[n + N + j] - B(i, j)));
        largest_slope = std::max(largest_slope, std::abs(B(i, j)));
      }
      double rate = 0;  // d phi_id' / dt by the chain rule
      for (int k = 0; k < n; ++k) rate += g[k] * dx[k];
      for (int k = 0; k < nc; ++k) rate += g[n + k] * out.rates[k];
      for (int part = 0; part < 3; ++part)
        for (int j = 0; j < d; ++j) rate += o[part].rates[i].derivatives()[n + nc + j] * (*next[part])[j];
      along = std::max(along, std::abs(rate - out.accelerations[i]));
      largest_acc = std::max(largest_acc, std::abs(out.accelerations[i]));
    }
    std::printf("%s: on jets, the values %.2e relative; the filters' own slopes %.2e and the integrals' %.2e of "
                "the largest %.3e; phi_d'' against the chain rule %.2e of the largest %.3e rad/s^2\n",
                c.model.name.c_str(), values, own_slope / largest_slope, integral_slope / largest_slope,
                largest_slope, along / largest_acc, largest_acc);
    EXPECT_LT(values, 2e-14);
    EXPECT_LT(own_slope / largest_slope, 2e-15);
    EXPECT_LT(integral_slope / largest_slope, 2e-15);
    EXPECT_LT(along / largest_acc, 5e-15);
  }
}

// The quill's continuous loop in drive mode Mode on `reference`; with EstimateSize > 0 the
// laws see the estimate of the continuous observer at the stand's poles (with a tip-force
// estimate where EstimateSize holds one).
template <cs::DriveMode Mode = cs::DriveMode::torque, int EstimateSize = 0, class ReferenceFn>
cs::MechanismRunFigures runQuill(ReferenceFn reference, double duration, std::vector<double> breakpoints) {
  constexpr int plant_size = Mode == cs::DriveMode::torque ? 12 : 4;
  const cs::MechanismCascade cascade(cs::quill4(), quillSettings());
  cs::IntegratorOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-13;
  using Loop = cs::MechanismLoop<plant_size, 6, ReferenceFn, Mode, EstimateSize>;
  const auto loop = [&] {
    if constexpr (EstimateSize == 0) {
      return Loop(cs::quill4(), cascade, reference);
    } else {
      const cs::MechanismObserverPoles poles = cs::observerPolesFor(cs::quill4(), {}, EstimateSize > plant_size);
      return Loop(cs::quill4(), cascade, cs::continuousObserverFor(cascade, poles, Mode), reference);
    }
  };
  const cs::Series r = cs::simulateMechanismLoop(loop(), duration, std::move(breakpoints), 1e-3, o);
  return cs::mechanismRunFigures(r, cs::quill4());
}

// The four-cable quill tracks a circle and a two-direction move with every cable force
// inside [10 N, 100 N]; its exact model makes the continuous loop's error the
// integrator's. In position mode the same: the servos sit where torque mode's inner loops
// hold the drives (at the filter states), so the cable forces are torque mode's.
TEST(MechanismCascade, QuillTracksACircleAndAMoveWithinTheTensionWindow) {
  const cs::MechanismRunFigures circle = runQuill(cs::FadedCircle{}, 2.0, {});
  std::printf("quill, 1 mm circle at 2 Hz: peak error %.3e m, cable forces %.6f..%.6f N\n", circle.peak_error,
              circle.force_min, circle.force_max);
  // The integrator's rtol 1e-10: 2.0e-12 (circle) and 6.7e-12 m (moves) measured; the
  // error moves by factors of 2-4 with the order of the equations' arithmetic.
  EXPECT_LT(circle.peak_error, 5e-12);
  EXPECT_GT(circle.force_min, 10.0);
  EXPECT_LT(circle.force_max, 100.0);
  // The paper's C3 moves along x, and half of them backwards along z at once.
  const cs::MovesAlong moves{cs::defaultMoves(cs::MoveProfile::c3), Eigen::Vector2d(1.0, -0.5)};
  const cs::MechanismRunFigures move = runQuill(moves, moves.moves.duration(), moves.moves.breakpoints());
  std::printf("quill, diagonal moves: peak error %.3e m, cable forces %.6f..%.6f N\n", move.peak_error,
              move.force_min, move.force_max);
  EXPECT_LT(move.peak_error, 3e-11);
  EXPECT_GT(move.force_min, 10.0);
  EXPECT_LT(move.force_max, 100.0);
  const cs::MechanismRunFigures servo_circle = runQuill<cs::DriveMode::position>(cs::FadedCircle{}, 2.0, {});
  const cs::MechanismRunFigures servo_move =
      runQuill<cs::DriveMode::position>(moves, moves.moves.duration(), moves.moves.breakpoints());
  std::printf("quill in position mode: circle %.3e m, %.6f..%.6f N; moves %.3e m, %.6f..%.6f N\n",
              servo_circle.peak_error, servo_circle.force_min, servo_circle.force_max, servo_move.peak_error,
              servo_move.force_min, servo_move.force_max);
  // The structure's four states alone: 4.7e-14 m (circle) and 2.4e-14 m (moves) measured.
  EXPECT_LT(servo_circle.peak_error, 2e-13);
  EXPECT_LT(servo_move.peak_error, 1e-13);
  for (const auto& [servo, torque] : {std::make_pair(servo_circle, circle), std::make_pair(servo_move, move)}) {
    EXPECT_NEAR(servo.force_min, torque.force_min, 1e-6);
    EXPECT_NEAR(servo.force_max, torque.force_max, 1e-6);
  }
  // With a continuous observer of the exact model, started at the rest as the plant, the
  // estimate's error is not excited: the same tracking and forces, in both modes, with
  // and without a tip-force estimate.
  const cs::MechanismRunFigures observed[4] = {runQuill<cs::DriveMode::torque, 12>(cs::FadedCircle{}, 2.0, {}),
                                               runQuill<cs::DriveMode::torque, 14>(cs::FadedCircle{}, 2.0, {}),
                                               runQuill<cs::DriveMode::position, 4>(cs::FadedCircle{}, 2.0, {}),
                                               runQuill<cs::DriveMode::position, 6>(cs::FadedCircle{}, 2.0, {})};
  for (int k = 0; k < 4; ++k) {
    const cs::MechanismRunFigures& without = k < 2 ? circle : servo_circle;
    std::printf("quill circle with the continuous observer (%s mode%s): peak error %.3e m, %.6f..%.6f N\n",
                k < 2 ? "torque" : "position", k % 2 ? ", tip force" : "", observed[k].peak_error,
                observed[k].force_min, observed[k].force_max);
    EXPECT_LT(observed[k].peak_error, k < 2 ? 5e-12 : 2e-13) << k;  // the integrator's, as without
    EXPECT_NEAR(observed[k].force_min, without.force_min, 1e-6) << k;
    EXPECT_NEAR(observed[k].force_max, without.force_max, 1e-6) << k;
  }
}

// A wrench the window cannot give ends the run with the time, the wrench and the bounds.
TEST(MechanismCascade, AnInfeasibleWrenchNamesTheTime) {
  cs::MechanismCascadeSettings s;
  s.method = cs::TensionMethod::improved;
  s.bounds = {29.95, 30.05, 30};  // the circle needs 30 +- 0.08 N
  using Loop = cs::MechanismLoop<12, 6, cs::FadedCircle>;
  Loop loop(cs::quill4(), cs::MechanismCascade(cs::quill4(), s), cs::FadedCircle{});
  const Loop::State x0 = loop.restState();
  try {
    cs::integrateObserved(loop, 0.0, x0, cs::sampleTimes(1.0, 1e-3), {}, cs::IntegratorOptions{},
                          [](double, const Loop::State&) {});
    ADD_FAILURE() << "no infeasible wrench";
  } catch (const cs::InfeasibleTensionsAt& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no cable tensions within [29.95, 30.05] N give the tip force ("), std::string::npos) << what;
    EXPECT_NE(what.find(" at t = "), std::string::npos) << what;
    EXPECT_GT(e.time(), 0.0);
    EXPECT_LT(e.time(), 1.0);
    EXPECT_EQ(e.wrench().size(), 2);
  }
}

// The largest |dB| of the diagonal and the largest |H| off it, 0.1-20 Hz.
std::pair<double, double> identityDistance(const cs::MechanismLoopLinearization& lin) {
  double diagonal = 0, off = 0;
  for (int k = 0; k <= 40; ++k) {
    const double f = 0.1 * std::pow(200.0, k / 40.0);
    const Eigen::MatrixXcd H = cs::referenceToTcp(lin, f);
    for (Eigen::Index j = 0; j < H.rows(); ++j)
      for (Eigen::Index i = 0; i < H.cols(); ++i)
        if (i == j)
          diagonal = std::max(diagonal, std::abs(cs::FrequencyResponse::db(H(j, j))));
        else
          off = std::max(off, std::abs(H(j, i)));
  }
  return {diagonal, off};
}

// From 0.1 Hz to 20 Hz the quill's reference-to-TCP response is the identity: the
// continuous loop linearises the mechanism exactly, so what is left is the difference
// quotients' error. At the symmetric rest x and z do not couple at all. So in position
// mode, where the servos sit at the filter states.
TEST(MechanismCascade, QuillFollowsItsReferenceInBothDirections) {
  const cs::MechanismCascadeSettings s = quillSettings();
  const cs::MechanismLoopLinearization lin =
      cs::linearizeMechanismLoop<12, 6>(cs::quill4(), cs::MechanismCascade(cs::quill4(), s));
  const cs::MechanismLoopLinearization servo =
      cs::linearizeMechanismLoop<4, 6, cs::DriveMode::position>(cs::quill4(), cs::MechanismCascade(cs::quill4(), s));
  const auto [diagonal, off] = identityDistance(lin);
  const auto [servo_diagonal, servo_off] = identityDistance(servo);
  std::printf("quill reference to TCP, 0.1-20 Hz: diagonal within %.2e dB of 0, off-diagonal |H| %.1e; "
              "position mode %.2e dB, %.1e\n",
              diagonal, off, servo_diagonal, servo_off);
  EXPECT_LT(diagonal, 3e-13);  // 6.2e-14 dB measured, the exact linearisation's rounding (the bound: 0.01 dB)
  EXPECT_LT(off, 1e-12);      // 0 measured (the bound: -60 dB, 1e-3)
  EXPECT_LT(servo_diagonal, 5e-14);  // 1.2e-14 dB measured
  EXPECT_LT(servo_off, 1e-12);
  EXPECT_LT(cs::largestRealPart(lin), 0.0);
  EXPECT_LT(cs::largestRealPart(servo), 0.0);
  // With a continuous observer of the exact model (a tip-force estimate too) the
  // reference does not excite the estimate's error: still the identity, and the loop
  // stable with the observer's poles added.
  const cs::MechanismCascade cascade(cs::quill4(), s);
  const auto observer = [&](cs::DriveMode mode) {
    return cs::continuousObserverFor(cascade, cs::observerPolesFor(cs::quill4(), {}, true), mode);
  };
  const cs::MechanismLoopLinearization observed[2] = {
      cs::linearizeMechanismLoop<12, 6, cs::DriveMode::torque, 14>(cs::quill4(), cascade, observer(cs::DriveMode::torque)),
      cs::linearizeMechanismLoop<4, 6, cs::DriveMode::position, 6>(cs::quill4(), cascade,
                                                                   observer(cs::DriveMode::position))};
  for (int k = 0; k < 2; ++k) {
    const auto [observed_diagonal, observed_off] = identityDistance(observed[k]);
    std::printf("  with the continuous observer (%s mode): diagonal within %.2e dB, off-diagonal %.1e; slowest pole "
                "%.4f 1/s\n", k == 0 ? "torque" : "position", observed_diagonal, observed_off,
                cs::largestRealPart(observed[k]));
    EXPECT_LT(observed_diagonal, k == 0 ? 1e-12 : 5e-14) << k;  // 2.1e-13 and 7.7e-15 dB measured
    EXPECT_LT(observed_off, 1e-12) << k;
    EXPECT_LT(cs::largestRealPart(observed[k]), 0.0) << k;
  }
}

// The generic continuous loop in position mode on the paper's stand is the paper's
// (control/cascade.hpp with the servos at the filters, plant.hpp's positionModeRhs): the
// same rates of the tip and the filters at random states, references and filter states;
// and its reference-to-TCP response is the identity as the stand's continuous position
// loop's (reproduce: frf.continuous.position.max_abs_db 5.2e-6 dB from a chirp).
TEST(MechanismLoop, InPositionModeOnThePapersStandItIsThePapersLoop) {
  const cs::Parameters<double> p;
  const cs::CascadeModel<double> paper(p, cs::ControlGains{}, 30.0);
  cs::MechanismCascadeSettings settings;
  settings.bounds = {0, 1000, 30};  // the paper's laws have no window
  cs::TipReference tr(1);
  using Loop = cs::MechanismLoop<2, 3, cs::HeldTipReference, cs::DriveMode::position>;
  Loop generic(cs::paperStand(p), cs::MechanismCascade(cs::paperStand(p), settings), cs::HeldTipReference{&tr});
  const cs::PreloadedRest<double> rest = cs::preloadedRest(p);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const cs::ReferenceOf<double> r{1e-3 * U(rng), 0.02 * U(rng), 0.5 * U(rng), 20 * U(rng)};
    const cs::TipState<double> tip(rest.state[cs::idx::xn] + 3e-4 * U(rng), 0.02 * U(rng));
    const cs::FilterState<double> c(rest.state[cs::idx::phi1] + 0.01 * U(rng),
                                    rest.state[cs::idx::phi2] + 0.01 * U(rng), 1e-6 * U(rng));
    const cs::CascadeOutput<double> want =
        cs::evaluateCascade(paper, c, cs::positionModeState(cs::DriveMotion<double>{}, tip), r,
                            cs::DriveMode::position, true);
    const cs::DriveMotion<double> servos{want.seen[cs::idx::phi1], want.seen[cs::idx::dphi1],
                                         want.seen[cs::idx::phi2], want.seen[cs::idx::dphi2]};
    const cs::TipState<double> dtip = cs::positionModeRhs(p, tip, cs::CartInput<double>{r.x, r.dx, 0.0}, servos);
    tr.x << r.x, tr.dx << r.dx, tr.ddx << r.ddx, tr.dddx << r.dddx;
    Loop::State x, dx;
    x << tip[0] - r.x, tip[1] - r.dx, c;  // the generic tip in the cart's frame
    generic.rhs(0.0, x, dx);
    const double scale[5] = {1 + std::abs(dtip[0]), 1 + std::abs(dtip[1]), 1 + std::abs(want.rates[0]),
                             1 + std::abs(want.rates[1]), 1 + std::abs(want.rates[2])};
    const double got[5] = {dx[0] + r.dx, dx[1] + r.ddx, dx[2], dx[3], dx[4]};
    const double ref[5] = {dtip[0], dtip[1], want.rates[0], want.rates[1], want.rates[2]};
    for (int k = 0; k < 5; ++k) worst = std::max(worst, std::abs(got[k] - ref[k]) / scale[k]);
  }
  const double diagonal = identityDistance(cs::linearizeMechanismLoop<2, 3, cs::DriveMode::position>(
                                               cs::paperStand(p), cs::MechanismCascade(cs::paperStand(p), settings)))
                              .first;
  std::printf("generic continuous position loop against the paper's: %.2e relative; reference to TCP within "
              "%.2e dB of 0\n", worst, diagonal);
  EXPECT_LT(worst, 5e-14);    // the same laws in another order of arithmetic: 1.1e-14 measured
  EXPECT_LT(diagonal, 5e-14);  // the exact linearisation's rounding: 7.7e-15 dB measured
}

// The stand's continuous loop with an observer (control/continuous_loop.hpp) and the
// generic one at random states on paperStand(): the stand's state mapped into the generic
// layout (the first mode and the estimate's in the cart's frame), the rates mapped back.
// Returns the largest difference of an entry over that entry's largest |rate| (the
// estimate's rates reach 2.8e3 where the injection L e is large).
template <cs::DriveMode Mode, template <cs::DriveMode> class ObserverOf, int E>
double againstTheStandsObservedLoop(const cs::ContinuousMechanismObserver& observer, unsigned seed) {
  constexpr bool torque = Mode == cs::DriveMode::torque;
  constexpr int NP = torque ? 6 : 2, n = NP + 3 + E;
  const cs::Parameters<double> p;
  cs::MechanismCascadeSettings settings;
  settings.bounds = {0, 1000, 30};  // the paper's laws have no window
  const cs::RestingReference resting;
  const auto stand = cs::makeContinuousLoop<Mode, ObserverOf>(p, cs::LoopSettings{}, resting);
  static_assert(decltype(stand)::size == n);
  cs::TipReference tr(1);
  using Loop = cs::MechanismLoop<NP, 3, cs::HeldTipReference, Mode, E>;
  Loop generic(cs::paperStand(p), cs::MechanismCascade(cs::paperStand(p), settings), observer,
               cs::HeldTipReference{&tr});
  const cs::PreloadedRest<double> rest = cs::preloadedRest(p);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  // The entries of the first mode's position and rate in the plant and in the estimate.
  const int q = torque ? 2 : 0, dq = torque ? 5 : 1, eq = NP + 3 + q, edq = NP + 3 + dq;
  // On a grid of 2^-40 (m, m/s) the frames' sums and differences are exact, so that both
  // loops see the same tip: the laws' inverse filter divides the TCP law's demand (up to
  // 2e4 N m at these states) by r1 bL = 1.31 N s, so one ulp of the tip moves the rates
  // by up to 1.4e-12 rad/s, far more than their own rounding.
  const auto grid = [](double v) { return std::ldexp(std::round(std::ldexp(v, 40)), -40); };
  double worst = 0;
  Eigen::Matrix<double, n, 1> error = Eigen::Matrix<double, n, 1>::Zero(), scale = error;
  for (int trial = 0; trial < 200; ++trial) {
    const cs::ReferenceOf<double> r{grid(1e-3 * U(rng)), grid(0.02 * U(rng)), 0.5 * U(rng), 20 * U(rng)};
    Eigen::Matrix<double, n, 1> xs, dxs, x, dx;
    const double perturbation[6] = {0.01, 0.01, 3e-4, 0.5, 0.5, 0.02};  // [rad, rad, m, rad/s, rad/s, m/s]
    Eigen::Matrix<double, 6, 1> plant = rest.state;
    for (int k = 0; k < 6; ++k) plant[k] += perturbation[k] * U(rng);
    if (torque) {
      xs.template head<6>() = plant;
    } else {
      xs << plant[cs::idx::xn], plant[cs::idx::dxn], Eigen::Matrix<double, n - 2, 1>::Zero();
    }
    xs.template segment<3>(NP) << rest.state[cs::idx::phi1] + 0.01 * U(rng), rest.state[cs::idx::phi2] + 0.01 * U(rng),
        1e-6 * U(rng);
    for (int k = 0; k < NP; ++k) {  // the estimate off the plant by a tenth of the spread
      const int from = torque ? k : (k == 0 ? cs::idx::xn : cs::idx::dxn);
      xs[NP + 3 + k] = xs[k] + 0.1 * perturbation[from] * U(rng);
    }
    for (int k : {q, dq, eq, edq}) xs[k] = grid(xs[k]);
    if (E > 2 * (torque ? 3 : 1)) xs[n - 1] = 0.5 * U(rng);  // the tip-force estimate [N]
    stand.dynamics(stand.model, xs, r, cs::ActuatorInjection<double>{}, dxs);
    x = xs;
    x[q] -= r.x, x[dq] -= r.dx, x[eq] -= r.x, x[edq] -= r.dx;
    tr.x << r.x, tr.dx << r.dx, tr.ddx << r.ddx, tr.dddx << r.dddx;
    generic.rhs(0.0, x, dx);
    dx[q] += r.dx, dx[dq] += r.ddx, dx[eq] += r.dx, dx[edq] += r.ddx;
    for (int k = 0; k < n; ++k) {
      error[k] = std::max(error[k], std::abs(dx[k] - dxs[k]));
      scale[k] = std::max(scale[k], std::abs(dxs[k]));
    }
  }
  for (int k = 0; k < n; ++k) worst = std::max(worst, error[k] / scale[k]);
  return worst;
}

// The largest |G_generic / G_stand - 1| of the TCP compliance from 0.01 to 200 Hz and at
// 0 Hz; with a tip-force estimate the integral holds the true tip, G(0) = 0, and the
// static figure is |G_generic(0)| over the largest |G_stand|.
double complianceAgainst(const cs::MechanismLoopLinearization& lin, const cs::LinearModel& stand, bool holds_the_tip) {
  double worst = 0, largest = 0;
  for (double f : cs::logGrid(0.01, 200.0, 60)) {
    worst = std::max(worst, std::abs(cs::tcpCompliance(lin, f)(0, 0) / stand.at(f) - 1.0));
    largest = std::max(largest, std::abs(stand.at(f)));
  }
  const std::complex<double> at0 = cs::tcpCompliance(lin, 0.0)(0, 0);
  return std::max(worst, holds_the_tip ? std::abs(at0) / largest : std::abs(at0 / stand.at(0.0) - 1.0));
}

// The generic continuous loop with a continuous observer on the paper's stand is the
// stand's continuous loop with its observer, plain (LuenbergerObserver) and with a
// tip-force estimate (DisturbanceObserver), in both drive modes: the same gain, the same
// rates at random states of the plant, the filters and the estimate, and the same TCP
// compliance (reproduce: stiffness.*.observer, stiffness.*.disturbance_observer).
TEST(MechanismLoop, WithAContinuousObserverOnThePapersStandItIsThePapersLoop) {
  using cs::DriveMode;
  const cs::Parameters<double> p;
  const cs::Mechanism<double> stand = cs::paperStand(p);
  cs::MechanismCascadeSettings settings;
  settings.bounds = {0, 1000, 30};
  const cs::MechanismCascade cascade(stand, settings);
  const auto observer = [&](bool force, DriveMode mode) {
    return cs::continuousObserverFor(cascade, cs::observerPolesFor(stand, {}, force), mode);
  };
  const auto gainAgainst = [](const Eigen::MatrixXd& generic, const Eigen::MatrixXd& paper) {
    return (generic - paper).cwiseAbs().maxCoeff() / paper.cwiseAbs().maxCoeff();
  };
  const double gains[4] = {
      gainAgainst(observer(false, DriveMode::torque).gain(),
                  cs::placeObserverPoles<cs::LuenbergerObserver<DriveMode::torque>>(p, {}, 30.0)),
      gainAgainst(observer(true, DriveMode::torque).gain(),
                  cs::placeObserverPoles<cs::DisturbanceObserver<DriveMode::torque>>(p, {}, 30.0)),
      gainAgainst(observer(false, DriveMode::position).gain(),
                  cs::placeObserverPoles<cs::LuenbergerObserver<DriveMode::position>>(p, {}, 30.0)),
      gainAgainst(observer(true, DriveMode::position).gain(),
                  cs::placeObserverPoles<cs::DisturbanceObserver<DriveMode::position>>(p, {}, 30.0))};
  const double rates[4] = {
      againstTheStandsObservedLoop<DriveMode::torque, cs::LuenbergerObserver, 6>(observer(false, DriveMode::torque), 7),
      againstTheStandsObservedLoop<DriveMode::torque, cs::DisturbanceObserver, 7>(observer(true, DriveMode::torque), 8),
      againstTheStandsObservedLoop<DriveMode::position, cs::LuenbergerObserver, 2>(observer(false, DriveMode::position),
                                                                                  9),
      againstTheStandsObservedLoop<DriveMode::position, cs::DisturbanceObserver, 3>(observer(true, DriveMode::position),
                                                                                   10)};
  const cs::LoopSettings o;
  const double compliance[4] = {
      complianceAgainst(cs::linearizeMechanismLoop<6, 3, DriveMode::torque, 6>(stand, cascade,
                                                                               observer(false, DriveMode::torque)),
                        cs::complianceModel(cs::Variant::torque_mode, p, o), false),
      complianceAgainst(cs::linearizeMechanismLoop<6, 3, DriveMode::torque, 7>(stand, cascade,
                                                                               observer(true, DriveMode::torque)),
                        cs::complianceModel<cs::DisturbanceObserver>(cs::Variant::torque_mode, p, o), true),
      complianceAgainst(cs::linearizeMechanismLoop<2, 3, DriveMode::position, 2>(stand, cascade,
                                                                                 observer(false, DriveMode::position)),
                        cs::complianceModel(cs::Variant::position_mode, p, o), false),
      complianceAgainst(cs::linearizeMechanismLoop<2, 3, DriveMode::position, 3>(stand, cascade,
                                                                                 observer(true, DriveMode::position)),
                        cs::complianceModel<cs::DisturbanceObserver>(cs::Variant::position_mode, p, o), true)};
  const char* names[4] = {"torque, plain", "torque, tip force", "position, plain", "position, tip force"};
  for (int k = 0; k < 4; ++k) {
    std::printf("continuous observer, %s: gain %.2e, rates %.2e, compliance %.2e relative to the stand's\n", names[k],
                gains[k], rates[k], compliance[k]);
    // The same design in another order of arithmetic: up to 4.4e-15 measured.
    EXPECT_LT(gains[k], 3e-14) << names[k];
    // The same equations in another order of arithmetic: 2.2e-15 to 2.1e-14 measured.
    EXPECT_LT(rates[k], 1e-13) << names[k];
    // Two exact linearisations of the same loop, in two codes: 8.0e-13 and 4.7e-13
    // (torque mode, whose Jacobian reaches 1e8 1/s) and 2.5e-15, 1.7e-14 (position mode)
    // measured.
    EXPECT_LT(compliance[k], k < 2 ? 4e-12 : 1e-13) << names[k];
  }
}

// The generic continuous loop with the continuous observer on paperStand() along the
// paper's default moves gives the paper pipeline's continuous tracking figures (simulate
// with o.continuous: the stand's continuous loop and observer under SUNDIALS), as the
// frozen summary (tests/data/summary_paper_stand.json) holds them. The generic runs at
// rtol 1e-12; the frozen figures carry the stand's default integrator, 1.2e-10 m from
// its rtol 1e-12 run (test_scenarios.cpp), and the bounds are four times that, as
// there. With the exact model the estimate's error is not excited: the run with the
// observer is the run without it.
TEST(MechanismLoop, TheGenericContinuousLoopGivesThePapersTrackingFigures) {
  using cs::DriveMode;
  const cs::Mechanism<double> stand = cs::paperStand();
  cs::MechanismCascadeSettings settings;
  settings.bounds = {0, 1000, 30};  // the paper's laws have no window
  const cs::MechanismCascade cascade(stand, settings);
  const cs::MovesAlong moves{cs::defaultMoves(), Eigen::VectorXd::Ones(1)};
  cs::IntegratorOptions o;
  o.rtol = 1e-12;
  o.atol = 1e-15;
  const auto peak = [&](auto loop) {
    return cs::mechanismRunFigures(
               cs::simulateMechanismLoop(std::move(loop), moves.moves.duration(), moves.moves.breakpoints(), 1e-3, o),
               stand)
        .peak_error;
  };
  const cs::MechanismObserverPoles poles = cs::observerPolesFor(stand);
  const double torque = peak(cs::MechanismLoop<6, 3, cs::MovesAlong, DriveMode::torque, 6>(
      stand, cascade, cs::continuousObserverFor(cascade, poles), moves));
  const double ideal = peak(cs::MechanismLoop<6, 3, cs::MovesAlong>(stand, cascade, moves));
  const double position = peak(cs::MechanismLoop<2, 3, cs::MovesAlong, DriveMode::position, 2>(
      stand, cascade, cs::continuousObserverFor(cascade, poles, DriveMode::position), moves));
  std::printf("generic continuous loop with the observer, peak TCP error: torque %.10e m (without the observer "
              "%.10e m), position %.3e m\n", torque, ideal, position);
  EXPECT_NEAR(torque, 3.59814382e-05, 5e-10);  // 1.15e-11 m measured
  EXPECT_NEAR(torque, ideal, 1e-14);            // 2e-15 m measured
  // The exact model in position mode tracks to the integrator's error: the frozen 9.6e-13
  // m is the stand's default integrator's; 3.0e-16 m measured here (2.7e-15 at rtol 1e-11).
  EXPECT_LT(position, 2e-15);
}

// The quill's loop with the tip-force estimate, the estimate started 1e-5 off the plant
// in every state entry (the force estimate at zero) and a constant (1, -0.5) N on the
// plant's tip: the force estimate finds
// the force, and the TCP returns to the reference at the rate of the loop's slowest pole
// (from its linearisation), each second a factor exp(sigma).
template <int P, cs::DriveMode Mode, int E>
void findsAConstantTipForce() {
  SCOPED_TRACE(cs::driveModeName(Mode));
  const cs::MechanismCascade cascade(cs::quill4(), quillSettings());
  const cs::ContinuousMechanismObserver observer =
      cs::continuousObserverFor(cascade, cs::observerPolesFor(cs::quill4(), {}, true), Mode);
  cs::TipReference r(2);
  using Loop = cs::MechanismLoop<P, 6, cs::HeldTipReference, Mode, E>;
  Loop loop(cs::quill4(), cascade, observer, cs::HeldTipReference{&r});
  typename Loop::State x0 = loop.restState();
  for (int k = Loop::estimate_index; k < Loop::size - 2; ++k) x0[k] += 1e-5;
  const Eigen::Vector2d force(1.0, -0.5);  // [N]
  loop.tipForce() = force;
  const cs::MechanismLoopLinearization lin = cs::linearizeMechanismLoop<P, 6, Mode, E>(cs::quill4(), cascade, observer);
  const double sigma = cs::largestRealPart(lin);
  cs::IntegratorOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-14;
  std::vector<double> deflection;  // |w| at t = 1..5 s [m]
  double force_error = 0;          // from t = 2 s [N]
  cs::integrateObserved(loop, 0.0, x0, {1, 2, 3, 4, 5}, {}, o, [&](double t, const typename Loop::State& x) {
    deflection.push_back((lin.C * x).norm());
    if (t >= 2) force_error = std::max(force_error, (x.template tail<2>() - force).cwiseAbs().maxCoeff());
  });
  ASSERT_EQ(deflection.size(), 5u);
  double worst_rate = 0;
  for (int k = 1; k < 4; ++k) worst_rate = std::max(worst_rate, std::abs(deflection[k + 1] / deflection[k] / std::exp(sigma) - 1));
  std::printf("quill, %s mode, tip force estimated: force estimate within %.2e N from 2 s; |w| %.3e m at 1 s, %.3e m "
              "at 5 s, each second a factor within %.2e of exp(sigma) = %.6f\n",
              Mode == cs::DriveMode::torque ? "torque" : "position", force_error, deflection[0], deflection[4],
              worst_rate, std::exp(sigma));
  // Measured: the force within 1.3e-14 N (torque) and 9.1e-10 N (position: the
  // integrator's rtol 1e-10 on it); each second's factor within 8.9e-6 and 2.5e-4 of
  // exp(sigma) (the faster poles' remainder); |w| 5.0e-11 and 1.6e-10 m at 5 s.
  const bool torque = Mode == cs::DriveMode::torque;
  EXPECT_LT(force_error, torque ? 1e-13 : 4e-9);
  EXPECT_LT(worst_rate, torque ? 4e-5 : 1e-3);
  EXPECT_LT(deflection[4], torque ? 2e-10 : 6e-10);
}

TEST(MechanismLoop, TheTipForceEstimateFindsAConstantForce) {
  findsAConstantTipForce<12, cs::DriveMode::torque, 14>();
  findsAConstantTipForce<4, cs::DriveMode::position, 6>();
}

// The largest distance, relative to its own size, of a pole of the loop with the
// continuous observer from the poles of the loop without it and the observer's error
// poles (each matched to one).
template <int P, int F, cs::DriveMode Mode, int E>
double separationDistance(const cs::Mechanism<double>& plant, const cs::MechanismCascade& cascade, bool force) {
  const cs::ContinuousMechanismObserver observer =
      cs::continuousObserverFor(cascade, cs::observerPolesFor(cascade.model(), {}, force), Mode);
  Eigen::VectorXd T;
  cs::MechanismCascade(cascade).restFilter(&T);
  const Eigen::VectorXcd with = cs::linearizeMechanismLoop<P, F, Mode, E>(plant, cascade, observer).A.eigenvalues();
  const Eigen::VectorXcd without = cs::linearizeMechanismLoop<P, F, Mode>(plant, cascade).A.eigenvalues();
  const Eigen::VectorXcd error =
      cs::observerErrorDynamics(cascade.model(), T, 0.0, observer.gain(), Mode).eigenvalues();
  Eigen::VectorXcd want(without.size() + error.size());
  want << without, error;
  EXPECT_EQ(want.size(), with.size());
  std::vector<bool> used(static_cast<std::size_t>(with.size()), false);
  double worst = 0;
  for (Eigen::Index k = 0; k < want.size(); ++k) {
    Eigen::Index best = -1;
    for (Eigen::Index j = 0; j < with.size(); ++j)
      if (!used[static_cast<std::size_t>(j)] && (best < 0 || std::abs(with[j] - want[k]) < std::abs(with[best] - want[k])))
        best = j;
    used[static_cast<std::size_t>(best)] = true;
    worst = std::max(worst, std::abs(with[best] - want[k]) / std::abs(want[k]));
  }
  return worst;
}

// The separation principle, a second method for the loop with an observer: where the
// observer's model is the plant, the linearised loop in (plant, filters, estimate error)
// is block triangular, the error's dynamics A - L C alone. So its poles are those of the
// loop without the observer and the observer's error poles.
TEST(MechanismLoop, WithAnExactModelTheObserverSeparates) {
  using cs::DriveMode;
  const cs::MechanismCascade paper(cs::paperStand()), two(cs::paperStandModal(2)), three(cs::paperStandModal(3));
  const cs::MechanismCascade quill(cs::quill4(), quillSettings());
  struct Case {
    const char* name;
    double distance, bound;
  };
  // The linearisations are exact (jets); what is left is the eigenvalues' rounding: the
  // observer's error poles come in equal pairs (the drives, the directions share their
  // w), which a perturbation of 1e-16 of the Jacobian's norm splits by its square root.
  // Each bound about four times what is measured. The largest: torque mode with a
  // tip-force estimate on the stand and its cantilevers (one direction), where the gain's
  // force rows reach 8e7.
  const Case cases[] = {
      {"stand, torque", separationDistance<6, 3, DriveMode::torque, 6>(cs::paperStand(), paper, false), 1e-7},  // 2.3e-8
      {"stand, torque, tip force", separationDistance<6, 3, DriveMode::torque, 7>(cs::paperStand(), paper, true),
       6e-6},  // 1.5e-6
      {"stand, position", separationDistance<2, 3, DriveMode::position, 2>(cs::paperStand(), paper, false),
       6e-11},  // 1.5e-11
      {"stand, position, tip force", separationDistance<2, 3, DriveMode::position, 3>(cs::paperStand(), paper, true),
       3e-9},  // 6.9e-10
      {"2-mode cantilever, torque", separationDistance<8, 3, DriveMode::torque, 8>(cs::paperStandModal(2), two, false),
       2e-7},  // 4.6e-8
      {"3-mode cantilever, torque, tip force",
       separationDistance<10, 3, DriveMode::torque, 11>(cs::paperStandModal(3), three, true), 6e-5},  // 1.6e-5
      {"3-mode cantilever, position, tip force",
       separationDistance<6, 3, DriveMode::position, 7>(cs::paperStandModal(3), three, true), 5e-8},  // 1.1e-8
      {"quill, torque", separationDistance<12, 6, DriveMode::torque, 12>(cs::quill4(), quill, false), 1.2e-8},  // 3.1e-9
      {"quill, torque, tip force", separationDistance<12, 6, DriveMode::torque, 14>(cs::quill4(), quill, true),
       3e-7},  // 7.6e-8
      {"quill, position, tip force", separationDistance<4, 6, DriveMode::position, 6>(cs::quill4(), quill, true),
       1.5e-8}};  // 3.6e-9
  for (const Case& c : cases) {
    std::printf("separation, %s: poles within %.2e (relative) of the loop's and the observer's\n", c.name, c.distance);
    EXPECT_LT(c.distance, c.bound) << c.name;
  }
}

// A continuous observer that does not fit its loop, or a gain that does not fit its
// model, is refused with what it has and what was needed.
TEST(MechanismLoop, AnObserverThatDoesNotFitNamesItsSizes) {
  using cs::DriveMode;
  const cs::Mechanism<double> stand = cs::paperStand();
  const cs::MechanismCascade cascade(stand);
  const cs::TipReference r(1);
  const cs::ContinuousMechanismObserver plain = cs::continuousObserverFor(cascade, cs::observerPolesFor(stand));
  const std::string wrong_size = messageOf([&] {
    cs::MechanismLoop<6, 3, cs::HeldTipReference, DriveMode::torque, 7>(stand, cascade, plain, cs::HeldTipReference{&r});
  });
  EXPECT_NE(wrong_size.find("<6, 3, torque, 7>: its observer of 'paper stand' (2 cables, 1 directions, 1 modes; torque "
                            "mode) estimates 6 states (rest estimate 6) from 3 measured; the cascade's model 'paper "
                            "stand' (2, 1, 1) has 6 (7 with a tip force per direction), the plant 'paper stand' gives 3"),
            std::string::npos)
      << wrong_size;
  const cs::ContinuousMechanismObserver servo =
      cs::continuousObserverFor(cascade, cs::observerPolesFor(stand), DriveMode::position);
  const std::string wrong_mode = messageOf([&] {
    cs::MechanismLoop<6, 3, cs::HeldTipReference, DriveMode::torque, 2>(stand, cascade, servo, cs::HeldTipReference{&r});
  });
  EXPECT_NE(wrong_mode.find("(2 cables, 1 directions, 1 modes; position mode) estimates 2 states (rest estimate 2) from "
                            "1 measured"),
            std::string::npos)
      << wrong_mode;
  // An observer of the two-mode model under the lumped cascade: its estimate is not the
  // model the laws see.
  const cs::Mechanism<double> modal = cs::paperStandModal(2);
  const cs::ContinuousMechanismObserver modal_observer =
      cs::continuousObserverFor(cs::MechanismCascade(modal), cs::observerPolesFor(modal));
  const std::string wrong_model = messageOf([&] {
    cs::MechanismLoop<8, 3, cs::HeldTipReference, DriveMode::torque, 8>(modal, cascade, modal_observer,
                                                                        cs::HeldTipReference{&r});
  });
  EXPECT_NE(wrong_model.find("(2 cables, 1 directions, 2 modes; torque mode) estimates 8 states (rest estimate 8) from 3 "
                             "measured; the cascade's model 'paper stand' (2, 1, 1) has 6"),
            std::string::npos)
      << wrong_model;
  // An observer of another layout whose sizes match: five cables, one direction and two
  // modes estimate 14 states from 6 measured, as the quill's with its tip forces.
  cs::Mechanism<double> five = cs::paperStandModal(2);
  five.name = "five cables";
  for (int k = 0; k < 3; ++k) {
    cs::CableSpec<double> c = five.cables[static_cast<std::size_t>(k % 2)];
    c.anchor[2] += 0.05 * (k + 1);
    five.cables.push_back(c);
    five.drives.push_back(five.drives[static_cast<std::size_t>(k % 2)]);
  }
  cs::MechanismCascadeSettings improved;
  improved.method = cs::TensionMethod::improved;
  const cs::ContinuousMechanismObserver five_observer =
      cs::continuousObserverFor(cs::MechanismCascade(five, improved), cs::observerPolesFor(five));
  const std::string wrong_layout = messageOf([&] {
    const cs::TipReference r2(2);
    cs::MechanismLoop<12, 6, cs::HeldTipReference, DriveMode::torque, 14>(
        cs::quill4(), cs::MechanismCascade(cs::quill4(), quillSettings()), five_observer, cs::HeldTipReference{&r2});
  });
  EXPECT_NE(wrong_layout.find("its observer of 'five cables' (5 cables, 1 directions, 2 modes; torque mode) estimates "
                              "14 states (rest estimate 14) from 6 measured; the cascade's model 'four-cable quill' "
                              "(4, 2, 1)"),
            std::string::npos)
      << wrong_layout;
  Eigen::VectorXd T;
  cs::MechanismCascade(stand).restFilter(&T);
  const std::string gain = messageOf([&] { cs::ContinuousMechanismObserver(stand, T, Eigen::MatrixXd::Zero(6, 2)); });
  EXPECT_NE(gain.find("the observer gain is 6 x 2, its torque-mode states and measurement need 6 x 3"),
            std::string::npos)
      << gain;
  // rate() on vectors of other lengths.
  const std::string lengths = messageOf([&] {
    Eigen::VectorXd dz(6);
    plain.rate(plain.restEstimate(), Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(6), cs::MechanismInput<double>(stand),
               dz);
  });
  EXPECT_NE(lengths.find("the continuous observer's rate takes an estimate and its rate of 6 entries, a measurement of "
                         "3, a state of 6, 2 currents and the cart, its rate and acceleration along 1 directions; got "
                         "6, 6, 2, 6, 2, 1, 1 and 1"),
            std::string::npos)
      << lengths;
  const std::string period =
      messageOf([&] { cs::placeMechanismObserverPoles(stand, T, -1e-3, cs::observerPolesFor(stand)); });
  EXPECT_NE(period.find("sample period must be >= 0 (0: continuous) and finite, got -0.001 s"), std::string::npos)
      << period;
}

// Spillover: the paper's cascade, built on the lumped beam, on the uniform cantilever
// with one, two and three modes, in continuous time. Even one mode differs from the lumped
// beam (k_1 3 % stiffer, Gamma_1 = 1.566 m_1). Above every mode the tip is inertial: the
// cascade's feed-forward tip force m x_d'' acts on every mode (each normalised to 1 at
// the tip) while the cart drives mode n by -Gamma_n x_d'', so
// |H| -> 1 - sum Gamma_n / m_n + m sum 1 / m_n (1 on the lumped beam itself).
TEST(MechanismCascade, ThePapersCascadeOnTheModalBeam) {
  const cs::MechanismCascade paper(cs::paperStand());
  const double m = cs::Parameters<double>{}.m;
  for (int M = 0; M <= 3; ++M) {  // 0: the lumped beam, the cascade's own model
    const cs::Mechanism<double> plant = M == 0 ? cs::paperStand() : cs::paperStandModal(M);
    const cs::MechanismLoopLinearization lin =
        M <= 1 ? cs::linearizeMechanismLoop<6, 3>(plant, paper)
               : M == 2 ? cs::linearizeMechanismLoop<8, 3>(plant, paper) : cs::linearizeMechanismLoop<10, 3>(plant, paper);
    double asymptote = 1;
    for (const auto& q : plant.directions[0].modes) asymptote += -q.participation / q.mass + m / q.mass;
    const double high = std::abs(cs::referenceToTcp(lin, 1e6)(0, 0));
    const double at20 = cs::FrequencyResponse::db(cs::referenceToTcp(lin, 20.0)(0, 0));
    const double f2 = 67.7508;  // the cantilever's second mode [Hz]
    std::printf("spillover M=%d: largest real part %.4f 1/s; |H| at 20 Hz %.4f dB (%.2e), at %.2f Hz %.4f dB, at 1 MHz "
                "%.6f (asymptote %.6f, %.2e apart); compliance at %.2f Hz %.4e m/N\n",
                M, cs::largestRealPart(lin), at20, at20, f2, cs::FrequencyResponse::db(cs::referenceToTcp(lin, f2)(0, 0)),
                high, asymptote, std::abs(high / asymptote - 1), f2, std::abs(cs::tcpCompliance(lin, f2)(0, 0)));
    EXPECT_LT(cs::largestRealPart(lin), -2.9) << M;  // stable, the integral's slow pole (-2.91 to -2.95 1/s)
    // At 1 MHz the response is within about (f_n / f)^2 of its asymptote, f_n the loop's
    // fastest poles: 2.2e-16 to 6.2e-9 measured.
    EXPECT_NEAR(high / asymptote, 1.0, 2e-8) << M;
    // The laws on the estimate of the paper's continuous observer (the lumped model, its
    // w_xn pair for the TCP): stable on every cantilever too, the same slow pole.
    const cs::ContinuousMechanismObserver observer = cs::continuousObserverFor(paper, cs::observerPolesFor(cs::paperStand()));
    const cs::MechanismLoopLinearization observed =
        M <= 1 ? cs::linearizeMechanismLoop<6, 3, cs::DriveMode::torque, 6>(plant, paper, observer)
               : M == 2 ? cs::linearizeMechanismLoop<8, 3, cs::DriveMode::torque, 6>(plant, paper, observer)
                        : cs::linearizeMechanismLoop<10, 3, cs::DriveMode::torque, 6>(plant, paper, observer);
    std::printf("  with the paper's continuous observer: largest real part %.4f 1/s; |H| at 20 Hz %.4f dB; compliance "
                "at %.2f Hz %.4e m/N\n",
                cs::largestRealPart(observed), cs::FrequencyResponse::db(cs::referenceToTcp(observed, 20.0)(0, 0)), f2,
                std::abs(cs::tcpCompliance(observed, f2)(0, 0)));
    EXPECT_LT(cs::largestRealPart(observed), -2.9) << M;  // -2.91 to -2.94 1/s measured
    if (M == 0) {
      EXPECT_LT(std::abs(at20), 1e-12);  // the exact model: the identity (0 dB measured)
      // The TCP compliance equals the stand's own continuous torque loop with ideal
      // measurement (analysis/compliance.hpp, the paper's equations and cascade).
      cs::LoopSettings ideal;
      ideal.ideal_measurement = true;
      const cs::LinearModel stand = cs::complianceModel(cs::Variant::torque_mode, cs::Parameters<double>{}, ideal);
      double worst = 0;
      for (double f : {0.1, 1.0, 8.0, 30.0, f2})
        worst = std::max(worst, std::abs(cs::tcpCompliance(lin, f)(0, 0) - stand.at(f)) / std::abs(stand.at(f)));
      std::printf("  compliance against the stand's torque loop (ideal measurement): %.2e\n", worst);
      EXPECT_LT(worst, 5e-13);  // two exact linearisations in two codes: 1.0e-13 measured
    } else {
      EXPECT_GT(at20, 3.7) << M;  // 3.74, 4.76 and 4.84 dB: the identity is lost
    }
  }
}

// The same cantilevers under a cascade whose model has their modes: the TCP law then
// solves w'' = sum_n q_n'' = A - x'' exactly, so the reference-to-TCP response is the
// identity at every frequency and the remaining modal motion (the beam with its tip held)
// stays stable and damped.
TEST(MechanismCascade, ACascadeThatKnowsTheModesHoldsTheIdentity) {
  const cs::MechanismCascade lumped(cs::paperStand());
  for (int M = 2; M <= 3; ++M) {
    const cs::Mechanism<double> plant = cs::paperStandModal(M);
    const cs::MechanismCascade modal(plant);
    const cs::MechanismLoopLinearization lin =
        M == 2 ? cs::linearizeMechanismLoop<8, 3>(plant, modal) : cs::linearizeMechanismLoop<10, 3>(plant, modal);
    const cs::MechanismLoopLinearization blind =
        M == 2 ? cs::linearizeMechanismLoop<8, 3>(plant, lumped) : cs::linearizeMechanismLoop<10, 3>(plant, lumped);
    double worst = 0;
    for (double f : cs::logGrid(0.1, 1000.0, 200)) worst = std::max(worst, std::abs(cs::FrequencyResponse::db(cs::referenceToTcp(lin, f)(0, 0))));
    const double f2 = 67.7508;  // the second mode [Hz]
    std::printf("modal cascade M=%d: largest real part %.4f 1/s; |H| within %.2e dB of 0 dB, 0.1-1000 Hz; "
                "compliance at %.2f Hz %.4e m/N (lumped cascade %.4e)\n",
                M, cs::largestRealPart(lin), worst, f2, std::abs(cs::tcpCompliance(lin, f2)(0, 0)),
                std::abs(cs::tcpCompliance(blind, f2)(0, 0)));
    EXPECT_LT(worst, 5e-11) << M;  // the exact linearisation's rounding: 1.1e-11 and 6.0e-12 dB measured
    // The price: the TCP compliance at the second mode, 1.8279e-5 (M = 2) and 4.1011e-5 m/N
    // (M = 3) against the lumped cascade's 6.2389e-6 (docs/mechanisms.md, "Spillover");
    // exact linear figures, held to the 1e-4 that these five-digit values carry.
    const double g_modal = std::abs(cs::tcpCompliance(lin, f2)(0, 0));
    EXPECT_NEAR(g_modal, M == 2 ? 1.8279e-5 : 4.1011e-5, 1e-4 * g_modal) << M;
    EXPECT_NEAR(std::abs(cs::tcpCompliance(blind, f2)(0, 0)), 6.2389e-6, 1e-4 * 6.2389e-6) << M;
    // What the identity leaves: the beam's motion with its tip held, sum_n q_n = 0, the
    // modes coupled by the tip force alone. Its poles, from the reduced pencil
    // Z^T (M s^2 + C s + K) Z on the null space Z of (1 ... 1), must be poles of the loop.
    const auto& modes = plant.directions[0].modes;
    Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(M, M - 1);
    Eigen::VectorXd mass(M), damping(M), stiffness(M);
    for (int n = 0; n < M; ++n) {
      const auto& q = modes[static_cast<std::size_t>(n)];
      mass[n] = q.mass, damping[n] = q.damping, stiffness[n] = q.stiffness;
      if (n > 0) Z(0, n - 1) = 1, Z(n, n - 1) = -1;
    }
    const Eigen::MatrixXd Mr = Z.transpose() * mass.asDiagonal() * Z, Cr = Z.transpose() * damping.asDiagonal() * Z,
                          Kr = Z.transpose() * stiffness.asDiagonal() * Z;
    Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(2 * (M - 1), 2 * (M - 1));
    companion.topRightCorner(M - 1, M - 1).setIdentity();
    companion.bottomLeftCorner(M - 1, M - 1) = -Mr.ldlt().solve(Kr);
    companion.bottomRightCorner(M - 1, M - 1) = -Mr.ldlt().solve(Cr);
    const Eigen::VectorXcd held = companion.eigenvalues(), loop = lin.A.eigenvalues();
    for (Eigen::Index k = 0; k < held.size(); ++k) {
      double nearest = 1e300;
      for (Eigen::Index l = 0; l < loop.size(); ++l) nearest = std::min(nearest, std::abs(loop[l] - held[k]));
      std::printf("  tip held: pole %.4f %+.4fi 1/s (%.3f Hz), nearest loop pole %.2e away\n", held[k].real(),
                  held[k].imag(), std::abs(held[k]) / (2 * 3.14159265358979), nearest / std::abs(held[k]));
      EXPECT_LT(nearest, 1e-10 * std::abs(held[k])) << M;  // eigenvalues' rounding: 1.0e-11 to 2.9e-11 measured
    }
    EXPECT_NEAR(cs::largestRealPart(lin), held.real().maxCoeff(), 1e-6) << M;  // the slowest: a held-tip mode
  }
  // In time: the C3 moves on the three-mode cantilever, tracked to the integrator's error
  // (the lumped cascade's 5.6e-5 m: docs/mechanisms.md).
  cs::IntegratorOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-13;
  const cs::MovesAlong moves{cs::defaultMoves(cs::MoveProfile::c3), Eigen::VectorXd::Ones(1)};
  const cs::Mechanism<double> beam = cs::paperStandModal(3);
  const cs::MechanismRunFigures run = cs::mechanismRunFigures(
      cs::simulateMechanismLoop(cs::MechanismLoop<10, 3, cs::MovesAlong>(beam, cs::MechanismCascade(beam), moves),
                                moves.moves.duration(), moves.moves.breakpoints(), 1e-3, o),
      beam);
  std::printf("modal cascade on the three-mode cantilever, C3 moves: peak error %.3e m, cable forces %.4f..%.4f N\n",
              run.peak_error, run.force_min, run.force_max);
  // 2.0e-14 m measured; the integrator's error moves by factors of 2-3 with the order of
  // the arithmetic (docs/mechanisms.md, "The cascade").
  EXPECT_LT(run.peak_error, 2e-13);
  // A model with another number of modes than the plant (and not the lumped beam) is refused.
  using Loop = cs::MechanismLoop<10, 3, cs::HeldTipReference>;
  const cs::TipReference r(1);
  try {
    Loop(cs::paperStandModal(3), cs::MechanismCascade(cs::paperStandModal(2)), cs::HeldTipReference{&r});
    ADD_FAILURE() << "a two-mode model on a three-mode plant was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2 modes against the plant's 2, 1 and 3"), std::string::npos) << e.what();
  }
}

}  // namespace
