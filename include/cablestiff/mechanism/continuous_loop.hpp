#pragma once
/// @file mechanism/continuous_loop.hpp
/// A mechanism under the generic cascade in continuous time, as a system for the
/// integrators (docs/mechanisms.md, "The cascade"): the plant's state, then the
/// cascade's filter state. The cart follows the reference. The controller sees the
/// drives' angles and rates and, for each direction, what its model holds: with one mode,
/// the tip's deflection w_j and its rate (the sum of the plant's modal coordinates; on a
/// plant with more modes, what a spillover study runs); with the plant's M modes, each
/// modal coordinate and its rate. In position mode the drives are ideal servos at the
/// filter states (phi_i = phi_id, phi_i' = phi_id', the laws' own rates:
/// MechanismCascade::seatServos), so the plant's state is the structure's alone
/// (integratedStates: the modes' positions, then their rates). A loop holds its
/// workspace: one object serves one thread (copies are independent).

#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "cablestiff/mechanism/cascade.hpp"
#include "cablestiff/mechanism/statics.hpp"

namespace cablestiff {

/// @tparam PlantSize  the plant's state length 2 (N + d M); position mode 2 d M
/// @tparam FilterSize the cascade's filter length N + d
/// @tparam ReferenceFn a tip reference (isTipReference, mechanism/cascade.hpp), evaluated
///         from the right inside each interval between its breakpoints
/// @tparam Mode how the drives are commanded
template <int PlantSize, int FilterSize, class ReferenceFn, DriveMode Mode = DriveMode::torque>
class MechanismLoop {
 public:
  static constexpr DriveMode mode = Mode;
  static constexpr int size = PlantSize + FilterSize;
  using State = Eigen::Matrix<double, size, 1>;
  static_assert(isTipReference<ReferenceFn>,
                "cablestiff: a tip reference is given as reference(t, TipReference& r) or, where it jumps, "
                "reference(t, Side side, TipReference& r)");

  /// @throws std::invalid_argument if the sizes do not match the plant and the cascade,
  ///         or the cascade's model has other cables or directions than the plant.
  MechanismLoop(Mechanism<double> plant, MechanismCascade cascade, ReferenceFn reference)
      : plant_(std::move(plant)),
        cascade_(std::move(cascade)),
        reference_(std::move(reference)),
        data_(plant_),
        layout_(plant_),
        model_layout_(cascade_.model()),
        input_(plant_),
        r_(plant_.directionCount()),
        out_(plant_.cableCount(), plant_.directionCount()),
        seen_(Eigen::VectorXd::Zero(model_layout_.states())),
        tip_force_(Eigen::VectorXd::Zero(layout_.directions)),
        plant_states_(integratedStates(layout_, Mode)),
        full_(Eigen::VectorXd::Zero(layout_.states())),
        dfull_(full_) {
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
  }

  /// The plant at the pre-loaded rest of the tensions the cascade's distribution gives a
  /// zero wrench, the filters at theirs.
  State restState() {
    Eigen::VectorXd T;
    const Eigen::VectorXd c = cascade_.restFilter(&T);
    const Eigen::VectorXd rest = mechanismRest(plant_, T).state;
    State x;
    for (int k = 0; k < PlantSize; ++k) x[k] = rest[plant_states_[k]];
    x.template tail<FilterSize>() = c;
    return x;
  }

  /// @throws InfeasibleTensionsAt where no tensions within the bounds give the wrench.
  void rhs(double t, const State& x, State& dxdt) const {
    tipReferenceAt(reference_, t, Side::right, r_);
    const auto c = x.template tail<FilterSize>();
    for (int k = 0; k < PlantSize; ++k) full_[plant_states_[k]] = x[k];
    seen(full_);
    cascade_.prepare(seen_, r_);
    const bool feasible = Mode == DriveMode::torque || cascade_.seatServos(c, out_);
    if (feasible) cascade_.laws(c, out_, Mode);
    if (!feasible || !out_.feasible)
      throw InfeasibleTensionsAt(t, infeasibleTensions(out_.wrench, cascade_.settings().bounds));
    if constexpr (Mode == DriveMode::position) {  // the plant's servos where the laws saw them
      const Eigen::VectorXd& at = cascade_.preparedState();  // the model's layout
      const int N = layout_.cables;
      placeServos(layout_, at.segment(model_layout_.drive(0), N), at.segment(model_layout_.rate(model_layout_.drive(0)), N),
                  full_);
    }
    input_.currents = out_.currents;
    input_.tip_force = tip_force_;
    input_.cart = r_.x;
    input_.cart_rate = r_.dx;
    input_.cart_acceleration = r_.ddx;
    mechanismRhs(plant_, data_, full_, input_, dfull_);
    for (int k = 0; k < PlantSize; ++k) dxdt[k] = dfull_[plant_states_[k]];
    dxdt.template tail<FilterSize>() = out_.rates;
  }


  /// The external force on the tip along each direction [N] (zero unless set): a
  /// disturbance the controller does not know of.
  Eigen::VectorXd& tipForce() { return tip_force_; }

  /// The last evaluation's cascade output and plant workspace (cable forces).
  const MechanismCascadeOutput& output() const { return out_; }
  const MechanismData<double>& plantData() const { return data_; }
  const Mechanism<double>& plant() const { return plant_; }
  /// The tip reference at time t.
  const TipReference& reference(double t) const {
    tipReferenceAt(reference_, t, Side::right, r_);
    return r_;
  }

 private:
  /// What the controller sees of the plant's state x (MechanismLayout): the drives, and per
  /// direction either every modal coordinate and its rate (a model with the plant's modes)
  /// or, for a one-mode model, the TCP deflection sum_n q_n and its rate.
  void seen(const Eigen::VectorXd& x) const {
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

  Mechanism<double> plant_;
  mutable MechanismCascade cascade_;
  ReferenceFn reference_;
  mutable MechanismData<double> data_;
  MechanismLayout layout_, model_layout_;
  mutable MechanismInput<double> input_;
  mutable TipReference r_;
  mutable MechanismCascadeOutput out_;
  mutable Eigen::VectorXd seen_;
  Eigen::VectorXd tip_force_;
  Eigen::VectorXi plant_states_;  // the entries of MechanismLayout the loop's plant state holds
  mutable Eigen::VectorXd full_, dfull_;  // the plant's state in MechanismLayout, its rate
};

}  // namespace cablestiff
