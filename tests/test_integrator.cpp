// The integrators (CVODE BDF and Adams, ARKODE ERKStep): exact solutions, discontinuities,
// errors carried across C frames.
#include <cablestiff/cablestiff.hpp>
#include <cablestiff/sim/integrator.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace cablestiff;

namespace {

std::vector<double> grid(double t0, double t1, double dt) {
  std::vector<double> t;
  for (int i = 1; t0 + i * dt <= t1 + 1e-12; ++i) t.push_back(t0 + i * dt);
  return t;
}

// Free vibration of m x'' + b x' + k x = 0 from (x0, 0): the exact damped oscillator.
double dampedOscillator(const Parameters<double>& p, double x0, double t) {
  const double w = std::sqrt(p.k / p.m), z = p.b / (2 * std::sqrt(p.k * p.m));
  const double wd = w * std::sqrt(1 - z * z);
  return x0 * std::exp(-z * w * t) * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t));
}

// x' = u(t) with a unit step of u at t_step; exact x = max(0, t - t_step).
struct StepInput {
  static constexpr int size = 1;
  double t_step = 0.25;
  void rhs(double t, const Eigen::Matrix<double, 1, 1>&, Eigen::Matrix<double, 1, 1>& dx) const {
    dx[0] = t >= t_step ? 1.0 : 0.0;
  }
};

// Harmonic oscillator with a plain double rhs (no AD): CVODE's difference quotients.
struct PlainOscillator {
  static constexpr int size = 2;
  void rhs(double, const Eigen::Vector2d& x, Eigen::Vector2d& dx) const { dx << x[1], -x[0]; }
};

struct ThrowsAt {
  static constexpr int size = 1;
  double t_fail;
  void rhs(double t, const Eigen::Matrix<double, 1, 1>& x, Eigen::Matrix<double, 1, 1>& dx) const {
    if (t > t_fail) throw std::out_of_range("the system gave up");
    dx = -x;
  }
};

struct NaNAfter {
  static constexpr int size = 1;
  double t_bad;
  void rhs(double t, const Eigen::Matrix<double, 1, 1>& x, Eigen::Matrix<double, 1, 1>& dx) const {
    dx[0] = t > t_bad ? std::numeric_limits<double>::quiet_NaN() : -x[0];
  }
};

std::string methodName(IntegratorMethod m) {
  switch (m) {
    case IntegratorMethod::adams: return "Adams";
    case IntegratorMethod::bdf: return "BDF";
    case IntegratorMethod::rungeKutta: return "RungeKutta";
  }
  return "unknown";
}

}  // namespace

class EveryMethod : public ::testing::TestWithParam<IntegratorMethod> {
 protected:
  IntegratorOptions options() const {
    IntegratorOptions o;
    o.method = GetParam();
    return o;
  }
};

INSTANTIATE_TEST_SUITE_P(Integrator, EveryMethod,
                         ::testing::Values(IntegratorMethod::adams, IntegratorMethod::bdf,
                                           IntegratorMethod::rungeKutta),
                         [](const auto& info) { return methodName(info.param); });

TEST_P(EveryMethod, BeamReleaseMatchesTheExactDampedOscillatorTo1e9m) {
  // Cart fixed, no cables, released from 1 mm (scenario "Free vibration", docs/model.md).
  const BeamAloneSystem<> beam{};
  IntegratorOptions opt = options();
  opt.rtol = 1e-12;
  opt.atol = 1e-16;
  opt.max_steps = 1000000;
  const auto out = integrate(beam, 0.0, Eigen::Vector2d(1e-3, 0.0), grid(0.0, 3.0, 1e-3), {}, opt);
  ASSERT_EQ(out.t.size(), 3000u);
  double max_err = 0;
  for (std::size_t i = 0; i < out.t.size(); ++i)
    max_err = std::max(max_err, std::abs(out.x[i][0] - dampedOscillator(beam.params, 1e-3, out.t[i])));
  EXPECT_LT(max_err, 1e-9);
  std::ostringstream os;
  os << std::scientific << max_err;
  RecordProperty("max_error_m", os.str());
}

