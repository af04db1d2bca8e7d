#pragma once
/// @file sim/integrator.hpp
/// RAII wrapper of the SUNDIALS 6.x integrators for any system that offers
/// `static constexpr int size` and `rhs(double t, const State& x, State& dxdt)`:
///   CVODE (BDF or Adams multistep; if `rhs` is a template on the state's scalar, the
///   Newton iteration's dense Jacobian comes from automatic differentiation with
///   JacobianScalar, otherwise from CVODE's difference quotients), or
///   ARKODE's ERKStep (explicit embedded Runge-Kutta), which keeps its step size across
///   restarts: the cheap choice for the sampled loop's 1 ms restarts.
/// Needs the cablestiff::sundials target (SUNDIALS cvode, arkode, nvecserial,
/// sunmatrixdense, sunlinsoldense).

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "cablestiff/jacobian.hpp"
#include "cablestiff/scalar.hpp"

static_assert(SUNDIALS_VERSION_MAJOR == 6, "cablestiff/sim/integrator.hpp supports SUNDIALS 6.x");

namespace cablestiff {

/// Integration method.
enum class IntegratorMethod {
  bdf,         ///< CVODE, backward differentiation formulas, orders 1-5 (stiff systems)
  adams,       ///< CVODE, Adams-Moulton, orders 1-12 (non-stiff systems)
  rungeKutta,  ///< ARKODE ERKStep, explicit embedded Runge-Kutta (non-stiff systems)
};

/// Embedded explicit Runge-Kutta pairs of ERKStep (order of the solution, of the embedding).
enum class RungeKuttaTable {
  cashKarp45,       ///< 6 stages, order 5(4)
  dormandPrince45,  ///< 7 stages, order 5(4)
  verner65,         ///< 8 stages, order 6(5)
};

/// Where CVODE's Newton iteration's Jacobian comes from.
enum class JacobianSource {
  automatic,           ///< forward-mode AD of a templated rhs; difference quotients otherwise
                       ///< (and for a DifferenceQuotientJacobian system)
  differenceQuotient,  ///< CVODE's internal difference quotients
};

/// Integrator settings.
struct IntegratorOptions {
  IntegratorMethod method = IntegratorMethod::bdf;
  double rtol = 1e-8;          ///< relative tolerance
  double atol = 1e-12;         ///< absolute tolerance (in the state's units)
  /// Absolute tolerance per state component [each in its component's units], in place of
  /// atol (CVodeSVtolerances / ERKStepSVtolerances); empty: atol for every component.
  Eigen::VectorXd atol_components;
  long max_steps = 100000;     ///< internal steps allowed per output interval
  double max_step = 0.0;       ///< largest step [s]; 0: unlimited
  double initial_step = 0.0;   ///< first step [s]; 0: estimated
  int max_order = 0;           ///< CVODE: 0 is the method's maximum (BDF 5, Adams 12)
  JacobianSource jacobian = JacobianSource::automatic;           ///< CVODE only
  RungeKuttaTable table = RungeKuttaTable::cashKarp45;          ///< ERKStep only
};

/// The closed loops' default integrator: ARKODE's explicit Runge-Kutta (Cash-Karp 5(4))
/// at rtol 1e-7, atol 1e-10 (ClosedLoopOptions::defaultIntegrator, sim/closed_loop.hpp,
/// says why).
inline IntegratorOptions loopIntegrator() {
  IntegratorOptions o;
  o.method = IntegratorMethod::rungeKutta;
  o.rtol = 1e-7;
  o.atol = 1e-10;
  return o;
}

/// The integrator failed: carries its flag, the flag's name and the time reached.
class IntegrationError : public std::runtime_error {
 public:
  IntegrationError(int flag, std::string flag_name, double time, const std::string& detail)
      : std::runtime_error(message(flag_name, time, detail)),
        flag_(flag), flag_name_(std::move(flag_name)), time_(time) {}
  int flag() const { return flag_; }
  const std::string& flagName() const { return flag_name_; }
  double time() const { return time_; }

