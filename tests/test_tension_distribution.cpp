// Tension distributions against brute force: the balance and the bounds of every answer,
// and, where the improved closed form says no tensions exist, an exact vertex
// enumeration of the feasible polytope agreeing that none do.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "cablestiff/jet.hpp"
#include "cablestiff/mechanism/presets.hpp"
#include "cablestiff/mechanism/statics.hpp"
#include "cablestiff/mechanism/tension_distribution.hpp"
#include "cablestiff/plant.hpp"
#include "support/feasible_by_vertices.hpp"

namespace cs = cablestiff;

namespace {

Eigen::MatrixXd structureAt(const cs::Mechanism<double>& m, const Eigen::VectorXd& tip_offset) {
  cs::MechanismData<double> data(m);
  const cs::MechanismLayout l(m);
  Eigen::VectorXd s = Eigen::VectorXd::Zero(l.states());
  for (int j = 0; j < l.directions; ++j) s[l.mode(j, 0)] = tip_offset[j];
  cs::computeCables(m, data, s, cs::MechanismInput<double>(m));
  Eigen::MatrixXd A(l.directions, l.cables);
  cs::structureMatrix(m, data, A);
  return A;
}

struct Tally {
  int feasible = 0, infeasible = 0, closed_form_missed = 0, improved_exact = 0;
};

Tally checkRandomWrenches(const cs::Mechanism<double>& m, int count, double range) {
  const cs::MechanismLayout l(m);
  const cs::TensionBounds bounds{10, 100, 30};
  cs::TensionDistributor closed(l.cables, l.directions, cs::TensionMethod::closedForm, bounds);
  cs::TensionDistributor improved(l.cables, l.directions, cs::TensionMethod::improved, bounds);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  Tally t;
  for (int k = 0; k < count; ++k) {
    Eigen::VectorXd offset(l.directions), w(l.directions);
    for (int j = 0; j < l.directions; ++j) offset[j] = 0.02 * U(rng), w[j] = range * U(rng);
    const Eigen::MatrixXd A = structureAt(m, offset);
    const bool truth = feasibleByVertices(A, w, bounds.min, bounds.max);
    Eigen::VectorXd f(l.cables), g(l.cables);
    const bool by_closed = closed.distribute(A, w, f);
    if (by_closed) {
      EXPECT_LT((A * f - w).norm(), 1e-9) << k;  // [N]
      EXPECT_GE(f.minCoeff(), bounds.min - 1e-7) << k;
      EXPECT_LE(f.maxCoeff(), bounds.max + 1e-7) << k;
      EXPECT_TRUE(truth) << k;
    }
    const bool by_improved = improved.distribute(A, w, g);
    EXPECT_EQ(by_improved, truth) << k << ": w = " << w.transpose();
    if (by_improved) {
      EXPECT_LT((A * g - w).norm(), 1e-9) << k;
      EXPECT_GE(g.minCoeff(), bounds.min - 1e-7) << k;
      EXPECT_LE(g.maxCoeff(), bounds.max + 1e-7) << k;
    }
    t.feasible += truth;
    t.infeasible += !truth;
    t.closed_form_missed += truth && !by_closed;
  }
  std::printf("%s: %d feasible, %d infeasible wrenches; the plain closed form missed %d\n", m.name.c_str(),
              t.feasible, t.infeasible, t.closed_form_missed);
  return t;
}

TEST(TensionDistribution, PaperStandAgreesWithBruteForce) {
  const Tally t = checkRandomWrenches(cs::paperStand(), 2000, 150);
  // The draw covers both sides of the border (a window [10, 100] N of ~0.97 N/N cables).
  EXPECT_GT(t.feasible, 200);
  EXPECT_GT(t.infeasible, 200);
}

TEST(TensionDistribution, QuillAgreesWithBruteForce) {
  const Tally t = checkRandomWrenches(cs::quill4(), 2000, 150);
  EXPECT_GT(t.feasible, 200);
  EXPECT_GT(t.infeasible, 200);
  // The plain closed form reports no tensions for some wrenches that have them: the reason
  // for the improved form.
  EXPECT_GT(t.closed_form_missed, 0);
}

// The paper's distribution at the rest: F2 = F2d, F1 from the balance (plant.hpp's rest).
TEST(TensionDistribution, PreloadIsThePapersRest) {
  const cs::Mechanism<double> m = cs::paperStand();
  const Eigen::MatrixXd A = structureAt(m, Eigen::VectorXd::Zero(1));
  cs::TensionDistributor paper(2, 1, cs::TensionMethod::preload, {0, 1000, 30});
  const Eigen::VectorXd f = paper.tensionsFor(A, Eigen::VectorXd::Zero(1));
  const cs::PreloadedRest<double> rest = cs::preloadedRest(cs::Parameters<double>{}, 30.0);
  EXPECT_DOUBLE_EQ(f[1], 30.0);
  EXPECT_NEAR(f[0], rest.F1, 1e-12 * rest.F1);
  // Those tensions hold the rest: mechanismRest accepts them and its drive angles are the
  // paper's.
  const cs::MechanismRest<double> r = cs::mechanismRest(m, f);
  EXPECT_NEAR(r.state[0], rest.state[cs::idx::phi1], 1e-14);
  EXPECT_NEAR(r.state[1], rest.state[cs::idx::phi2], 1e-14);
  EXPECT_NEAR(r.holding[0], rest.holding.i1, 1e-13);
  EXPECT_NEAR(r.holding[1], rest.holding.i2, 1e-13);
  // A pull to +x of 10 N: cable 2 stays at 30 N, cable 1 gives way.
  const Eigen::VectorXd g = paper.tensionsFor(A, Eigen::VectorXd::Constant(1, 10.0));
  EXPECT_DOUBLE_EQ(g[1], 30.0);
  EXPECT_NEAR((A * g)[0], 10.0, 1e-12);
  // The quill at rest under the closed forms: 30 N in every cable.
  const cs::Mechanism<double> q = cs::quill4();
  cs::TensionDistributor improved(4, 2, cs::TensionMethod::improved);
  const Eigen::VectorXd h = improved.tensionsFor(structureAt(q, Eigen::VectorXd::Zero(2)), Eigen::VectorXd::Zero(2));
  EXPECT_NEAR((h.array() - 30.0).abs().maxCoeff(), 0.0, 1e-12);
}

// The distributions on jets: their derivatives in the wrench and the structure matrix
// against two independent truths, for random feasible wrenches on the quill (improved
// closed form, many of them with cables held at a bound) and the paper's stand (preload,
// the regulated tension a variable too):
// - in the wrench, the closed form's own derivative on the active set: df_F/dw =
//   A_F^T (A_F A_F^T)^-1 for the free cables, zero for the held ones, to rounding
//   (measured 4.3e-16 of its largest entry; bound 1e-13);
// - in each entry of A (and in the regulated tension), central differences with a step of
//   1e-6: measured 3.1e-8 (quill) and 2.1e-10 (stand) of the largest derivative, the
//   differences' own error (their truncation: a step of 1e-5 gives 3e-6); bound 1e-7;
// - the value is the double distribution's to rounding (measured 4.4e-16 and 3.1e-15
//   relative; bound 1e-14).
TEST(TensionDistribution, DerivativesOnJetsAreTheClosedFormsOnTheActiveSet) {
  struct Case {
    cs::Mechanism<double> m;
    cs::TensionMethod method;
    cs::TensionBounds bounds;
    double range;  // of the wrench [N]
  };
  const Case cases[] = {{cs::quill4(), cs::TensionMethod::improved, {10, 100, 30}, 150},
                        {cs::paperStand(), cs::TensionMethod::preload, {0, 1000, 30}, 150}};
  constexpr int V = 2 + 2 * 4 + 1;  // wrench, A, regulated tension (the most a case uses)
  using J = cs::Jet<double, V>;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.m.name);
    const cs::MechanismLayout l(c.m);
    const int N = l.cables, d = l.directions;
    cs::TensionDistributor plain(N, d, c.method, c.bounds);
    cs::BasicTensionDistributor<J> jets(N, d, c.method, c.bounds);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> U(-1, 1);
    int checked = 0, with_held = 0;
    double worst_w = 0, worst_a = 0, worst_value = 0;
    for (int k = 0; k < 400 && checked < 60; ++k) {
      Eigen::VectorXd offset(d), w(d);
      for (int j = 0; j < d; ++j) offset[j] = 0.02 * U(rng), w[j] = c.range * U(rng);
      const Eigen::MatrixXd A = structureAt(c.m, offset);
      const double held = 30 + 5 * U(rng);  // the preload's regulated tension [N]
      plain.setRegulatedTension(held);
      Eigen::VectorXd f(N);
      if (!plain.distribute(A, w, f)) continue;
      const Eigen::VectorXi set = plain.activeSet();
      // Nowhere near a change of the active set, where the derivatives jump.
      bool interior = true;
      for (int i = 0; i < N; ++i)
        if (set[i] == 0) interior = interior && f[i] > c.bounds.min + 1 && f[i] < c.bounds.max - 1;
      if (!interior) continue;
      ++checked;
      // The jets: w_j variable j, A(j, i) variable d + i d + j, the regulated tension last.
      cs::DynamicVector<J> wj(d), fj(N);
      cs::DynamicMatrix<J> Aj(d, N);
      for (int j = 0; j < d; ++j) wj[j] = J::variable(w[j], j);
      for (int i = 0; i < N; ++i)
        for (int j = 0; j < d; ++j) Aj(j, i) = J::variable(A(j, i), d + i * d + j);
      jets.setRegulatedTension(J::variable(held, V - 1));
      ASSERT_TRUE(jets.distribute(Aj, wj, fj)) << k;
      ASSERT_EQ(jets.activeSet(), set) << k;
      with_held += (set.array() != 0).any();
      for (int i = 0; i < N; ++i) worst_value = std::max(worst_value, std::abs(fj[i].value() / f[i] - 1));
      // In the wrench: the closed form's derivative.
      std::vector<int> free;
      for (int i = 0; i < N; ++i)
        if (set[i] == 0) free.push_back(i);
      Eigen::MatrixXd AF(d, free.size());
      for (std::size_t c2 = 0; c2 < free.size(); ++c2) AF.col(static_cast<Eigen::Index>(c2)) = A.col(free[c2]);
      const Eigen::MatrixXd dFdw_free = AF.transpose() * (AF * AF.transpose()).inverse();
      Eigen::MatrixXd dfdw = Eigen::MatrixXd::Zero(N, d);
      for (std::size_t c2 = 0; c2 < free.size(); ++c2) dfdw.row(free[c2]) = dFdw_free.row(static_cast<Eigen::Index>(c2));
      Eigen::MatrixXd by_jets(N, d);
      for (int i = 0; i < N; ++i) by_jets.row(i) = fj[i].derivatives().head(d).transpose();
      worst_w = std::max(worst_w, (by_jets - dfdw).cwiseAbs().maxCoeff() / dfdw.cwiseAbs().maxCoeff());
      // In A and the regulated tension: central differences.
      Eigen::MatrixXd by_jets_a(N, V - d), by_differences(N, V - d);
      for (int v = d; v < V; ++v) {
        if (v < V - 1 && (v - d) / d >= N) {  // a variable this case does not use
          by_jets_a.col(v - d).setZero(), by_differences.col(v - d).setZero();
          continue;
        }
        const double h = 1e-6;
        Eigen::MatrixXd Ap = A, Am = A;
        double heldp = held, heldm = held;
        if (v < V - 1)
          Ap((v - d) % d, (v - d) / d) += h, Am((v - d) % d, (v - d) / d) -= h;
        else
          heldp += h, heldm -= h;
        Eigen::VectorXd fp(N), fm(N);
        plain.setRegulatedTension(heldp);
        ASSERT_TRUE(plain.distribute(Ap, w, fp));
        plain.setRegulatedTension(heldm);
        ASSERT_TRUE(plain.distribute(Am, w, fm));
        by_differences.col(v - d) = (fp - fm) / (2 * h);
        for (int i = 0; i < N; ++i) by_jets_a(i, v - d) = fj[i].derivatives()[v];
      }
      worst_a = std::max(worst_a, (by_jets_a - by_differences).cwiseAbs().maxCoeff() /
                                      by_differences.cwiseAbs().maxCoeff());
    }
    std::printf("%s: %d wrenches (%d with cables held), derivatives on jets against the closed form's %.2e, "
                "against central differences %.2e, values %.2e\n",
                c.m.name.c_str(), checked, with_held, worst_w, worst_a, worst_value);
    EXPECT_EQ(checked, 60);
    if (c.method == cs::TensionMethod::improved) {
      EXPECT_GT(with_held, 40);  // 50 of the 60 measured
    }
    EXPECT_LT(worst_w, 1e-13);
    EXPECT_LT(worst_a, 1e-7);
    EXPECT_LT(worst_value, 1e-14);
  }
}