TEST(RungeKutta, EveryTableMatchesTheExactDampedOscillator) {
  const BeamAloneSystem<> beam{};
  for (RungeKuttaTable table :
       {RungeKuttaTable::cashKarp45, RungeKuttaTable::dormandPrince45, RungeKuttaTable::verner65}) {
    IntegratorOptions opt;
    opt.method = IntegratorMethod::rungeKutta;
    opt.table = table;
    opt.rtol = 1e-11;
    opt.atol = 1e-15;
    const auto out = integrate(beam, 0.0, Eigen::Vector2d(1e-3, 0.0), grid(0.0, 1.0, 1e-3), {}, opt);
    double max_err = 0;
    for (std::size_t i = 0; i < out.t.size(); ++i)
      max_err = std::max(max_err, std::abs(out.x[i][0] - dampedOscillator(beam.params, 1e-3, out.t[i])));
    EXPECT_LT(max_err, 1e-10) << "table " << static_cast<int>(table);
  }
}

TEST_P(EveryMethod, StopsExactlyAtBreakpoints) {
  IntegratorOptions opt = options();
  opt.rtol = 1e-10;
  opt.atol = 1e-14;
  const auto times = grid(0.0, 1.0, 0.01);
  const auto out = integrate(StepInput{}, 0.0, Eigen::Matrix<double, 1, 1>::Zero(), times, {0.25}, opt);
  double max_err = 0;
  for (std::size_t i = 0; i < times.size(); ++i)
    max_err = std::max(max_err, std::abs(out.x[i][0] - std::max(0.0, times[i] - 0.25)));
  EXPECT_LT(max_err, 1e-12);
}

TEST(Cvode, PlainSystemUsesDifferenceQuotientJacobian) {
  IntegratorOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-12;
  Integrator<PlainOscillator> cv(PlainOscillator{}, 0.0, Eigen::Vector2d(1.0, 0.0), opt);
  const Eigen::Vector2d x = cv.advanceTo(2 * M_PI);
  EXPECT_NEAR(x[0], 1.0, 1e-7);
  EXPECT_NEAR(x[1], 0.0, 1e-7);
  EXPECT_DOUBLE_EQ(cv.time(), 2 * M_PI);
  EXPECT_GT(cv.statistics().steps, 0);
}

