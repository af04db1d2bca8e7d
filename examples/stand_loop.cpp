// The sampled controller in a real-time loop at 1 kHz, as it would run on the stand: one
// thread wakes at absolute deadlines (clock_nanosleep, CLOCK_MONOTONIC), reads the
// measurement, steps CascadeController and hands the currents on; a second thread stands
// in for the stand, integrating the torque-mode plant in real time under the currents it
// was last given (from the instant they were given). The reference repeats the default
// moves. Prints the step time, the wake-up jitter (wake-up minus deadline) and the missed
// deadlines as histograms, the steps whose interval was off Ts by more than the
// controller's tolerance, and the tracking error; writes them to stand_loop.csv.
//   stand_loop [--out DIR] [--duration S] [--fifo 1]
// --fifo 1 asks for SCHED_FIFO (priority 80 for the controller, 70 for the plant) and
// locks the memory; see README, "The controller in a real loop".
#include <cablestiff/control/controller.hpp>
#include <cablestiff/io/csv.hpp>
#include <cablestiff/sim/closed_loop.hpp>
#include <cablestiff/systems.hpp>

#include <pthread.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "support/cli.hpp"

namespace {

using namespace cablestiff;

constexpr long kPeriodNs = 1'000'000;      // the controller's 1 ms
constexpr long kPlantTickNs = 250'000;     // the plant publishes its state every 0.25 ms

// The default moves repeated for as long as the loop runs (they start and end at rest at 0).
struct RepeatedMoves {
  MoveSequence moves = defaultMoves();
  Reference evaluate(double t, Side side = Side::right) const {
    const double T = moves.duration();
    return moves.evaluate(t - std::floor(t / T) * T, side);
  }
};

timespec plus(timespec t, long ns) {
  t.tv_nsec += ns;
  while (t.tv_nsec >= 1'000'000'000) t.tv_nsec -= 1'000'000'000, ++t.tv_sec;
  return t;
}
long nanosecondsBetween(const timespec& a, const timespec& b) {  // b - a
  return (b.tv_sec - a.tv_sec) * 1'000'000'000L + (b.tv_nsec - a.tv_nsec);
}
timespec now() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t;
}

// Counts of durations in microseconds, by bucket upper bounds; no allocation once built.
class Histogram {
 public:
  static constexpr std::array<double, 11> bounds_us = {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, INFINITY};
  void add(double us) {
    std::size_t i = 0;
    while (us > bounds_us[i]) ++i;
    ++counts_[i];
    max_ = std::max(max_, us);
    sum_ += us;
    ++n_;
  }
  long count(std::size_t i) const { return counts_[i]; }
  double max() const { return max_; }
  double mean() const { return n_ ? sum_ / n_ : 0.0; }

 private:
  std::array<long, bounds_us.size()> counts_{};
  double max_ = 0, sum_ = 0;
  long n_ = 0;
};

// A mutex with priority inheritance: the plant thread holding it runs at the controller's
// priority until it lets go, so the controller waits at most for a copy of a few doubles.
class PriorityInheritingMutex {
 public:
  PriorityInheritingMutex() {
    pthread_mutexattr_t a;
    pthread_mutexattr_init(&a);
    pthread_mutexattr_setprotocol(&a, PTHREAD_PRIO_INHERIT);
    pthread_mutex_init(&m_, &a);
    pthread_mutexattr_destroy(&a);
  }
  ~PriorityInheritingMutex() { pthread_mutex_destroy(&m_); }
  PriorityInheritingMutex(const PriorityInheritingMutex&) = delete;
  PriorityInheritingMutex& operator=(const PriorityInheritingMutex&) = delete;
  void lock() { pthread_mutex_lock(&m_); }
  void unlock() { pthread_mutex_unlock(&m_); }

 private:
  pthread_mutex_t m_;
};

// What the threads exchange, each copy under the mutex (a few doubles).
struct Exchange {
  PriorityInheritingMutex m;
  PlantState<double> state;      // published by the plant
  double state_time = 0;         // [s]
  DriveCurrents<double> currents;  // published by the controller
  double command_time = 0;       // when the controller gave them [s]
  long command_number = 0;
};

// SCHED_FIFO at `priority` for thread t: 0, or the error number.
int setRealTime(std::thread& t, int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return pthread_setschedparam(t.native_handle(), SCHED_FIFO, &p);
}

}  // namespace