 private:
  static std::string message(const std::string& name, double t, const std::string& detail) {
    std::ostringstream os;
    os.precision(10);
    os << "cablestiff: " << (name.rfind("ARK_", 0) == 0 ? "ARKODE" : "CVODE") << " failed with " << name
       << " at t = " << t << " s";
    if (!detail.empty()) os << ": " << detail;
    return os.str();
  }
  int flag_;
  std::string flag_name_;
  double time_;
};

/// Counters of the integrator's work since construction.
struct IntegratorStatistics {
  long steps = 0;        ///< internal steps
  long rhs_evals = 0;    ///< right-hand side evaluations (excluding those for Jacobians)
  long jac_evals = 0;    ///< Jacobian evaluations (CVODE)
  long restarts = 0;     ///< reinitialisations at discontinuities
  long error_test_failures = 0;
  long nonlinear_failures = 0;
};

namespace detail {

/// A system with a root function: `static constexpr int root_count` and
/// `roots(t, x, g)` filling g[0 .. root_count).
template <class System, class = void>
struct HasRoots : std::false_type {};
template <class System>
struct HasRoots<System, std::void_t<decltype(System::root_count)>> : std::true_type {};

template <class System, class = void>
struct HasTemplatedRhs : std::false_type {};
template <class System>
struct HasTemplatedRhs<
    System, std::void_t<decltype(std::declval<const System&>().rhs(
                0.0, std::declval<const Eigen::Matrix<JacobianScalar, System::size, 1>&>(),
                std::declval<Eigen::Matrix<JacobianScalar, System::size, 1>&>()))>>
    : std::true_type {};

inline std::string flagName(IntegratorMethod method, long flag) {
  // malloc'd by SUNDIALS
  char* s = method == IntegratorMethod::rungeKutta ? ERKStepGetReturnFlagName(flag) : CVodeGetReturnFlagName(flag);
  std::string name = s ? s : "unknown flag";
  std::free(s);
  return name;
}

inline ARKODE_ERKTableID erkTable(RungeKuttaTable t) {
  switch (t) {
    case RungeKuttaTable::cashKarp45: return ARKODE_CASH_KARP_6_4_5;
    case RungeKuttaTable::dormandPrince45: return ARKODE_DORMAND_PRINCE_7_4_5;
    case RungeKuttaTable::verner65: return ARKODE_VERNER_8_5_6;
  }
  throw std::invalid_argument("cablestiff: unknown Runge-Kutta table");
}

struct ContextDeleter {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct SolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct MemoryDeleter {
  IntegratorMethod method;
  void operator()(void* mem) const {
    if (method == IntegratorMethod::rungeKutta)
      ERKStepFree(&mem);
    else
      CVodeFree(&mem);
  }
};

/// The system's side of an integration: C callbacks that receive `user` as their user
/// data (CVODE's and ERKStep's right-hand side and root functions share one signature).
struct SystemCallbacks {
  CVRhsFn rhs;         ///< f(t, y, ydot, user)
  CVLsJacFn jacobian;  ///< CVODE's dense Jacobian; null: difference quotients
  CVRootFn roots;      ///< g(t, y, gout, user); null: no root function
  int root_count;      ///< components of the root function
  void* user;
};

}  // namespace detail

/// A zero crossing of a system's root function, located by the integrator's root finding
/// (to a few rounding errors of the step's time scale).
struct RootEvent {
  double t;       ///< [s]
  int index;      ///< which component of the root function
  int direction;  ///< +1: rising through zero, -1: falling
};

namespace detail {

/// The SUNDIALS objects of one integration (context, state vector, CVODE or ERKStep
/// memory, CVODE's dense matrix and solver, each owned; the context is declared first and
/// destroyed last) and every call on them, for a system of `size` states whose callbacks
/// are given: one class for all systems, so that only the callbacks are compiled per
/// system (Integrator<System>). Not copyable or movable: SUNDIALS holds a pointer to it.
class SundialsIntegrator {
 public:
  /// @throws std::invalid_argument for non-finite x0 or t0, or bad tolerances.
  SundialsIntegrator(int size, double t0, const double* x0, const IntegratorOptions& options,
                     const SystemCallbacks& callbacks)
      : n_(size),
        options_(options),
        callbacks_(callbacks),
        memory_(nullptr, MemoryDeleter{options.method}),
        x_(x0, x0 + size),
        roots_found_(static_cast<std::size_t>(std::max(callbacks.root_count, 1))) {
    checkSetup(t0, x0);
    SUNContext ctx = nullptr;
    check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
    context_.reset(ctx);
    y_.reset(N_VNew_Serial(n_, context_.get()));
    if (!y_) throw std::runtime_error("cablestiff: N_VNew_Serial failed");
    std::copy(x0, x0 + n_, N_VGetArrayPointer(y_.get()));
    if (rungeKutta()) {
      createErk(t0);
    } else {
      createCvode(t0);
    }
    t_ = t0;
  }

