#pragma once
/// @file mechanism/continuous_observer-inl.hpp
/// The definitions of mechanism/continuous_observer.hpp's class template, included by that
/// header; in the compiled mode the library holds BasicContinuousMechanismObserver<double>'s
/// (compiled.hpp).

#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Core>

#include "cablestiff/mechanism/continuous_observer.hpp"
#include "cablestiff/mechanism/statics.hpp"

namespace cablestiff {

template <class Scalar>
BasicContinuousMechanismObserver<Scalar>::BasicContinuousMechanismObserver(Mechanism<Scalar> model,
                                                                           const Vector& rest_tensions,
                                                                           Eigen::MatrixXd L, DriveMode mode)
    : model_(std::move(model)), mode_(mode), L_(std::move(L)), data_(model_), input_(model_) {
  const MechanismRest<Scalar> rest = mechanismRest(model_, rest_tensions);
  detail::requireObserverGain(model_, L_, mode_);
  estimated_ = integratedStates(data_.layout, mode_);
  rest_estimate_ = Eigen::VectorXd::Zero(L_.rows());
  for (Eigen::Index a = 0; a < estimated_.size(); ++a) rest_estimate_[a] = value(rest.state[estimated_[a]]);
  sizeWorkspace();
}

template <class Scalar>
template <class Other>
BasicContinuousMechanismObserver<Scalar>::BasicContinuousMechanismObserver(
    Mechanism<Scalar> model, const BasicContinuousMechanismObserver<Other>& o)
    : model_(std::move(model)),
      mode_(o.mode_),
      L_(o.L_),
      estimated_(o.estimated_),
      rest_estimate_(o.rest_estimate_),
      data_(model_),
      input_(model_) {
  sizeWorkspace();
}

template <class Scalar>
void BasicContinuousMechanismObserver<Scalar>::sizeWorkspace() {
  input_.drive_mode = mode_;
  dx_ = Vector::Zero(data_.layout.states());
  e_ = Vector::Zero(L_.cols());
}

template <class Scalar>
void BasicContinuousMechanismObserver<Scalar>::rate(const Eigen::Ref<const Vector>& z, const Eigen::Ref<const Vector>& y,
                                                    const Eigen::Ref<const Vector>& x, const MechanismInput<Scalar>& u,
                                                    Eigen::Ref<Vector> dz) const {
  const MechanismLayout& l = data_.layout;
  const Eigen::Index ne = estimated_.size(), d = l.directions;
  if (z.size() != size() || dz.size() != size() || y.size() != measurementSize() || x.size() != l.states() ||
      u.currents.size() != l.cables || u.cart.size() != d || u.cart_rate.size() != d ||
      u.cart_acceleration.size() != d) {
    std::ostringstream os;
    os << "cablestiff: mechanism '" << model_.name << "': the continuous observer's rate takes an estimate and its "
       << "rate of " << size() << " entries, a measurement of " << measurementSize() << ", a state of " << l.states()
       << ", " << l.cables << " currents and the cart, its rate and acceleration along " << d << " directions; got "
       << z.size() << ", " << dz.size() << ", " << y.size() << ", " << x.size() << ", " << u.currents.size() << ", "
       << u.cart.size() << ", " << u.cart_rate.size() << " and " << u.cart_acceleration.size();
    throw std::invalid_argument(os.str());
  }
  input_.currents = u.currents;
  input_.cart = u.cart, input_.cart_rate = u.cart_rate, input_.cart_acceleration = u.cart_acceleration;
  tipForce(z, input_.tip_force);
  mechanismRhs(model_, data_, x, input_, dx_);
  measuredOutputs(l, x, e_, mode_);
  for (Eigen::Index j = 0; j < e_.size(); ++j) e_[j] = y[j] - e_[j];
  // z' = f + L e, each row summed in the order of the stand's observer; f' = 0.
  for (Eigen::Index r = 0; r < L_.rows(); ++r) {
    Scalar s = L_(r, 0) * e_[0];
    for (Eigen::Index j = 1; j < e_.size(); ++j) s += L_(r, j) * e_[j];
    dz[r] = (r < ne ? dx_[estimated_[r]] : Scalar(0)) + s;
  }
}

}  // namespace cablestiff