// The distributions' Cholesky factor against Eigen's LDLT (a second method) on random
// symmetric positive definite G of the sizes a mechanism has and beyond, with condition
// numbers up to 1e6; and its refusal of a G that is not positive definite.
TEST(TensionDistribution, TheGramFactorSolvesAsEigensLdlt) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst = 0;
  for (int d = 1; d <= 5; ++d)
    for (int trial = 0; trial < 40; ++trial) {
      Eigen::MatrixXd Q(d, d);
      for (Eigen::Index i = 0; i < Q.size(); ++i) Q(i) = u(rng);
      Q = Eigen::HouseholderQR<Eigen::MatrixXd>(Q).householderQ();
      Eigen::VectorXd lambda(d);
      for (int i = 0; i < d; ++i) lambda[i] = std::pow(10.0, 6.0 * (u(rng) + 1) / 2);  // 1 to 1e6
      const Eigen::MatrixXd G = Q * lambda.asDiagonal() * Q.transpose();
      Eigen::VectorXd y(d);
      for (int i = 0; i < d; ++i) y[i] = u(rng);
      const Eigen::VectorXd expected = G.ldlt().solve(y);
      cs::GramFactor<double> factor(d);
      ASSERT_TRUE(factor.compute(G)) << d;
      factor.solveInPlace(y);
      worst = std::max(worst, (y - expected).norm() / expected.norm() / (lambda.maxCoeff() / lambda.minCoeff()));
    }
  std::printf("Gram factor against Eigen's LDLT: relative difference %.2e per unit of condition number\n", worst);
  // Two backward-stable solves differ by a few eps times the condition number: 3.9e-16
  // measured.
  EXPECT_LT(worst, 1e-15);
  cs::GramFactor<double> factor(2);
  Eigen::Matrix2d indefinite, nan;
  indefinite << 1, 2, 2, 1;
  nan << 1, 0, 0, std::nan("");
  EXPECT_FALSE(factor.compute(indefinite));
  EXPECT_FALSE(factor.compute(nan));
  EXPECT_FALSE(factor.compute(Eigen::Matrix2d::Zero()));
}