  SundialsIntegrator(const SundialsIntegrator&) = delete;
  SundialsIntegrator& operator=(const SundialsIntegrator&) = delete;

  /// Restarts at (t0, x0), keeping the memory and settings.
  void restart(double t0, const double* x0) {
    checkSetup(t0, x0);
    std::copy(x0, x0 + n_, N_VGetArrayPointer(y_.get()));
    if (rungeKutta())
      check(ERKStepReset(memory_.get(), t0, y_.get()), "ERKStepReset");
    else
      check(CVodeReInit(memory_.get(), t0, y_.get()), "CVodeReInit");
    t_ = t0;
    std::copy(x0, x0 + n_, x_.begin());
    ++restarts_;
  }

  /// Integrates to exactly `tout` (no step goes past it); see Integrator::advanceTo.
  void advanceTo(double tout) {
    if (!(tout >= t_) || !std::isfinite(tout)) {
      std::ostringstream os;
      os << "cablestiff: advanceTo(" << tout << ") must not go back from t = " << t_;
      throw std::invalid_argument(os.str());
    }
    if (atCurrentTime(tout)) return;
    setStopTime(tout);
    advance(tout);
  }

  /// Integrates towards `tout` without passing `tstop`, interpolating at tout.
  void advanceTo(double tout, double tstop) {
    if (!(tstop >= tout)) throw std::invalid_argument("cablestiff: tstop must be >= tout");
    if (atCurrentTime(tout)) return;
    setStopTime(tstop);
    advance(tout);
  }

  /// One internal step towards `tstop`, not past it (CVODE only); see Integrator::step.
  void step(double tstop) {
    requireCvode("step");
    if (!(tstop > t_) || !std::isfinite(tstop)) {
      std::ostringstream os;
      os << "cablestiff: step(" << tstop << ") must go forward from t = " << t_;
      throw std::invalid_argument(os.str());
    }
    setStopTime(tstop);
    advance(tstop, CV_ONE_STEP);
  }

  /// The order of CVODE's last step: its interpolant's degree.
  int lastOrder() const {
    requireCvode("lastOrder");
    int q = 0;
    check(CVodeGetLastOrder(memory_.get(), &q), "CVodeGetLastOrder");
    return q;
  }

  /// The k-th time derivative of CVODE's interpolant at t in the last step (CVodeGetDky)
  /// into out (size() entries).
  void derivative(double t, int k, double* out) {
    requireCvode("derivative");
    if (!dky_) dky_.reset(N_VNew_Serial(n_, context_.get()));
    if (!dky_) throw std::runtime_error("cablestiff: N_VNew_Serial failed");
    check(CVodeGetDky(memory_.get(), t, k, dky_.get()), "CVodeGetDky");
    const double* d = N_VGetArrayPointer(dky_.get());
    std::copy(d, d + n_, out);
  }

  double time() const { return t_; }
  /// The state at time() (size() entries).
  const double* state() const { return x_.data(); }
  int size() const { return n_; }
  const std::vector<RootEvent>& events() const { return events_; }

  IntegratorStatistics statistics() const {
    IntegratorStatistics s;
    void* mem = memory_.get();
    if (rungeKutta()) {
      ERKStepGetNumSteps(mem, &s.steps);
      ERKStepGetNumRhsEvals(mem, &s.rhs_evals);
      ERKStepGetNumErrTestFails(mem, &s.error_test_failures);
    } else {
      CVodeGetNumSteps(mem, &s.steps);
      CVodeGetNumRhsEvals(mem, &s.rhs_evals);
      CVodeGetNumJacEvals(mem, &s.jac_evals);
      CVodeGetNumErrTestFails(mem, &s.error_test_failures);
      CVodeGetNumNonlinSolvConvFails(mem, &s.nonlinear_failures);
    }
    s.restarts = restarts_;
    return s;
  }