int main(int argc, char** argv) {
  const auto opt = examples::parseOptions(argc, argv, "The controller at 1 kHz in real time, with its timing table.",
                                          {{"--duration", 30.0, "how long it runs [s]"},
                                           {"--fifo", 0.0,
                                            "1: SCHED_FIFO, priority 80 for the controller, 70 for the plant "
                                            "(needs the privilege)",
                                            true}});
  const double duration = opt.number("--duration");
  if (!(duration > 0) || !std::isfinite(duration)) {
    std::fprintf(stderr, "stand_loop: --duration must be > 0 s, got %g\n", duration);
    return 2;
  }
  const bool fifo = opt.number("--fifo") != 0;
  const Parameters<double>& plant = opt.params;
  const RepeatedMoves traj;
  const long samples = std::lround(duration * 1e9 / kPeriodNs);

  const CascadeSettings settings;
  CascadeController<DriveMode::torque> controller(plant, settings);
  const auto rest = preloadedRest(plant, settings.F2d);
  controller.initialise(0.0, Eigen::Vector3d(rest.state.head<3>()), traj);

  Exchange ex;
  ex.state = rest.state;
  ex.currents = controller.command().currents;
  std::atomic<bool> stop{false};
  const timespec start = plus(now(), 20'000'000);  // both threads start 20 ms from now

  // The stand: the plant under the held currents, from the instant each command was given.
  const DriveCurrents<double> first = ex.currents;
  std::thread plant_thread([&] {
    DriveCurrents<double> held = first;
    const auto cart = [&](double t) {
      const Reference r = traj.evaluate(t);
      return CartInput<double>{r.x, r.dx, 0.0};
    };
    const auto currents = [&](double) { return held; };
    using System = TorqueModeSystem<decltype(cart), decltype(currents)>;
    Integrator<System> integrator(System{plant, cart, currents}, 0.0, rest.state,
                                  ClosedLoopOptions::defaultIntegrator());
    long seen = 0;
    double t_plant = 0;
    for (timespec tick = start; !stop.load(std::memory_order_relaxed); tick = plus(tick, kPlantTickNs)) {
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &tick, nullptr);
      const double t = std::max(t_plant, nanosecondsBetween(start, now()) * 1e-9);
      DriveCurrents<double> next;
      double t_command;
      long number;
      {
        std::lock_guard<PriorityInheritingMutex> lock(ex.m);
        next = ex.currents, t_command = ex.command_time, number = ex.command_number;
      }
      if (number != seen) {  // up to the instant of the new command under the old one
        const double tc = std::clamp(t_command, t_plant, t);
        const PlantState<double> x = integrator.advanceTo(tc);
        held = next;
        integrator.restart(tc, x);
        seen = number;
      }
      const PlantState<double> x = integrator.advanceTo(t);
      t_plant = t;
      std::lock_guard<PriorityInheritingMutex> lock(ex.m);
      ex.state = x, ex.state_time = t;
    }
  });

  // The controller: absolute deadlines every 1 ms; everything it records is preallocated.
  Histogram step_us, jitter_us;
  long missed = 0, interval_off = 0, rejected = 0;
  std::vector<double> error(static_cast<std::size_t>(samples));
  std::thread control_thread([&] {
    for (long k = 1; k <= samples; ++k) {
      const timespec deadline = plus(start, k * kPeriodNs);
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr);
      const timespec woke = now();
      PlantState<double> x;
      double t_x;
      {
        std::lock_guard<PriorityInheritingMutex> lock(ex.m);
        x = ex.state, t_x = ex.state_time;
      }
      const double t = nanosecondsBetween(start, woke) * 1e-9;
      const DriveCommand& cmd = controller.step(t, Eigen::Vector3d(x[idx::phi1], x[idx::phi2], x[idx::xn]), traj);
      const timespec done = now();
      {
        std::lock_guard<PriorityInheritingMutex> lock(ex.m);  // the currents apply from when they exist
        ex.currents = cmd.currents, ex.command_time = nanosecondsBetween(start, done) * 1e-9, ++ex.command_number;
      }
      step_us.add(nanosecondsBetween(woke, done) * 1e-3);
      jitter_us.add(nanosecondsBetween(deadline, woke) * 1e-3);
      if (nanosecondsBetween(plus(deadline, kPeriodNs), done) > 0) ++missed;
      interval_off += cmd.status.interval_off;
      rejected += cmd.status.measurement_rejected;
      error[static_cast<std::size_t>(k - 1)] = traj.evaluate(t_x).x - x[idx::xn];
    }
  });
  if (fifo) {
    int rc = setRealTime(control_thread, 80);
    if (rc == 0) rc = setRealTime(plant_thread, 70);
    if (rc != 0) std::fprintf(stderr, "stand_loop: SCHED_FIFO refused (%s); running at normal priority\n", std::strerror(rc));
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
      std::fprintf(stderr, "stand_loop: mlockall refused (%s)\n", std::strerror(errno));
  }
  control_thread.join();
  stop = true;
  plant_thread.join();

  double peak = 0, sum2 = 0;
  for (double e : error) peak = std::max(peak, std::abs(e)), sum2 += e * e;
  std::printf("controller at 1 kHz for %.1f s (%ld samples), %s\n", duration, samples,
              fifo ? "SCHED_FIFO requested" : "normal priority");
  std::printf("%-12s %14s %16s\n", "up to [us]", "step time", "wake-up jitter");
  std::vector<double> upper, steps, jitters;
  for (std::size_t i = 0; i < Histogram::bounds_us.size(); ++i) {
    std::printf("%-12s %14ld %16ld\n", std::isinf(Histogram::bounds_us[i]) ? "more" : std::to_string(static_cast<int>(Histogram::bounds_us[i])).c_str(),
                step_us.count(i), jitter_us.count(i));
    upper.push_back(Histogram::bounds_us[i]);
    steps.push_back(static_cast<double>(step_us.count(i)));
    jitters.push_back(static_cast<double>(jitter_us.count(i)));
  }
  std::printf("%-12s %14.2f %16.2f\n", "mean [us]", step_us.mean(), jitter_us.mean());
  std::printf("%-12s %14.2f %16.2f\n", "max [us]", step_us.max(), jitter_us.max());
  std::printf("missed deadlines (step done after the next deadline): %ld\n", missed);
  std::printf("steps with the interval off Ts by more than %.0f %%: %ld; measurements rejected: %ld\n",
              100 * settings.interval_tolerance, interval_off, rejected);
  std::printf("tracking error x_nd - x_n at the samples: peak %.3e m, RMS %.3e m\n", peak,
              std::sqrt(sum2 / static_cast<double>(samples)));
  Series table;
  table.add("bucket upper bound [us]", upper).add("step time [count]", steps).add("wake-up jitter [count]", jitters);
  writeCsv(table, opt.out + "/stand_loop.csv");
  std::printf("wrote %s/stand_loop.csv\n", opt.out.c_str());
  return 0;
}
