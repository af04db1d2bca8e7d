// The stand's stiffness figures and chatter limits (analysis/compliance.hpp,
// analysis/chatter.hpp) from the generic mechanism on paperStand(), exactly linearised on
// jets (analysis/mechanism_compliance.hpp, mechanism/plant_linearization.hpp), against
// the stand's own variants linearised by the stand's code (complianceModel, linearModel):
// two codes of the same equations. These are the figures reproduce writes as stiffness.*
// and chatter.*. The plant without control on every preset against its statics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "cablestiff/analysis/chatter.hpp"
#include "cablestiff/analysis/compliance.hpp"
#include "cablestiff/analysis/mechanism_compliance.hpp"
#include "cablestiff/mechanism/continuous_observer.hpp"
#include "cablestiff/mechanism/plant_linearization.hpp"
#include "cablestiff/mechanism/presets.hpp"
#include "cablestiff/mechanism/statics.hpp"
#include "cablestiff/mechanism/tension_distribution.hpp"
#include "support/error_message.hpp"

namespace cs = cablestiff;

namespace {

// A controlled variant: the generic loop's linearisation; the stand's compliance and
// reference-to-TCP response.
struct LoopVariant {
  const char* name;
  cs::MechanismLoopLinearization loop;
  cs::LinearModel stand, stand_response;
  cs::LinearModel generic() const { return cs::tcpComplianceModel(loop); }
};

double relative(double a, double b) { return std::abs(a / b - 1); }

// The torque-mode loop with the true state, with the observer and with the observer that
// estimates the tip force; the position-mode loop with the observer.
std::vector<LoopVariant> variants() {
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
  constexpr cs::MechanismLayout l = cs::paperStandLayout;
  constexpr DriveMode T = DriveMode::torque, P = DriveMode::position;
  const cs::Variant torque = cs::Variant::torque_mode, position = cs::Variant::position_mode;
  return {{"torque, true state", cs::linearizeMechanismLoop<l.plantStates(T), l.filters()>(stand, cascade),
           cs::complianceModel(torque, p, ideal), cs::linearModel(torque, p, ideal)},
          {"torque, observer",
           cs::linearizeMechanismLoop<l.plantStates(T), l.filters(), T, l.estimate(T, false)>(stand, cascade,
                                                                                                observer(false, T)),
           cs::complianceModel(torque, p), cs::linearModel(torque, p)},
          {"torque, tip-force observer",
           cs::linearizeMechanismLoop<l.plantStates(T), l.filters(), T, l.estimate(T, true)>(stand, cascade,
                                                                                               observer(true, T)),
           cs::complianceModel<cs::DisturbanceObserver>(torque, p),
           cs::linearModel<cs::DisturbanceObserver>(torque, p)},
          {"position, observer",
           cs::linearizeMechanismLoop<l.plantStates(P), l.filters(), P, l.estimate(P, false)>(stand, cascade,
                                                                                                observer(false, P)),
           cs::complianceModel(position, p), cs::linearModel(position, p)}};
}

}  // namespace

