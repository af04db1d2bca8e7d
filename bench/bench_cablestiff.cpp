// Speed figures (issue "Speed and real time"; docs/performance.md): the plant's
// right-hand side, one controller + observer step (with its heap allocations counted),
// the Jacobian by automatic differentiation and by central differences, the default
// trajectory's closed loop and the 120 s chirp sweep with its FFT estimate,
// continuous and sampled, and the integrator choice: time and error against a tight run
// for each method and tolerance. Run: build/bench/bench_cablestiff (see docs/performance.md).
#include <cablestiff/analysis/frf.hpp>
#include <cablestiff/excitation.hpp>
#include <cablestiff/linearize.hpp>
#include <cablestiff/mechanism/cascade.hpp>
#include <cablestiff/mechanism/presets.hpp>
#include <cablestiff/sim/closed_loop.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <utility>

#include "support/allocation_counter.hpp"

namespace {

using namespace cablestiff;

const Parameters<double> P;

void BM_TorquePlantRhs(benchmark::State& state) {
  const auto rest = preloadedRest(P, 30.0);
  PlantState<double> x = rest.state;
  x[idx::xn] = 1e-4, x[idx::dxn] = 1e-3;
  for (auto _ : state) {
    PlantState<double> d = torqueModeRhs(P, x, CartInput<double>{1e-4, 0.0, 0.0}, rest.holding);
    benchmark::DoNotOptimize(d);
    x[idx::dxn] += 1e-12;  // a new input every call
  }
  state.SetLabel("ns per call");
}
BENCHMARK(BM_TorquePlantRhs);

void BM_ControllerObserverStep(benchmark::State& state) {
  CascadeController<DriveMode::torque> ctl(P, CascadeSettings{});
  const MoveSequence traj = defaultMoves();
  ctl.initialise(0.0, traj);
  const auto rest = preloadedRest(P, 30.0);
  Eigen::Vector3d q = rest.state.head<3>();
  double t = 0;
  long allocations = 0;
  for (auto _ : state) {
    t += 1e-3;
    if (t > 1.6) t = 1e-3, ctl.initialise(0.0, traj);
    q[2] = 1e-6 * std::sin(t);
    const long before = allocation_counter::allocations;
    allocation_counter::counting = true;
    const DriveCommand& c = ctl.step(t, q, traj);
    allocation_counter::counting = false;
    allocations += allocation_counter::allocations - before;
    benchmark::DoNotOptimize(c.currents.i1);
  }
  state.counters["allocations"] = static_cast<double>(allocations);
  state.SetLabel("torque mode, one sample: observer update + cascade");
}
BENCHMARK(BM_ControllerObserverStep);

// The generic cascade's laws at one instant (mechanism/cascade.hpp, no observer): the
// paper's stand with its preload distribution (arg 0), the four-cable quill with the
// improved closed form (arg 1); heap allocations counted.
void BM_MechanismCascadeStep(benchmark::State& state) {
  const bool quill = state.range(0) == 1;
  const Mechanism<double> m = quill ? quill4() : paperStand();
  MechanismCascadeSettings s;
  s.method = quill ? TensionMethod::improved : TensionMethod::preload;
  MechanismCascade cascade(m, s);
  const Eigen::VectorXd c = cascade.restFilter();
  const MechanismLayout l(m);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(l.states());
  x.head(l.cables) = c.head(l.cables);
  TipReference r(l.directions);
  MechanismCascadeOutput out(l.cables, l.directions);
  double t = 0;
  long allocations = 0;
  for (auto _ : state) {
    t += 1e-3;
    x[l.mode(0, 0)] = 1e-5 * std::sin(t);  // a new state every call
    const long before = allocation_counter::allocations;
    allocation_counter::counting = true;
    cascade.evaluate(c, x, r, out);
    allocation_counter::counting = false;
    allocations += allocation_counter::allocations - before;
    benchmark::DoNotOptimize(out.currents[0]);
  }
  state.counters["allocations"] = static_cast<double>(allocations);
  state.SetLabel(quill ? "four-cable quill, improved closed form" : "paper stand, preload distribution");
}
BENCHMARK(BM_MechanismCascadeStep)->Arg(0)->Arg(1);

template <bool Automatic>
void BM_TorquePlantJacobian(benchmark::State& state) {
  const auto rest = preloadedRest(P, 30.0);
  const Eigen::Matrix<double, 6, 1> x = rest.state;
  const auto f = [&](const auto& z) {
    using S = typename std::decay_t<decltype(z)>::Scalar;
    return torqueModeRhs(P.cast<S>(), PlantState<S>(z), CartInput<S>{},
                         DriveCurrents<S>{S(rest.holding.i1), S(rest.holding.i2)});
  };
  for (auto _ : state) {
    Eigen::Matrix<double, 6, 6> J;
    if constexpr (Automatic) {
      J = jacobian<6>(f, x);
    } else {  // central differences, 12 evaluations
      for (int j = 0; j < 6; ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
        Eigen::Matrix<double, 6, 1> a = x, b = x;
        a[j] += h, b[j] -= h;
        J.col(j) = (f(a) - f(b)) / (2 * h);
      }
    }
    benchmark::DoNotOptimize(J);
  }
}
BENCHMARK(BM_TorquePlantJacobian<true>)->Name("BM_TorquePlantJacobian/automatic");
BENCHMARK(BM_TorquePlantJacobian<false>)->Name("BM_TorquePlantJacobian/central_differences");

template <class Traj>
void runLoop(benchmark::State& state, const Traj& traj, bool continuous, double duration, bool frf) {
  ClosedLoopOptions o;
  o.continuous = continuous;
  o.duration = duration;
  for (auto _ : state) {
    const ClosedLoopResult r = simulate(P, traj, o);
    if (frf) {
      const FrequencyResponse e = estimateFrfWholeRecord(r.t, r.x_nd, r.x_n, 0.1, 50);
      benchmark::DoNotOptimize(e.H.data());
    }
    benchmark::DoNotOptimize(r.x_n.data());
  }
  // Rates over the run's CPU time: simulated seconds per second, seconds per 1 ms sample.
  state.counters["sim_s_per_s"] = benchmark::Counter(duration * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["s_per_sample"] = benchmark::Counter(duration * 1e3 * state.iterations(),
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_DefaultTrajectory(benchmark::State& state) {
  const MoveSequence traj = defaultMoves();
  runLoop(state, traj, state.range(0) == 0, traj.duration() * state.range(1), false);
  state.SetLabel(state.range(0) == 0 ? "continuous, torque, observer" : "sampled 1 kHz, torque, observer");
}
// Duration 1x, 4x, 16x the 1.7 s trajectory (the moves, then at rest).
BENCHMARK(BM_DefaultTrajectory)->ArgsProduct({{0, 1}, {1, 4, 16}})->Unit(benchmark::kMillisecond);

void BM_ChirpSweepWithFft(benchmark::State& state) {
  const LogChirp chirp;
  runLoop(state, chirp, state.range(0) == 0, chirp.duration(), true);
  state.SetLabel(state.range(0) == 0 ? "120 s, continuous, torque + FFT" : "120 s, sampled 1 kHz, torque + FFT");
}
BENCHMARK(BM_ChirpSweepWithFft)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1);

// The tracking error series of the default trajectory (torque mode, observer) against a
// CVODE BDF run at rtol 1e-12, atol 1e-15: the largest difference over the 1 ms records.
double errorAgainstTightRun(const MoveSequence& traj, bool continuous, const ClosedLoopResult& r) {
  static std::map<bool, ClosedLoopResult> tight;
  if (!tight.count(continuous)) {
    ClosedLoopOptions o;
    o.continuous = continuous;
    o.integrator.method = IntegratorMethod::bdf;
    o.integrator.rtol = 1e-12;
    o.integrator.atol = 1e-15;
    o.integrator.max_steps = 1000000;
    tight.emplace(continuous, simulate(P, traj, o));
  }
  const ClosedLoopResult& ref = tight.at(continuous);
  double d = 0;
  for (std::size_t i = 0; i < ref.error.size(); ++i) d = std::max(d, std::abs(r.error[i] - ref.error[i]));
  return d;
}

const char* methodName(IntegratorMethod m) {
  return m == IntegratorMethod::bdf ? "BDF" : m == IntegratorMethod::adams ? "Adams" : "Runge-Kutta 5(4)";
}

// Arguments: loop (0 continuous, 1 sampled), method (IntegratorMethod), -log10(rtol).
// atol = rtol / 1000 (the tip moves by millimetres).
void BM_IntegratorChoice(benchmark::State& state) {
  const MoveSequence traj = defaultMoves();
  ClosedLoopOptions o;
  o.continuous = state.range(0) == 0;
  o.integrator.method = static_cast<IntegratorMethod>(state.range(1));
  o.integrator.rtol = std::pow(10.0, -static_cast<double>(state.range(2)));
  o.integrator.atol = 1e-3 * o.integrator.rtol;
  ClosedLoopResult r;
  for (auto _ : state) {
    r = simulate(P, traj, o);
    benchmark::DoNotOptimize(r.x_n.data());
  }
  state.counters["error_vs_rtol1e-12_m"] = errorAgainstTightRun(traj, o.continuous, r);
  state.SetLabel(std::string(o.continuous ? "continuous, " : "sampled, ") + methodName(o.integrator.method));
}
BENCHMARK(BM_IntegratorChoice)
    ->ArgsProduct({{0, 1},
                   {static_cast<long>(IntegratorMethod::bdf), static_cast<long>(IntegratorMethod::adams),
                    static_cast<long>(IntegratorMethod::rungeKutta)},
                   {6, 7, 8, 10, 12}})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
