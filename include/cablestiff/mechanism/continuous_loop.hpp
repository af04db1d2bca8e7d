#pragma once
/// @file mechanism/continuous_loop.hpp
/// A mechanism under the generic cascade in continuous time, as a system for the
/// integrators (docs/mechanisms.md, "The cascade"): the plant's state, the cascade's
/// filter state, then the continuous observer's estimate if the loop has one. The cart
/// follows the reference. Without an observer the controller sees the drives' angles and
/// rates and, for each direction, what its model holds: with one mode, the tip's
/// deflection w_j and its rate (the sum of the plant's modal coordinates; on a plant with
/// more modes, what a spillover study runs); with the plant's M modes, each modal
/// coordinate and its rate. With an observer (mechanism/continuous_observer.hpp) the
/// laws see its estimate, and it sees what a stand measures of the plant. In position
/// mode the drives are ideal servos at the filter states (phi_i = phi_id,
/// phi_i' = phi_id', the laws' own rates: MechanismCascade::seatServos), so the plant's
/// state is the structure's alone (integratedStates: the modes' positions, then their
/// rates). A loop holds its workspace: one object serves one thread (copies are
/// independent).

#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "cablestiff/mechanism/cascade.hpp"
#include "cablestiff/mechanism/dynamics.hpp"
#include "cablestiff/mechanism/statics.hpp"

namespace cablestiff {

/// The library's continuous observer (mechanism/continuous_observer.hpp, which a loop
/// with it includes; a loop without an observer does not need it).
template <class Scalar>
class BasicContinuousMechanismObserver;
using ContinuousMechanismObserver = BasicContinuousMechanismObserver<double>;

namespace detail {
template <class O, class = void>
struct hasContinuousMechanismObserverMembers : std::false_type {};
template <class O>
struct hasContinuousMechanismObserverMembers<
    O, std::void_t<decltype(static_cast<const Mechanism<double>&>(std::declval<const O&>().model())),
                   decltype(int(std::declval<const O&>().size())),
                   decltype(int(std::declval<const O&>().measurementSize())),
                   decltype(DriveMode(std::declval<const O&>().driveMode())),
                   decltype(Eigen::VectorXd(std::declval<const O&>().restEstimate())),
                   decltype(std::declval<const O&>().modelState(std::declval<const Eigen::VectorXd&>(),
                                                                std::declval<Eigen::VectorXd&>())),
                   decltype(std::declval<const O&>().rate(
                       std::declval<const Eigen::VectorXd&>(), std::declval<const Eigen::VectorXd&>(),
                       std::declval<const Eigen::VectorXd&>(), std::declval<const MechanismInput<double>&>(),
                       std::declval<Eigen::Ref<Eigen::VectorXd>>()))>> : std::true_type {};
}  // namespace detail

/// Whether O can serve as a mechanism loop's continuous observer: model() (the
/// Mechanism whose state it estimates), size(), measurementSize(), driveMode(),
/// restEstimate(), modelState(z, x) and rate(z, y, x, u, dz), as
/// ContinuousMechanismObserver's.
template <class O>
inline constexpr bool isContinuousMechanismObserver = detail::hasContinuousMechanismObserverMembers<O>::value;

namespace detail {
template <class T, class = void>
struct isComplete : std::false_type {};
template <class T>
struct isComplete<T, std::void_t<decltype(sizeof(T))>> : std::true_type {};

/// Whether a loop with an estimate of EstimateSize entries sees its observer's definition
/// (none: no observer to see). Only loops with an observer ask, so that a loop without one
/// compiled before the observer's header leaves the answer for the library's unset.
template <int EstimateSize, class Observer>
constexpr bool observerDefined() {
  if constexpr (EstimateSize == 0) {
    return true;
  } else {
    return isComplete<Observer>::value;
  }
}
/// Whether Observer may serve a loop with an estimate of EstimateSize entries (none, or an
/// observer not defined here: observerDefined's message speaks).
template <int EstimateSize, class Observer>
constexpr bool observerFitsLoop() {
  if constexpr (EstimateSize == 0) {
    return true;
  } else if constexpr (!isComplete<Observer>::value) {
    return true;
  } else {
    return isContinuousMechanismObserver<Observer>;
  }
}
}  // namespace detail

/// @tparam PlantSize  the plant's state length 2 (N + d M); position mode 2 d M
/// @tparam FilterSize the cascade's filter length N + d
/// @tparam ReferenceFn a tip reference (isTipReference, mechanism/cascade.hpp), evaluated
///         from the right inside each interval between its breakpoints
/// @tparam Mode how the drives are commanded
/// @tparam EstimateSize the observer's estimate length (0: no observer, the laws see the
///         plant's state)
/// @tparam Observer its type (isContinuousMechanismObserver)
/// @tparam Scalar double; a jet for the loop's rate() and its derivatives (the
///         linearisation: mechanism/loop_linearization.hpp), with the observer on jets
template <int PlantSize, int FilterSize, class ReferenceFn, DriveMode Mode = DriveMode::torque, int EstimateSize = 0,
          class Observer = ContinuousMechanismObserver, class Scalar = double>
class MechanismLoop {
  struct NoObserver {};
  using ObserverSlot = std::conditional_t<(EstimateSize > 0), Observer, NoObserver>;