  // The step that ends at a stop time (an input discontinuity) sees the inputs' left
  // limit there: ERKStep evaluates f at the step's end for its interpolant, which must not
  // take the value from beyond the discontinuity.
  double evaluationTime(double t) const {
    return t == stop_time_ ? std::nextafter(t, -std::numeric_limits<double>::infinity()) : t;
  }

  // For the callbacks: an exception the system threw, rethrown from the call that ran it
  // (SUNDIALS' C frames cannot carry it), and why a right-hand side was rejected.
  void setPending(std::exception_ptr e) { pending_ = std::move(e); }
  void noteNonFiniteRhs(double t) {
    std::ostringstream os;
    os << "the right-hand side is not finite at t = " << t;
    rhs_problem_ = os.str();
  }

 private:
  // Times within a few rounding errors of the current time (a breakpoint and an output
  // instant computed along different paths) count as the current time: CVODE cannot take
  // a step that short.
  bool atCurrentTime(double tout) const {
    return tout - t_ <= 64 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t_));
  }

  bool rungeKutta() const { return options_.method == IntegratorMethod::rungeKutta; }

  void createCvode(double t0) {
    const IntegratorOptions& o = options_;
    memory_.reset(CVodeCreate(o.method == IntegratorMethod::bdf ? CV_BDF : CV_ADAMS, context_.get()));
    if (!memory_) throw std::runtime_error("cablestiff: CVodeCreate failed");
    void* mem = memory_.get();
    check(CVodeSetErrHandlerFn(mem, &SundialsIntegrator::onError, this), "CVodeSetErrHandlerFn");
    check(CVodeInit(mem, callbacks_.rhs, t0, y_.get()), "CVodeInit");
    check(CVodeSetUserData(mem, callbacks_.user), "CVodeSetUserData");
    setTolerances();
    check(CVodeSetMaxNumSteps(mem, o.max_steps), "CVodeSetMaxNumSteps");
    if (o.max_step > 0) check(CVodeSetMaxStep(mem, o.max_step), "CVodeSetMaxStep");
    if (o.initial_step > 0) check(CVodeSetInitStep(mem, o.initial_step), "CVodeSetInitStep");
    if (o.max_order > 0) check(CVodeSetMaxOrd(mem, o.max_order), "CVodeSetMaxOrd");
    matrix_.reset(SUNDenseMatrix(n_, n_, context_.get()));
    solver_.reset(SUNLinSol_Dense(y_.get(), matrix_.get(), context_.get()));
    if (!matrix_ || !solver_) throw std::runtime_error("cablestiff: dense linear solver failed");
    check(CVodeSetLinearSolver(mem, solver_.get(), matrix_.get()), "CVodeSetLinearSolver");
    if (callbacks_.jacobian && o.jacobian == JacobianSource::automatic)
      check(CVodeSetJacFn(mem, callbacks_.jacobian), "CVodeSetJacFn");
    if (callbacks_.roots) {
      check(CVodeRootInit(mem, callbacks_.root_count, callbacks_.roots), "CVodeRootInit");
      check(CVodeSetNoInactiveRootWarn(mem), "CVodeSetNoInactiveRootWarn");
    }
  }

  void createErk(double t0) {
    const IntegratorOptions& o = options_;
    memory_.reset(ERKStepCreate(callbacks_.rhs, t0, y_.get(), context_.get()));
    if (!memory_) throw std::runtime_error("cablestiff: ERKStepCreate failed");
    void* mem = memory_.get();
    check(ERKStepSetErrHandlerFn(mem, &SundialsIntegrator::onError, this),
          "ERKStepSetErrHandlerFn");
    check(ERKStepSetUserData(mem, callbacks_.user), "ERKStepSetUserData");
    setTolerances();
    check(ERKStepSetTableNum(mem, erkTable(o.table)), "ERKStepSetTableNum");
    check(ERKStepSetMaxNumSteps(mem, o.max_steps), "ERKStepSetMaxNumSteps");
    // PID step controller (ARKODE's method 0, default parameters): where the closed loops'
    // fastest poles bound the explicit step, it rejects half as many steps as the PI
    // default (docs/performance.md, "Accuracy against speed").
    check(ERKStepSetAdaptivityMethod(mem, 0, SUNTRUE, SUNFALSE, nullptr), "ERKStepSetAdaptivityMethod");
    if (o.max_step > 0) check(ERKStepSetMaxStep(mem, o.max_step), "ERKStepSetMaxStep");
    if (o.initial_step > 0) check(ERKStepSetInitStep(mem, o.initial_step), "ERKStepSetInitStep");
    if (callbacks_.roots) {
      check(ERKStepRootInit(mem, callbacks_.root_count, callbacks_.roots), "ERKStepRootInit");
      check(ERKStepSetNoInactiveRootWarn(mem), "ERKStepSetNoInactiveRootWarn");
    }
  }

