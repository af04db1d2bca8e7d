#pragma once
/// @file mechanism/system.hpp
/// A mechanism as a time-dependent system for the integrators (sim/integrator.hpp):
/// `size` is the state's length fixed at compile time (2 (N + d M), checked against the
/// mechanism), `rhs` is a template on the scalar so that CVODE's Jacobian can come from
/// automatic differentiation. The inputs come from `inputs(t, u)`, which fills a
/// MechanismInput<double> sized for the mechanism. A system holds its workspace: one
/// object serves one thread (copies are independent).

#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "cablestiff/mechanism/dynamics.hpp"

namespace cablestiff {

/// Inputs that stay zero: no current, the cart at rest, no tip force.
struct NoMechanismInput {
  void operator()(double /*t*/, MechanismInput<double>& /*u*/) const {}
};

template <int Size, class InputFn = NoMechanismInput>
class MechanismSystem {
 public:
  static constexpr int size = Size;
  static_assert(Size > 0, "cablestiff: MechanismSystem<Size>: Size is the state's length 2 (N + d M)");
  static_assert(std::is_invocable_v<const InputFn&, double, MechanismInput<double>&>,
                "cablestiff: a mechanism's inputs are given as inputs(t, MechanismInput<double>& u)");

  /// @throws std::invalid_argument for an invalid mechanism or one whose state is not Size long.
  explicit MechanismSystem(Mechanism<double> model, InputFn inputs = {})
      : model_(std::move(model)), inputs_(std::move(inputs)), data_(model_), input_(model_) {
    if (data_.layout.states() != Size) {
      std::ostringstream os;
      os << "cablestiff: mechanism '" << model_.name << "' has " << data_.layout.states()
         << " states, MechanismSystem<" << Size << "> holds " << Size;
      throw std::invalid_argument(os.str());
    }
  }

  template <class S>
  void rhs(double t, const Eigen::Matrix<S, Size, 1>& x, Eigen::Matrix<S, Size, 1>& dxdt) const {
    inputs_(t, input_);
    if constexpr (std::is_same_v<S, double>) {
      mechanismRhs(model_, data_, x, input_, dxdt);
    } else {
      const Mechanism<S> m = model_.template cast<S>();
      MechanismData<S> data(m);
      mechanismRhs(m, data, x, input_.template cast<S>(), dxdt);
    }
  }

  const Mechanism<double>& model() const { return model_; }
  /// The workspace of the last double evaluation (cable forces, tip position).
  const MechanismData<double>& data() const { return data_; }
  /// The inputs at time t.
  const MechanismInput<double>& input(double t) const {
    inputs_(t, input_);
    return input_;
  }

 private:
  Mechanism<double> model_;
  InputFn inputs_;
  mutable MechanismData<double> data_;
  mutable MechanismInput<double> input_;
};

}  // namespace cablestiff