 public:
  static constexpr DriveMode mode = Mode;
  static constexpr int size = PlantSize + FilterSize + EstimateSize;
  static constexpr int estimate_index = PlantSize + FilterSize;  ///< where the estimate starts in the state
  using State = Eigen::Matrix<Scalar, size, 1>;
  using Plant = Mechanism<Scalar>;
  using Cascade = BasicMechanismCascade<Scalar>;
  using Reference = BasicTipReference<Scalar>;
  static_assert(PlantSize > 0 && FilterSize > 0 && EstimateSize >= 0,
                "cablestiff: a mechanism loop's plant and filter sizes are positive, its estimate's >= 0");
  static_assert(isTipReference<ReferenceFn>,
                "cablestiff: a tip reference is given as reference(t, TipReference& r) or, where it jumps, "
                "reference(t, Side side, TipReference& r)");
  static_assert(detail::observerDefined<EstimateSize, Observer>(),
                "cablestiff: a mechanism loop with an observer needs the observer's definition: for the library's, "
                "include cablestiff/mechanism/continuous_observer.hpp");
  static_assert(!std::is_same_v<Scalar, double> || detail::observerFitsLoop<EstimateSize, Observer>(),
                "cablestiff: a mechanism loop's observer needs model(), size(), measurementSize(), driveMode(), "
                "restEstimate(), modelState(z, x) and rate(z, y, x, u, dz), as ContinuousMechanismObserver's "
                "(mechanism/continuous_observer.hpp)");

  /// The loop without an observer (EstimateSize 0).
  /// @throws std::invalid_argument if the sizes do not match the plant and the cascade,
  ///         or the cascade's model has other cables or directions than the plant.
  template <int E = EstimateSize, class = std::enable_if_t<E == 0>>
  MechanismLoop(Plant plant, Cascade cascade, ReferenceFn reference)
      : MechanismLoop(std::move(plant), std::move(cascade), ObserverSlot{}, std::move(reference), 0) {}
  /// The loop with a continuous observer of the cascade's model (continuousObserverFor).
  /// @throws std::invalid_argument as above, and for an observer of another drive mode or
  ///         of another model layout (cables, directions, modes) than the cascade's model,
  ///         an estimate not EstimateSize long (the model's integrated states, with or
  ///         without a tip force per direction), or a measurement other than the plant's
  ///         (measuredOutputs).
  template <int E = EstimateSize, class = std::enable_if_t<(E > 0)>>
  MechanismLoop(Plant plant, Cascade cascade, Observer observer, ReferenceFn reference)
      : MechanismLoop(std::move(plant), std::move(cascade), std::move(observer), std::move(reference), 0) {}

  /// The plant at the pre-loaded rest of the tensions the cascade's distribution gives a
  /// zero wrench, the filters at theirs, the estimate at the observer's rest.
  State restState() {
    DynamicVector<Scalar> T;
    const DynamicVector<Scalar> c = cascade_.restFilter(&T);
    const DynamicVector<Scalar> rest = mechanismRest(plant_, T).state;
    State x;
    for (int k = 0; k < PlantSize; ++k) x[k] = rest[plant_states_[k]];
    x.template segment<FilterSize>(PlantSize) = c;
    if constexpr (EstimateSize > 0)
      for (int k = 0; k < EstimateSize; ++k) x[PlantSize + FilterSize + k] = Scalar(observer_.restEstimate()[k]);
    return x;
  }