  // The scalar or the per-component tolerances (SUNDIALS keeps a copy of the vector).
  void setTolerances() {
    const IntegratorOptions& o = options_;
    void* mem = memory_.get();
    if (o.atol_components.size() == 0) {
      if (rungeKutta())
        check(ERKStepSStolerances(mem, o.rtol, o.atol), "ERKStepSStolerances");
      else
        check(CVodeSStolerances(mem, o.rtol, o.atol), "CVodeSStolerances");
      return;
    }
    const std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter> atol(N_VNew_Serial(n_, context_.get()));
    if (!atol) throw std::runtime_error("cablestiff: N_VNew_Serial failed");
    std::copy(o.atol_components.data(), o.atol_components.data() + n_, N_VGetArrayPointer(atol.get()));
    if (rungeKutta())
      check(ERKStepSVtolerances(mem, o.rtol, atol.get()), "ERKStepSVtolerances");
    else
      check(CVodeSVtolerances(mem, o.rtol, atol.get()), "CVodeSVtolerances");
  }

  void setStopTime(double tstop) {
    stop_time_ = tstop;
    if (rungeKutta())
      check(ERKStepSetStopTime(memory_.get(), tstop), "ERKStepSetStopTime");
    else
      check(CVodeSetStopTime(memory_.get(), tstop), "CVodeSetStopTime");
  }

  void requireCvode(const char* call) const {
    if (rungeKutta())
      throw std::invalid_argument(std::string("cablestiff: ") + call +
                                  " needs CVODE (IntegratorMethod bdf or adams), not ERKStep");
  }

  // task: CV_NORMAL (to tout), or CV_ONE_STEP (one step towards it; CVODE only).
  void advance(double tout, int task = CV_NORMAL) {
    sunrealtype t_reached = t_;
    pending_ = nullptr;
    int flag;
    while (true) {
      flag = rungeKutta() ? ERKStepEvolve(memory_.get(), tout, y_.get(), &t_reached, ARK_NORMAL)
                          : CVode(memory_.get(), tout, y_.get(), &t_reached, task);
      if (flag < 0) fail(flag, t_reached);
      if (flag != CV_ROOT_RETURN) break;  // CV_ROOT_RETURN == ARK_ROOT_RETURN: note it, go on
      noteRoots(t_reached);
    }
    t_ = t_reached;
    const double* y = N_VGetArrayPointer(y_.get());
    std::copy(y, y + n_, x_.begin());
    for (double v : x_)
      if (!std::isfinite(v)) fail(flag, t_reached, "the state became non-finite");
  }

  void noteRoots(double t) {
    if (rungeKutta())
      check(ERKStepGetRootInfo(memory_.get(), roots_found_.data()), "ERKStepGetRootInfo");
    else
      check(CVodeGetRootInfo(memory_.get(), roots_found_.data()), "CVodeGetRootInfo");
    for (int i = 0; i < callbacks_.root_count; ++i)
      if (roots_found_[i] != 0) events_.push_back(RootEvent{t, i, roots_found_[i]});
  }

  [[noreturn]] void fail(int flag, double t, const std::string& why = {}) {
    if (pending_) std::rethrow_exception(std::exchange(pending_, nullptr));
    sunrealtype tcur = t;
    if (rungeKutta())
      ERKStepGetCurrentTime(memory_.get(), &tcur);
    else
      CVodeGetCurrentTime(memory_.get(), &tcur);
    std::string detail = why.empty() ? last_message_ : why;
    if (!rhs_problem_.empty()) detail += (detail.empty() ? "" : "; ") + rhs_problem_;
    throw IntegrationError(flag, flagName(options_.method, flag), tcur, detail);
  }