TEST(TensionDistribution, InfeasibleWrenchesAndBadSettingsAreNamed) {
  const Eigen::MatrixXd A = structureAt(cs::quill4(), Eigen::VectorXd::Zero(2));
  cs::TensionDistributor improved(4, 2, cs::TensionMethod::improved, {10, 100, 30});
  Eigen::VectorXd w(2);
  w << 250, -3;
  try {
    improved.tensionsFor(A, w);
    ADD_FAILURE() << "a 250 N pull within 100 N cables";
  } catch (const cs::InfeasibleTensions& e) {
    EXPECT_EQ(std::string(e.what()), "cablestiff: no cable tensions within [10, 100] N give the tip force (250, -3) N");
    EXPECT_EQ(e.wrench(), w);
    EXPECT_EQ(e.bounds().max, 100);
  }
  Eigen::VectorXd f = Eigen::VectorXd::Constant(4, -1.0);
  EXPECT_FALSE(improved.distribute(A, w, f));
  EXPECT_EQ(f, Eigen::VectorXd::Constant(4, -1.0));  // untouched
  EXPECT_THROW(cs::TensionDistributor(2, 2, cs::TensionMethod::improved), std::invalid_argument);
  EXPECT_THROW(cs::TensionDistributor(4, 2, cs::TensionMethod::preload), std::invalid_argument);
  try {
    cs::TensionDistributor(4, 2, cs::TensionMethod::closedForm, {50, 40, 45});
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "cablestiff: parameter max (tension bound F_max [N]) must be > F_min, got 40");
  }
}

}  // namespace