  /// @throws InfeasibleTensionsAt where no tensions within the bounds give the wrench;
  ///         std::domain_error where a cable has no geometry (mechanismRhs).
  void rhs(double t, const State& x, State& dxdt) const {
    static_assert(std::is_same_v<Scalar, double>,
                  "cablestiff: a mechanism loop on jets is differentiated (rate(x, r, dx)), not integrated");
    tipReferenceAt(reference_, t, Side::right, r_);
    if (!rate(x, r_, dxdt)) throw InfeasibleTensionsAt(t, infeasibleTensions(out_.wrench, cascade_.settings().bounds));
  }

  /// The loop's rate at x with the reference at r (rhs's at r = reference(t)).
  /// @return false where no tensions within the bounds give the wrench (out_ holds it)
  /// @throws std::domain_error where a cable has no geometry (mechanismRhs).
  bool rate(const State& x, const Reference& r, State& dxdt) const {
    const auto c = x.template segment<FilterSize>(PlantSize);
    for (int k = 0; k < PlantSize; ++k) full_[plant_states_[k]] = x[k];
    if constexpr (EstimateSize > 0)
      observer_.modelState(x.template tail<EstimateSize>(), seen_);
    else
      seen(full_);
    cascade_.prepare(seen_, r);
    const bool feasible = Mode == DriveMode::torque || cascade_.seatServos(c, out_);
    if (feasible) cascade_.laws(c, out_, Mode);
    if (!feasible || !out_.feasible) return false;
    const DynamicVector<Scalar>& at = cascade_.preparedState();  // what the laws saw (the model's layout)
    if constexpr (Mode == DriveMode::position) {  // the plant's servos where the laws saw them
      const int N = layout_.cables;
      placeServos(layout_, at.segment(model_layout_.drive(0), N), at.segment(model_layout_.rate(model_layout_.drive(0)), N),
                  full_);
    }
    input_.currents = out_.currents;
    input_.tip_force = tip_force_;
    input_.cart = r.x;
    input_.cart_rate = r.dx;
    input_.cart_acceleration = r.ddx;
    mechanismRhs(plant_, data_, full_, input_, dfull_);
    for (int k = 0; k < PlantSize; ++k) dxdt[k] = dfull_[plant_states_[k]];
    dxdt.template segment<FilterSize>(PlantSize) = out_.rates;
    if constexpr (EstimateSize > 0) {
      measuredOutputs(layout_, full_, y_, Mode);
      observer_.rate(x.template tail<EstimateSize>(), y_, at, input_, dxdt.template tail<EstimateSize>());
    }
    return true;
  }

  /// The external force on the tip along each direction [N] (zero unless set): a
  /// disturbance the controller does not know of.
  DynamicVector<Scalar>& tipForce() { return tip_force_; }

  /// The last evaluation's cascade output and plant workspace (cable forces).
  const BasicMechanismCascadeOutput<Scalar>& output() const { return out_; }
  const MechanismData<Scalar>& plantData() const { return data_; }
  const Plant& plant() const { return plant_; }
  const Cascade& cascade() const { return cascade_; }
  /// The tip reference at time t.
  const TipReference& reference(double t) const {
    tipReferenceAt(reference_, t, Side::right, r_);
    return r_;
  }
  /// The observer (EstimateSize > 0).
  template <int E = EstimateSize, class = std::enable_if_t<(E > 0)>>
  const Observer& observer() const {
    return observer_;
  }

