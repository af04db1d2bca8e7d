// The stand's stiffness figures and chatter limits (analysis/compliance.hpp,
// analysis/chatter.hpp) from the generic continuous loop on paperStand(), exactly
// linearised on jets (analysis/mechanism_compliance.hpp), against the stand's own loops
// linearised by the stand's code (complianceModel): two codes of the same equations,
// whose compliances agree to 1e-12 (test_mechanism_cascade.cpp). These are the figures
// reproduce writes as stiffness.* and chatter.torque, chatter.position.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "cablestiff/analysis/chatter.hpp"
#include "cablestiff/analysis/compliance.hpp"
#include "cablestiff/analysis/mechanism_compliance.hpp"
#include "cablestiff/mechanism/continuous_observer.hpp"
#include "cablestiff/mechanism/presets.hpp"
#include "support/error_message.hpp"

namespace cs = cablestiff;

namespace {

struct Variant {
  const char* name;
  cs::LinearModel generic, stand;
};

double relative(double a, double b) { return std::abs(a / b - 1); }

// The torque-mode loop with the true state, with the observer and with the observer that
// estimates the tip force; the position-mode loop with the observer.
std::vector<Variant> variants() {
  using cs::DriveMode;
  const cs::Parameters<double> p;
  const cs::Mechanism<double> stand = cs::paperStand(p);
  // The paper's preload distribution; at the rest its window [10, 100] N does not bind.
  const cs::MechanismCascade cascade(stand, cs::MechanismCascadeSettings{});
  const auto observer = [&](bool force, DriveMode mode) {
    return cs::continuousObserverFor(cascade, cs::observerPolesFor(stand, {}, force), mode);
  };
  cs::LoopSettings ideal;
  ideal.ideal_measurement = true;
  cs::LoopSettings position;
  position.mode = DriveMode::position;
  constexpr cs::MechanismLayout l = cs::paperStandLayout;
  constexpr DriveMode T = DriveMode::torque, P = DriveMode::position;
  return {{"torque, true state",
           cs::tcpComplianceModel(cs::linearizeMechanismLoop<l.plantStates(T), l.filters()>(stand, cascade)),
           cs::complianceModel(cs::Variant::torque_mode, p, ideal)},
          {"torque, observer",
           cs::tcpComplianceModel(cs::linearizeMechanismLoop<l.plantStates(T), l.filters(), T, l.estimate(T, false)>(
               stand, cascade, observer(false, T))),
           cs::complianceModel(cs::Variant::torque_mode, p)},
          {"torque, tip-force observer",
           cs::tcpComplianceModel(cs::linearizeMechanismLoop<l.plantStates(T), l.filters(), T, l.estimate(T, true)>(
               stand, cascade, observer(true, T))),
           cs::complianceModel<cs::DisturbanceObserver>(cs::Variant::torque_mode, p)},
          {"position, observer",
           cs::tcpComplianceModel(cs::linearizeMechanismLoop<l.plantStates(P), l.filters(), P, l.estimate(P, false)>(
               stand, cascade, observer(false, P))),
           cs::complianceModel(cs::Variant::position_mode, p, position)}};
}

}  // namespace

TEST(MechanismCompliance, TheStandsStiffnessFiguresFromTheGenericLoop) {
  const double k = cs::Parameters<double>{}.k;  // [N/m]
  for (const Variant& v : variants()) {
    const cs::StiffnessFigures g = cs::stiffnessFigures(v.generic), s = cs::stiffnessFigures(v.stand);
    const double quasi = relative(g.quasi_static_stiffness, s.quasi_static_stiffness);
    const double least = relative(g.min_dynamic_stiffness, s.min_dynamic_stiffness);
    std::printf("%s: quasi-static %.2e, least dynamic %.2e relative to the stand's; static %.4g and %.4g N/m "
                "(%.2e)\n", v.name, quasi, least, g.static_stiffness, s.static_stiffness,
                relative(g.static_stiffness, s.static_stiffness));
    // The compliances' agreement (up to 8e-13, test_mechanism_cascade.cpp): 0 to 4.1e-13
    // at 0.01 Hz, 1.7e-15 to 1.9e-14 at the least stiffness measured.
    EXPECT_LT(quasi, 2e-12) << v.name;
    EXPECT_LT(least, 1e-13) << v.name;
    EXPECT_EQ(g.min_at_hz, s.min_at_hz) << v.name;  // the same point of the same grid
    // Where the integral holds the true tip the static stiffness is unbounded in both
    // (reproduce's static_unbounded: above 1e9 k); else the same.
    const bool unbounded = s.static_stiffness > 1e9 * k;
    EXPECT_EQ(g.static_stiffness > 1e9 * k, unbounded) << v.name;
    // H(0) = -C A^-1 B_f: in torque mode A (of norm 1e8 1/s) is ill-conditioned, which
    // amplifies the Jacobians' agreement: 2.3e-12 measured, 1.0e-15 in position mode.
    if (!unbounded) {
      EXPECT_LT(relative(g.static_stiffness, s.static_stiffness), 1e-11) << v.name;
    }
  }
}

TEST(MechanismCompliance, TheStandsChatterLimitsFromTheGenericLoop) {
  const std::vector<double> grid = cs::logGrid(0.1, 200, 4000);  // reproduce's
  for (const Variant& v : variants()) {
    const cs::StabilityLobes g = cs::orthogonalCuttingLobes(v.generic, grid, 1e9);
    const cs::StabilityLobes s = cs::orthogonalCuttingLobes(v.stand, grid, 1e9);
    const double width = relative(g.b_lim_abs_m, s.b_lim_abs_m), where = relative(g.f_abs_hz, s.f_abs_hz);
    std::printf("%s: absolute limit %.2e, its frequency %.2e relative to the stand's\n", v.name, width, where);
    // The limit is min Re G's value, to the compliances' agreement (6.7e-16 to 7.1e-14
    // measured). Its frequency is where a quadratic minimum lies, which values that agree
    // to delta place to about sqrt(delta) of the dip's width: 1.8e-8 to 1.5e-7 measured
    // (reproduce writes the limit alone).
    EXPECT_LT(width, 3e-13) << v.name;
    EXPECT_LT(where, 5e-7) << v.name;
  }
}

TEST(MechanismCompliance, ADirectionOutsideTheLoopIsNamed) {
  cs::MechanismLoopLinearization lin;
  lin.A = Eigen::MatrixXd::Identity(2, 2);
  lin.B_force = Eigen::MatrixXd::Zero(2, 1);
  lin.C = Eigen::MatrixXd::Zero(1, 2);
  EXPECT_EQ(messageOf([&] { cs::tcpComplianceModel(lin, 1, 0); }),
            "cablestiff: tcpComplianceModel: direction 1 outside the loop's 0..0");
  EXPECT_EQ(messageOf([&] { cs::tcpComplianceModel(lin, 0, -1); }),
            "cablestiff: tcpComplianceModel: direction -1 outside the loop's 0..0");
}