TEST(MechanismCompliance, TheStandsStiffnessFiguresFromTheGenericLoop) {
  const double k = cs::Parameters<double>{}.k;  // [N/m]
  for (const LoopVariant& v : variants()) {
    const cs::StiffnessFigures g = cs::stiffnessFigures(v.generic()), s = cs::stiffnessFigures(v.stand);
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
  for (const LoopVariant& v : variants()) {
    const cs::StabilityLobes g = cs::orthogonalCuttingLobes(v.generic(), grid, 1e9);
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

// reproduce's frf.continuous.torque.chirp_max_abs_db_diff compares a chirp's response
// with the torque loop's with the observer: the generic's against the stand's.
TEST(MechanismCompliance, TheStandsReferenceResponsesFromTheGenericLoop) {
  const std::vector<double> grid = cs::logGrid(0.1, 50, 400);
  for (const LoopVariant& v : variants()) {
    const double db = cs::referenceToTcpResponse(v.loop, grid).maxDbDifference(v.stand_response.on(grid));
    std::printf("%s: reference to TCP within %.2e dB of the stand's\n", v.name, db);
    // The same loops in two codes: 1.9e-14 to 6.4e-13 dB measured.
    EXPECT_LT(db, 3e-12) << v.name;
  }
}

namespace {
// The paper's preload distribution of no tip force: the tensions of the rest [N].
Eigen::VectorXd restTensions(const cs::Mechanism<double>& m) {
  cs::MechanismData<double> data(m);
  const cs::MechanismLayout l(m);
  cs::computeCables(m, data, Eigen::VectorXd::Zero(l.states()), cs::MechanismInput<double>(m));
  Eigen::MatrixXd A(l.directions, l.cables);
  cs::structureMatrix(m, data, A);
  const bool square = l.cables == l.directions + 1;
  return cs::TensionDistributor(l.cables, l.directions, square ? cs::TensionMethod::preload
                                                               : cs::TensionMethod::closedForm)
      .tensionsFor(A, Eigen::VectorXd::Zero(l.directions));
}
}  // namespace

// The variants without control on paperStand(): the structure alone is the beam alone,
// the drives held the pre-stressed cables with the drives locked (plant.hpp's equations,
// analysis/linear.hpp), in compliance and in the response to the cart's motion.
TEST(MechanismCompliance, WithoutControlThePapersStandIsTheStandsVariants) {
  const cs::Parameters<double> p;
  const cs::Mechanism<double> stand = cs::paperStand(p);
  const cs::MechanismLoopLinearization held = cs::linearizeHeldDrives(stand, restTensions(stand));
  const cs::MechanismLoopLinearization alone = cs::linearizeStructure(stand);
  struct Pair {
    const char* name;
    const cs::MechanismLoopLinearization& generic;
    cs::Variant variant;
  };
  for (const Pair& v : {Pair{"beam alone", alone, cs::Variant::beam_alone},
                        Pair{"drives held", held, cs::Variant::prestressed}}) {
    const cs::LinearModel G = cs::complianceModel(v.variant, p), H = cs::linearModel(v.variant, p);
    double compliance = 0, response = 0;
    for (double f : {0.0, 0.1, 1.0, 10.8, 30.0, 61.1, 200.0}) {
      compliance = std::max(compliance, std::abs(cs::tcpCompliance(v.generic, f)(0, 0) / G.at(f) - 1.0));
      // Against the larger of |H| and 1: the generic response is 1 + C (sI - A)^-1 B (the
      // TCP on the cart), which cancels to |H| << 1 above the resonances.
      const std::complex<double> h = H.at(f);
      response = std::max(response, std::abs(cs::referenceToTcp(v.generic, f)(0, 0) - h) / std::max(1.0, std::abs(h)));
    }
    std::printf("%s: compliance %.2e relative, response to the cart %.2e from the stand's\n", v.name, compliance,
                response);
    // The same equations, the structure's in closed form in both; the held drives' on
    // jets against the stand's automatic differentiation: 1.6e-15 and 7.1e-15 measured
    // in the compliance, 1.8e-15 and 3.3e-15 in the response.
    EXPECT_LT(compliance, 3e-14) << v.name;
    EXPECT_LT(response, 1.5e-14) << v.name;
  }
  // The figures reproduce writes from them.
  const double stiffness = relative(cs::stiffnessFigures(cs::tcpComplianceModel(alone)).min_dynamic_stiffness,
                                    cs::stiffnessFigures(cs::complianceModel(cs::Variant::beam_alone, p))
                                        .min_dynamic_stiffness);
  const std::vector<double> grid = cs::logGrid(0.1, 200, 4000);
  const auto limit = [&](const cs::LinearModel& G) { return cs::orthogonalCuttingLobes(G, grid, 1e9).b_lim_abs_m; };
  const double beam = relative(limit(cs::tcpComplianceModel(alone)),
                               limit(cs::complianceModel(cs::Variant::beam_alone, p)));
  const double cables = relative(limit(cs::tcpComplianceModel(held)),
                                 limit(cs::complianceModel(cs::Variant::prestressed, p)));
  std::printf("beam alone's least stiffness %.2e, chatter limits %.2e (beam alone), %.2e (drives held)\n", stiffness,
              beam, cables);
  // 0, 0 and 3.3e-16 measured.
  EXPECT_LT(stiffness, 2e-15);
  EXPECT_LT(beam, 2e-15);
  EXPECT_LT(cables, 2e-15);
}

// On every preset the drives-held compliance at 0 Hz, -C A^-1 B_f from the equations on
// jets, is the inverse of the statics' tip stiffness (mechanism/statics.hpp: the cables'
// elastic and tension-dependent terms from their hand-derived Hessians, the modes in
// series), d x d; the structure alone's is diag(sum_n 1/k_n).
TEST(MechanismCompliance, HeldDrivesStaticComplianceIsTheStaticsStiffness) {
  for (const cs::Mechanism<double>& m : {cs::paperStand(), cs::paperStandModal(3), cs::quill4()}) {
    const Eigen::VectorXd T = restTensions(m);
    const cs::MechanismLoopLinearization held = cs::linearizeHeldDrives(m, T);
    const cs::MechanismRest<double> rest = cs::mechanismRest(m, T);
    cs::MechanismData<double> data(m);
    cs::computeCables(m, data, rest.state, cs::MechanismInput<double>(m));
    const Eigen::MatrixXd K = cs::tipStiffness(m, data).total();
    const Eigen::MatrixXd static_compliance = cs::tcpCompliance(held, 0.0).real();
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(K.rows(), K.cols());
    const double statics = (static_compliance * K - I).cwiseAbs().maxCoeff();
    const cs::MechanismLoopLinearization alone = cs::linearizeStructure(m);
    double structure = 0;
    for (int j = 0; j < m.directionCount(); ++j) {
      double c = 0;  // [m/N]
      for (const cs::StructureMode<double>& q : m.directions[static_cast<std::size_t>(j)].modes) c += 1 / q.stiffness;
      structure = std::max(structure, std::abs(cs::tcpCompliance(alone, 0.0)(j, j).real() / c - 1));
    }
    std::printf("%s: held drives' static compliance times the statics' stiffness within %.2e of I; the structure's "
                "within %.2e of sum 1/k_n\n", m.name.c_str(), statics, structure);
    // Two derivations of the same stiffness: 0 to 2.2e-16 measured; the structure's
    // compliance 0.
    EXPECT_LT(statics, 1e-15) << m.name;
    EXPECT_LT(structure, 1e-15) << m.name;
  }
}

TEST(MechanismCompliance, ADirectionOutsideTheLoopIsNamed) {
  cs::MechanismLoopLinearization lin;
  lin.A = Eigen::MatrixXd::Identity(2, 2);
  lin.B_force = Eigen::MatrixXd::Zero(2, 1);
  lin.C = Eigen::MatrixXd::Zero(1, 2);
  EXPECT_EQ(messageOf([&] { cs::tcpComplianceModel(lin, 1, 0); }),
            "cablestiff: tcpComplianceModel: direction 1 outside the linearisation's directions [0, 1)");
  EXPECT_EQ(messageOf([&] { cs::tcpComplianceModel(lin, 0, -1); }),
            "cablestiff: tcpComplianceModel: direction -1 outside the linearisation's directions [0, 1)");
  EXPECT_EQ(messageOf([&] { cs::referenceToTcpResponse(lin, {1.0}, 0, 1); }),
            "cablestiff: referenceToTcpResponse: direction 1 outside the linearisation's directions [0, 1)");
}