  void checkSetup(double t0, const double* x0) const {
    if (!std::isfinite(t0)) throw std::invalid_argument("cablestiff: initial time is not finite");
    for (int i = 0; i < n_; ++i)
      if (!std::isfinite(x0[i])) {
        std::ostringstream os;
        os << "cablestiff: initial state component " << i << " is not finite: " << x0[i];
        throw std::invalid_argument(os.str());
      }
    if (!(options_.rtol > 0) || !(options_.atol > 0) || !std::isfinite(options_.rtol) ||
        !std::isfinite(options_.atol)) {
      std::ostringstream os;
      os << "cablestiff: tolerances must be > 0 and finite, got rtol = " << options_.rtol
         << ", atol = " << options_.atol;
      throw std::invalid_argument(os.str());
    }
    const Eigen::VectorXd& a = options_.atol_components;
    if (a.size() != 0 && a.size() != n_) {
      std::ostringstream os;
      os << "cablestiff: atol_components has " << a.size() << " entries for a system of " << n_ << " states";
      throw std::invalid_argument(os.str());
    }
    for (Eigen::Index i = 0; i < a.size(); ++i)
      if (!(a[i] > 0) || !std::isfinite(a[i])) {
        std::ostringstream os;
        os << "cablestiff: atol_components[" << i << "] must be > 0 and finite, got " << a[i];
        throw std::invalid_argument(os.str());
      }
  }

  void check(int flag, const char* call) const {
    if (flag < 0) {
      std::ostringstream os;
      os << "cablestiff: " << call << " failed with " << flagName(options_.method, flag);
      throw std::runtime_error(os.str());
    }
  }

  static void onError(int code, const char* /*module*/, const char* function, char* msg,
                      void* user) {
    if (code >= 0) return;  // warnings are not failures
    auto* self = static_cast<SundialsIntegrator*>(user);
    self->last_message_ = std::string(function) + ": " + msg;
  }

  int n_;
  IntegratorOptions options_;
  SystemCallbacks callbacks_;
  std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter> context_;
  std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter> y_;
  std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter> dky_;  ///< derivative()'s output
  std::unique_ptr<void, MemoryDeleter> memory_;
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter> matrix_;
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverDeleter> solver_;
  double t_ = 0.0;
  double stop_time_ = std::numeric_limits<double>::infinity();
  std::vector<double> x_;
  std::vector<int> roots_found_;
  long restarts_ = 0;
  std::exception_ptr pending_;
  std::string last_message_;
  std::string rhs_problem_;
  std::vector<RootEvent> events_;
};

}  // namespace detail

/// One integrator (CVODE or ARKODE's ERKStep, by IntegratorOptions::method) for one
/// system, owning every SUNDIALS object it creates. Not copyable or movable: SUNDIALS
/// holds a pointer to it. Exceptions thrown by the system are carried across SUNDIALS' C
/// frames and rethrown from the call that ran them. A system with a root function
/// (`root_count`, `roots(t, x, g)`) has its zero crossings located and collected in
/// events(); the integration goes on through them.
template <class System>
class Integrator {
 public:
  static constexpr int N = System::size;
  using State = Eigen::Matrix<double, N, 1>;

  /// @throws std::invalid_argument for non-finite x0 or t0, or bad tolerances.
  Integrator(System system, double t0, const State& x0, const IntegratorOptions& options = {})
      : system_(std::move(system)), core_(N, t0, x0.data(), options, callbacks(this)), x_(x0) {}

  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;
  Integrator(Integrator&&) = delete;
  Integrator& operator=(Integrator&&) = delete;
  ~Integrator() = default;

  /// Restarts at (t0, x0), keeping the memory and settings: use it at every known
  /// discontinuity of the inputs so that no step straddles one. CVODE starts again at
  /// order 1 with a new step estimate; ERKStep keeps its last step size.
  void restart(double t0, const State& x0) {
    core_.restart(t0, x0.data());
    x_ = x0;
  }

  /// Integrates to exactly `tout` (a stop time there: no step goes past it) and returns
  /// the state. @throws IntegrationError on an integrator failure or a non-finite state.
  const State& advanceTo(double tout) {
    core_.advanceTo(tout);
    return x_ = Eigen::Map<const State>(core_.state());
  }

  /// Integrates towards `tout` without passing `tstop` (the next input discontinuity);
  /// the integrator may step beyond tout (not beyond tstop) and interpolates the output at tout.
  const State& advanceTo(double tout, double tstop) {
    core_.advanceTo(tout, tstop);
    return x_ = Eigen::Map<const State>(core_.state());
  }

