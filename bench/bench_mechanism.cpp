// Speed figures of the generic equations and sampled controller (docs/performance.md), in a translation
// unit of their own: in the stand's (bench_cablestiff.cpp) its code slowed the stand's
// benchmarks (docs/performance.md, "A translation unit's neighbours").
#include <cablestiff/mechanism/controller.hpp>
#include <cablestiff/mechanism/presets.hpp>
#include <cablestiff/mechanism/statics.hpp>
#include <cablestiff/mechanism/sampled_loop.hpp>
#include <cablestiff/mechanism/tip_paths.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "support/allocation_count.hpp"

namespace {

using namespace cablestiff;

// The equations of motion of any mechanism (mechanism/dynamics.hpp, M1-M4), at the state
// of the stand's BM_TorquePlantRhs: the paper's stand (arg 0), the three-mode cantilever
// (arg 1), the four-cable quill (arg 2).
void BM_MechanismRhs(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Mechanism<double> m = which == 0 ? paperStand() : which == 1 ? paperStandModal(3) : quill4();
  MechanismData<double> data(m);
  const MechanismRest<double> rest = mechanismRest(m, Eigen::VectorXd(Eigen::VectorXd::Constant(m.cableCount(), 30.0)));
  const MechanismLayout& l = data.layout;
  MechanismInput<double> u(m);
  u.currents = rest.holding;
  u.cart.setConstant(1e-4);
  Eigen::VectorXd x = rest.state, dx(l.states());
  x[l.mode(0, 0)] += 1e-4, x[l.rate(l.mode(0, 0))] += 1e-3;
  for (auto _ : state) {
    mechanismRhs(m, data, x, u, dx);
    benchmark::DoNotOptimize(dx.data());
    x[l.rate(l.mode(0, 0))] += 1e-12;  // a new input every call
  }
  state.SetLabel(which == 0 ? "paper stand" : which == 1 ? "3-mode cantilever" : "four-cable quill");
}
BENCHMARK(BM_MechanismRhs)->Arg(0)->Arg(1)->Arg(2);

// The generic sampled controller's step (mechanism/controller.hpp: observer update and
// cascade) along the C3 moves: the paper's stand (arg 0), the three-mode cantilever with
// its modes known (arg 1), the four-cable quill (arg 2, improved closed form); in torque
// mode (second arg 0) and in position mode with the servos read at the command (1: the
// servo iteration). The measurements are those of the closed loop's run (mechanismFlow),
// replayed; heap allocations counted.
void BM_MechanismControllerStep(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const bool position = state.range(1) == 1;
  const Mechanism<double> m = which == 0 ? paperStand() : which == 1 ? paperStandModal(3) : quill4();
  MechanismControllerSettings s;
  s.cascade.method = which == 2 ? TensionMethod::improved : TensionMethod::preload;
  s.drive_mode = position ? DriveMode::position : DriveMode::torque;
  const MovesAlong moves{defaultMoves(MoveProfile::c3), Eigen::VectorXd::Ones(m.directionCount())};
  const int samples = 1600;
  MechanismController ctl(m, s);
  std::vector<Eigen::VectorXd> y(samples + 1, Eigen::VectorXd(ctl.observer().measurementSize()));
  ctl.initialise(0.0, moves);
  {
    MechanismController loop = ctl;
    MechanismData<double> data(m);
    Eigen::VectorXd x = loop.observer().restState();
    for (int k = 1; k <= samples; ++k) {
      x = mechanismFlow(m, data, loop.command(), moves, (k - 1) * 1e-3, x, 1e-3, 16);
      loop.observer().measure(x, y[static_cast<std::size_t>(k)]);
      loop.step(k * 1e-3, y[static_cast<std::size_t>(k)], moves);
    }
  }
  const MechanismController start = ctl;
  int k = 0;
  long allocations = 0, irregular = 0;
  for (auto _ : state) {
    if (++k > samples) {
      state.PauseTiming();
      ctl = start, k = 1;
      state.ResumeTiming();
    }
    const long before = allocation_counter::allocations;
    allocation_counter::counting = true;
    const MechanismCommand& c = ctl.step(k * 1e-3, y[static_cast<std::size_t>(k)], moves);
    allocation_counter::counting = false;
    allocations += allocation_counter::allocations - before;
    irregular += !c.status.regular() || c.infeasible;
    benchmark::DoNotOptimize(c.currents[0]);
  }
  state.counters["allocations"] = static_cast<double>(allocations);
  state.counters["irregular"] = static_cast<double>(irregular);
  state.SetLabel(std::string(which == 0 ? "paper stand" : which == 1 ? "3-mode cantilever, modes known" : "four-cable quill") +
                 (position ? ", position mode" : ", torque mode"));
}
BENCHMARK(BM_MechanismControllerStep)->ArgsProduct({{0, 1, 2}, {0, 1}});

}  // namespace
