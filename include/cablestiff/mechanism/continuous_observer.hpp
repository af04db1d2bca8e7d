#pragma once
/// @file mechanism/continuous_observer.hpp
/// The continuous observer of any mechanism (docs/mechanisms.md, "The continuous
/// observer"): the model's equations M1-M4 under the known inputs plus output injection,
///   z' = f(x(z), u) + L (y - C x(z)),
/// integrated with the plant by the continuous loop (mechanism/continuous_loop.hpp). The
/// estimate z holds the entries of the model's state that the drive mode integrates
/// (integratedStates: torque mode all of them, position mode the structure's, the servos
/// being known from their commands), then, for a disturbance observer, a constant tip
/// force per direction (f' = 0), which the model applies to the tip. y = C x is what a
/// stand measures (measuredOutputs): each drive's angle (torque mode) and each
/// direction's TCP deflection from the cart [rad, m]. The estimate is in the cart's frame,
/// as the plant's state: in continuous time the world frame of the stand's observer is
/// the same equations in other coordinates. The gain is the caller's or
/// placeMechanismObserverPoles' for sample period 0 (mechanism/observer.hpp).
///
/// A loop may take an observer of one's own instead: any type with the members of
/// ContinuousMechanismObserver that isContinuousMechanismObserver
/// (mechanism/continuous_loop.hpp) lists.

#include <type_traits>

#include <Eigen/Core>

#include "cablestiff/compiled.hpp"
#include "cablestiff/mechanism/cascade.hpp"
#include "cablestiff/mechanism/dynamics.hpp"
#include "cablestiff/mechanism/observer.hpp"

namespace cablestiff {

/// The library's continuous observer. A const object may be used by one thread at a time
/// (rate() fills a workspace); copies are independent. Scalar: double, or Jet<double, K>
/// for the rate's derivatives, reached by cast() from the double observer (the gain
/// stays double; the constructors are double's).
template <class Scalar = double>
class BasicContinuousMechanismObserver {
 public:
  using Vector = DynamicVector<Scalar>;

  /// An observer of `model` with the gain L (one column per measured entry, N + d in
  /// torque mode and d in position mode; one row per estimated state, in the order of
  /// integratedStates(), and d more for a tip-force estimate), resting at the model's
  /// rest under `rest_tensions` [N] with no tip force.
  /// @throws std::invalid_argument for an invalid model, rest tensions that leave the tip
  ///         a net force, or a gain of the wrong size or not finite.
  BasicContinuousMechanismObserver(Mechanism<Scalar> model, const Vector& rest_tensions, Eigen::MatrixXd L,
                                   DriveMode mode = DriveMode::torque);
  /// With the gain of placeMechanismObserverPoles(model, rest_tensions, 0, poles, mode).
  template <class S = Scalar, class = std::enable_if_t<std::is_same_v<S, double>>>
  BasicContinuousMechanismObserver(Mechanism<double> model, const Eigen::VectorXd& rest_tensions,
                                   const MechanismObserverPoles& poles, DriveMode mode = DriveMode::torque)
      : BasicContinuousMechanismObserver(model, rest_tensions,
                                         placeMechanismObserverPoles(model, rest_tensions, 0.0, poles, mode), mode) {}

  /// The same observer on another scalar (its model cast, the gain and rest estimate as
  /// they are): for a jet to differentiate a loop with it.
  template <class Other>
  BasicContinuousMechanismObserver<Other> cast() const {
    return BasicContinuousMechanismObserver<Other>(model_.template cast<Other>(), *this);
  }

  const Mechanism<Scalar>& model() const { return model_; }
  const Eigen::MatrixXd& gain() const { return L_; }
  DriveMode driveMode() const { return mode_; }
  /// The estimate's length: the estimated states, and d more with a tip-force estimate.
  int size() const { return static_cast<int>(L_.rows()); }
  int measurementSize() const { return static_cast<int>(L_.cols()); }
  bool estimatesTipForce() const { return size() > estimated_.size(); }
  /// The estimate at the model's rest, no tip force.
  const Eigen::VectorXd& restEstimate() const { return rest_estimate_; }

  /// The model's state (MechanismLayout) that the estimate z stands for: z's entries into
  /// x, the others (position mode: the servos') left as x holds them.
  template <class Z, class X>
  void modelState(const Z& z, X&& x) const {
    for (Eigen::Index a = 0; a < estimated_.size(); ++a) x[estimated_[a]] = z[a];
  }
  /// The estimated tip force along each direction [N] (zero without a tip-force estimate).
  template <class Z, class F>
  void tipForce(const Z& z, F&& f) const {
    const Eigen::Index ne = estimated_.size();
    for (Eigen::Index j = 0; j < f.size(); ++j) f[j] = estimatesTipForce() ? z[ne + j] : Scalar(0);
  }

  /// z' at the estimate z (size() entries) into dz (as many) for the measurement y
  /// (measurementSize()) and the inputs u (the currents and the cart, sized for the model;
  /// its tip force is not used: the model's is the estimate's). x is the model's state at
  /// z (modelState; MechanismLayout(model()).states() entries), with the servos (position
  /// mode) where the laws put them. Allocates nothing.
  /// @throws std::invalid_argument for vectors of other lengths;
  ///         std::domain_error where the model's cables have no geometry at x (mechanismRhs)
  void rate(const Eigen::Ref<const Vector>& z, const Eigen::Ref<const Vector>& y, const Eigen::Ref<const Vector>& x,
            const MechanismInput<Scalar>& u, Eigen::Ref<Vector> dz) const;

 private:
  template <class Other>
  friend class BasicContinuousMechanismObserver;
  /// `model` (o's cast) with o's gain and rest estimate.
  template <class Other>
  BasicContinuousMechanismObserver(Mechanism<Scalar> model, const BasicContinuousMechanismObserver<Other>& o);
  /// The workspace rate() fills, sized for the model and the gain, its inputs in the
  /// observer's drive mode.
  void sizeWorkspace();

  Mechanism<Scalar> model_;
  DriveMode mode_;
  Eigen::MatrixXd L_;
  Eigen::VectorXi estimated_;  // integratedStates(layout, mode)
  Eigen::VectorXd rest_estimate_;
  mutable MechanismData<Scalar> data_;
  mutable MechanismInput<Scalar> input_;
  mutable Vector dx_, e_;
};

using ContinuousMechanismObserver = BasicContinuousMechanismObserver<double>;

/// The continuous observer of `cascade`'s model at the rest of its distribution (the
/// tensions it gives a zero wrench), its error poles at `poles`.
/// @throws as ContinuousMechanismObserver and MechanismCascade::restFilter.
inline ContinuousMechanismObserver continuousObserverFor(MechanismCascade cascade, const MechanismObserverPoles& poles,
                                                         DriveMode mode = DriveMode::torque) {
  Eigen::VectorXd T;
  cascade.restFilter(&T);
  return ContinuousMechanismObserver(cascade.model(), T, poles, mode);
}

}  // namespace cablestiff

#include "cablestiff/mechanism/continuous_observer-inl.hpp"

#ifdef CABLESTIFF_COMPILED
namespace cablestiff {
extern template class BasicContinuousMechanismObserver<double>;
}  // namespace cablestiff
#endif