  /// Takes one internal step towards `tstop` (not past it) and returns the state at the
  /// step's end, time(); the step's interpolant is then derivative()'s, over
  /// [time() - the step, time()] (CVODE only: IntegratorMethod bdf or adams).
  /// @throws IntegrationError as advanceTo; std::invalid_argument under ERKStep.
  const State& step(double tstop) {
    core_.step(tstop);
    return x_ = Eigen::Map<const State>(core_.state());
  }
  /// The order q of the last step: its interpolant is a polynomial of degree q, whose
  /// derivatives 0 .. q derivative() gives.
  int lastOrder() const { return core_.lastOrder(); }
  /// The k-th time derivative (0 <= k <= lastOrder()) of the last step's interpolant at t
  /// in that step [state units / s^k].
  State derivative(double t, int k) {
    State d;
    core_.derivative(t, k, d.data());
    return d;
  }

  double time() const { return core_.time(); }
  const State& state() const { return x_; }
  const System& system() const { return system_; }
  /// Mutable access, e.g. to change a held input; restart() after a discontinuous change.
  System& system() { return system_; }

  /// The root function's zero crossings so far, in time order.
  const std::vector<RootEvent>& events() const { return core_.events(); }

  IntegratorStatistics statistics() const { return core_.statistics(); }

 private:
  static detail::SystemCallbacks callbacks(Integrator* self) {
    detail::SystemCallbacks c{&Integrator::rhsCallback, nullptr, nullptr, 0, self};
    if constexpr (detail::HasTemplatedRhs<System>::value)
      c.jacobian = &Integrator::jacobianCallback;
    if constexpr (detail::HasRoots<System>::value) {
      c.roots = &Integrator::rootCallback;
      c.root_count = System::root_count;
    }
    return c;
  }

  static int rhsCallback(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<Integrator*>(user);
    try {
      const Eigen::Map<const State> x(N_VGetArrayPointer(y));
      Eigen::Map<State> dx(N_VGetArrayPointer(ydot));
      State x_in = x, dx_out;
      self->system_.rhs(self->core_.evaluationTime(t), x_in, dx_out);
      dx = dx_out;
      if (!allFinite(x_in) || !allFinite(dx_out)) {
        self->core_.noteNonFiniteRhs(t);
        return 1;  // recoverable: CVODE retries with a smaller step
      }
      return 0;
    } catch (...) {
      self->core_.setPending(std::current_exception());
      return -1;
    }
  }

  static int rootCallback(sunrealtype t, N_Vector y, sunrealtype* g, void* user) {
    auto* self = static_cast<Integrator*>(user);
    try {
      const State x = Eigen::Map<const State>(N_VGetArrayPointer(y));
      self->system_.roots(self->core_.evaluationTime(t), x, g);
      return 0;
    } catch (...) {
      self->core_.setPending(std::current_exception());
      return -1;
    }
  }

  static int jacobianCallback(sunrealtype t, N_Vector y, N_Vector /*fy*/, SUNMatrix J, void* user,
                              N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Integrator*>(user);
    try {
      const double te = self->core_.evaluationTime(t);
      const State x = Eigen::Map<const State>(N_VGetArrayPointer(y));
      // SUNDenseMatrix storage is contiguous column-major.
      Eigen::Map<Eigen::Matrix<double, N, N>> Jm(SM_DATA_D(J));
      Jm = jacobian<N>(
          [&](const Eigen::Matrix<JacobianScalar, N, 1>& xa) {
            Eigen::Matrix<JacobianScalar, N, 1> da;
            self->system_.rhs(te, xa, da);
            return da;
          },
          x);
      return allFinite(Jm) ? 0 : 1;
    } catch (...) {
      self->core_.setPending(std::current_exception());
      return -1;
    }
  }

  System system_;
  detail::SundialsIntegrator core_;
  State x_;
};

/// `System` with its double right-hand side only, so that CVODE's Newton iteration takes
/// difference quotients even where `rhs` is a template on the scalar. The simulator
/// integrates its closed loops so: their Jacobians by automatic differentiation would be
/// compiled into every program that simulates, though only BDF and Adams runs (not the
/// default) use them (docs/performance.md, "Build cost").
template <class System>
struct DifferenceQuotientJacobian : System {
  using State = Eigen::Matrix<double, System::size, 1>;
  void rhs(double t, const State& x, State& dxdt) const { System::rhs(t, x, dxdt); }
};