TEST(Cvode, AutomaticAndDifferenceQuotientJacobiansAgree) {
  // Torque-mode plant released 0.5 mm off the pre-loaded rest, holding currents applied.
  const Parameters<double> p;
  const auto rest = preloadedRest(p, 30.0);
  const auto holding = rest.holding;
  auto sys = TorqueModeSystem<FixedCart, std::function<DriveCurrents<double>(double)>>{
      p, FixedCart{}, [holding](double) { return holding; }};
  PlantState<double> x0 = rest.state;
  x0[idx::xn] = 5e-4;
  IntegratorOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-13;
  Integrator<decltype(sys)> ad(sys, 0.0, x0, opt);
  opt.jacobian = JacobianSource::differenceQuotient;
  Integrator<decltype(sys)> dq(sys, 0.0, x0, opt);
  const PlantState<double> xa = ad.advanceTo(0.2), xd = dq.advanceTo(0.2);
  EXPECT_LT((xa - xd).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_GT(ad.statistics().jac_evals, 0);
  // The cables damp the tip back to the rest position.
  EXPECT_LT(std::abs(xa[idx::xn]), 5e-5);
}

TEST_P(EveryMethod, RestartAtADiscontinuityContinuesTheExactSolution) {
  // Harmonic oscillator, velocity reversed at t = 1: then x(t) = cos(2 - t) exactly.
  IntegratorOptions opt = options();
  opt.rtol = 1e-11;
  opt.atol = 1e-13;
  Integrator<PlainOscillator> cv(PlainOscillator{}, 0.0, Eigen::Vector2d(1.0, 0.0), opt);
  Eigen::Vector2d x = cv.advanceTo(1.0);
  cv.restart(1.0, Eigen::Vector2d(x[0], -x[1]));
  for (double t : {1.001, 1.5, 2.0, 3.7}) {
    x = cv.advanceTo(t);
    EXPECT_NEAR(x[0], std::cos(2.0 - t), 1e-9) << "t = " << t;
  }
  EXPECT_EQ(cv.statistics().restarts, 1);
}

TEST_P(EveryMethod, ExceptionFromTheSystemCrossesTheCFrames) {
  Integrator<ThrowsAt> cv(ThrowsAt{0.5}, 0.0, Eigen::Matrix<double, 1, 1>::Ones(), options());
  EXPECT_NO_THROW(cv.advanceTo(0.4));
  EXPECT_THROW(cv.advanceTo(1.0), std::out_of_range);
}

TEST_P(EveryMethod, NonFiniteRightHandSideStopsWithFlagAndTime) {
  Integrator<NaNAfter> cv(NaNAfter{0.3}, 0.0, Eigen::Matrix<double, 1, 1>::Ones(), options());
  try {
    cv.advanceTo(1.0);
    FAIL() << "no exception";
  } catch (const IntegrationError& e) {
    const char* prefix = GetParam() == IntegratorMethod::rungeKutta ? "ARK_" : "CV_";
    EXPECT_EQ(e.flagName().rfind(prefix, 0), 0u) << e.flagName();
    EXPECT_LT(e.flag(), 0);
    if (GetParam() == IntegratorMethod::rungeKutta) {
      // ERKStep cannot retry a failed stage (ARK_UNREC_RHSFUNC_ERR): the time is the
      // failing stage's, within the step after 0.3 s (a few ms here).
      EXPECT_EQ(e.flagName(), "ARK_UNREC_RHSFUNC_ERR");
      EXPECT_GT(e.time(), 0.3);
      EXPECT_LT(e.time(), 0.32);
    } else {  // CVODE shrinks the step onto the first non-finite value
      EXPECT_NEAR(e.time(), 0.3, 1e-3);
    }
    const std::string what = e.what();
    EXPECT_NE(what.find(e.flagName()), std::string::npos) << what;
    EXPECT_NE(what.find("not finite"), std::string::npos) << what;
  }
}

TEST(Cvode, BadArgumentsThrow) {
  const BeamAloneSystem<> beam{};
  EXPECT_THROW(integrate(beam, 0.0, Eigen::Vector2d(std::nan(""), 0.0), {1.0}), std::invalid_argument);
  EXPECT_THROW(integrate(beam, 0.0, Eigen::Vector2d(1e-3, 0.0), {0.2, 0.1}), std::invalid_argument);
  EXPECT_THROW(integrate(beam, 0.0, Eigen::Vector2d(1e-3, 0.0), {-1.0}), std::invalid_argument);
  IntegratorOptions opt;
  opt.rtol = -1;
  EXPECT_THROW(integrate(beam, 0.0, Eigen::Vector2d(1e-3, 0.0), {0.1}, {}, opt), std::invalid_argument);
  Integrator<BeamAloneSystem<>> cv(beam, 0.0, Eigen::Vector2d(1e-3, 0.0));
  cv.advanceTo(0.1);
  EXPECT_THROW(cv.advanceTo(0.05), std::invalid_argument);
}

TEST_P(EveryMethod, ImpossibleGeometryDuringARunSurfacesAsDomainError) {
  // Drives locked at zero and the tip launched far to the left, through drive 1.
  const LockedCablesSystem<> sys{};
  Integrator<LockedCablesSystem<>> cv(sys, 0.0, Eigen::Vector2d(-0.59, -500.0), options());
  EXPECT_THROW(cv.advanceTo(0.01), std::domain_error);
}