 private:
  MechanismLoop(Plant plant, Cascade cascade, ObserverSlot observer, ReferenceFn reference, int)
      : plant_(std::move(plant)),
        cascade_(std::move(cascade)),
        observer_(std::move(observer)),
        reference_(std::move(reference)),
        data_(plant_),
        layout_(plant_),
        model_layout_(cascade_.model()),
        input_(plant_),
        r_(plant_.directionCount()),
        out_(plant_.cableCount(), plant_.directionCount()),
        seen_(DynamicVector<Scalar>::Zero(model_layout_.states())),
        tip_force_(DynamicVector<Scalar>::Zero(layout_.directions)),
        plant_states_(integratedStates(layout_, Mode)),
        full_(DynamicVector<Scalar>::Zero(layout_.states())),
        dfull_(full_),
        y_(DynamicVector<Scalar>::Zero((Mode == DriveMode::torque ? layout_.cables : 0) + layout_.directions)) {
    input_.drive_mode = Mode;
    if (plant_states_.size() != PlantSize || cascade_.filterSize() != FilterSize ||
        model_layout_.cables != layout_.cables || model_layout_.directions != layout_.directions ||
        (model_layout_.modes != 1 && model_layout_.modes != layout_.modes)) {
      std::ostringstream os;
      os << "cablestiff: MechanismLoop<" << PlantSize << ", " << FilterSize << ">: the plant '" << plant_.name
         << "' has " << plant_states_.size() << (Mode == DriveMode::torque ? "" : " position-mode")
         << " states, the cascade " << cascade_.filterSize()
         << " filter states, for " << model_layout_.cables << " cables, " << model_layout_.directions
         << " directions and " << model_layout_.modes << " modes against the plant's " << layout_.cables << ", "
         << layout_.directions << " and " << layout_.modes << " (the cascade's model has one mode or the plant's)";
      throw std::invalid_argument(os.str());
    }
    if constexpr (EstimateSize > 0) {
      const Eigen::Index ne = integratedStates(model_layout_, Mode).size(), d = layout_.directions;
      const MechanismLayout o(observer_.model());
      if (o.cables != model_layout_.cables || o.directions != model_layout_.directions ||
          o.modes != model_layout_.modes || observer_.driveMode() != Mode || observer_.size() != EstimateSize ||
          (EstimateSize != ne && EstimateSize != ne + d) || observer_.measurementSize() != y_.size() ||
          observer_.restEstimate().size() != EstimateSize) {
        std::ostringstream os;
        os << "cablestiff: MechanismLoop<" << PlantSize << ", " << FilterSize << ", " << driveModeName(Mode) << ", "
           << EstimateSize << ">: its observer of '" << observer_.model().name << "' (" << o.cables << " cables, "
           << o.directions << " directions, " << o.modes << " modes; " << driveModeName(observer_.driveMode())
           << " mode) estimates " << observer_.size() << " states (rest estimate " << observer_.restEstimate().size()
           << ") from " << observer_.measurementSize() << " measured; the cascade's model '" << cascade_.model().name << "' (" << model_layout_.cables << ", "
           << model_layout_.directions << ", " << model_layout_.modes << ") has " << ne << " (" << ne + d
           << " with a tip force per direction), the plant '" << plant_.name << "' gives " << y_.size();
        throw std::invalid_argument(os.str());
      }
    }
  }

  /// What the controller sees of the plant's state x (MechanismLayout) without an
  /// observer: the drives, and per direction either every modal coordinate and its rate
  /// (a model with the plant's modes) or, for a one-mode model, the TCP deflection
  /// sum_n q_n and its rate.
  void seen(const DynamicVector<Scalar>& x) const {
    for (int i = 0; i < layout_.cables; ++i) {
      seen_[model_layout_.drive(i)] = x[layout_.drive(i)];
      seen_[model_layout_.rate(model_layout_.drive(i))] = x[layout_.rate(layout_.drive(i))];
    }
    const bool lumped = model_layout_.modes == 1;
    for (int j = 0; j < layout_.directions; ++j) {
      for (int n = 0; n < model_layout_.modes; ++n) {
        seen_[model_layout_.mode(j, n)] = 0;
        seen_[model_layout_.rate(model_layout_.mode(j, n))] = 0;
      }
      for (int n = 0; n < layout_.modes; ++n) {
        const int into = lumped ? 0 : n;
        seen_[model_layout_.mode(j, into)] += x[layout_.mode(j, n)];
        seen_[model_layout_.rate(model_layout_.mode(j, into))] += x[layout_.rate(layout_.mode(j, n))];
      }
    }
  }

  Plant plant_;
  mutable Cascade cascade_;
  ObserverSlot observer_;
  ReferenceFn reference_;
  mutable MechanismData<Scalar> data_;
  MechanismLayout layout_, model_layout_;
  mutable MechanismInput<Scalar> input_;
  mutable TipReference r_;
  mutable BasicMechanismCascadeOutput<Scalar> out_;
  mutable DynamicVector<Scalar> seen_;
  DynamicVector<Scalar> tip_force_;
  Eigen::VectorXi plant_states_;  // the entries of MechanismLayout the loop's plant state holds
  mutable DynamicVector<Scalar> full_, dfull_;  // the plant's state in MechanismLayout, its rate
  mutable DynamicVector<Scalar> y_;             // what the observer measures of the plant
};

}  // namespace cablestiff