/// The number of uniform sample instants 0, period, 2 period, ... up to `duration` [s].
/// @throws std::invalid_argument for a non-positive or non-finite period.
inline long sampleCount(double duration, double period) {
  if (!std::isfinite(period) || !(period > 0)) {
    std::ostringstream os;
    os << "cablestiff: record period must be > 0 s and finite, got " << period;
    throw std::invalid_argument(os.str());
  }
  return static_cast<long>(std::floor(duration / period + 1e-9)) + 1;
}

/// Uniform sample instants 0, period, 2 period, ... up to `duration` [s].
/// @throws std::invalid_argument for a non-positive or non-finite period.
inline std::vector<double> sampleTimes(double duration, double period) {
  const long n = sampleCount(duration, period);
  std::vector<double> t;
  t.reserve(n);
  for (long j = 0; j < n; ++j) t.push_back(j * period);
  return t;
}

/// Told the simulated time [s] after each recorded output (progress of long runs).
using Progress = std::function<void(double t)>;

/// States of a system at requested output times.
template <int N>
struct StateSeries {
  std::vector<double> t;
  std::vector<Eigen::Matrix<double, N, 1>> x;
  std::vector<RootEvent> events;  ///< the system's root crossings, if it has a root function
};

/// Integrates `system` from (t0, x0) and hands the state at each of `times` (increasing,
/// >= t0) to `observer(t, x)` as it gets there, keeping none (Boost.Odeint's observers).
/// The integrator stops and restarts exactly at every `breakpoint` (known input
/// discontinuities); between them it steps freely and interpolates the outputs.
/// @return the system's root crossings, if it has a root function
/// @throws std::invalid_argument for non-increasing times; IntegrationError on failure;
///         what the observer throws.
template <class System, class Observer>
std::vector<RootEvent> integrateObserved(System system, double t0, const Eigen::Matrix<double, System::size, 1>& x0,
                                         const std::vector<double>& times, std::vector<double> breakpoints,
                                         const IntegratorOptions& options, Observer&& observer) {
  static_assert(std::is_invocable_v<Observer&, double, const Eigen::Matrix<double, System::size, 1>&>,
                "cablestiff: an integration observer is called as observer(t, x) with the state x");
  for (std::size_t i = 0; i < times.size(); ++i)
    if (!std::isfinite(times[i]) || times[i] < t0 || (i > 0 && !(times[i] > times[i - 1]))) {
      std::ostringstream os;
      os << "cablestiff: output times must be finite, >= t0 and increasing; times[" << i
         << "] = " << times[i];
      throw std::invalid_argument(os.str());
    }
  std::sort(breakpoints.begin(), breakpoints.end());
  Integrator<System> cv(std::move(system), t0, x0, options);
  auto next_break = std::upper_bound(breakpoints.begin(), breakpoints.end(), t0);
  for (double tout : times) {
    // Cross every breakpoint before tout exactly, restarting there.
    while (next_break != breakpoints.end() && *next_break <= tout) {
      const double tb = *next_break++;
      cv.restart(tb, cv.advanceTo(tb));
    }
    const double tstop = next_break != breakpoints.end() ? *next_break : times.back();
    observer(tout, cv.advanceTo(tout, tstop));
  }
  return cv.events();
}

/// Integrates `system` as integrateObserved() does and keeps the states at `times`.
/// `progress`, if set, is called after each output.
/// @throws std::invalid_argument for non-increasing times; IntegrationError on failure.
template <class System>
StateSeries<System::size> integrate(System system, double t0,
                                    const Eigen::Matrix<double, System::size, 1>& x0,
                                    const std::vector<double>& times,
                                    std::vector<double> breakpoints = {},
                                    const IntegratorOptions& options = {}, const Progress& progress = {}) {
  StateSeries<System::size> out;
  out.t.reserve(times.size());
  out.x.reserve(times.size());
  out.events = integrateObserved(std::move(system), t0, x0, times, std::move(breakpoints), options,
                                 [&](double t, const Eigen::Matrix<double, System::size, 1>& x) {
                                   out.t.push_back(t);
                                   out.x.push_back(x);
                                   if (progress) progress(t);
                                 });
  return out;
}

}  // namespace cablestiff
