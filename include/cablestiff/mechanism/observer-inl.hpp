#pragma once
/// @file mechanism/observer-inl.hpp
/// The definitions of mechanism/observer.hpp: included by that header for header-only use,
/// compiled once into cablestiff::compiled otherwise (compiled.hpp).

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>
#include <Eigen/LU>

#include "cablestiff/jacobian.hpp"
#include "cablestiff/mechanism/observer.hpp"
#include "cablestiff/mechanism/statics.hpp"

namespace cablestiff {

namespace detail {

inline void requireObserverPole(const std::string& part, double w) {
  if (!std::isfinite(w) || !(w > 0)) {
    std::ostringstream os;
    os << "cablestiff: observer pole frequency w of " << part << " must be positive and finite, got " << w
       << " rad/s";
    throw std::invalid_argument(os.str());
  }
}

/// A sample period Ts [s]: positive and finite, or with `continuous` also 0.
inline void requireObserverSamplePeriod(double Ts, bool continuous = false) {
  if (!std::isfinite(Ts) || !(Ts > 0 || (continuous && Ts == 0))) {
    std::ostringstream os;
    os << "cablestiff: the mechanism observer's sample period must be "
       << (continuous ? ">= 0 (0: continuous)" : "positive") << " and finite, got " << Ts << " s";
    throw std::invalid_argument(os.str());
  }
}

CABLESTIFF_INLINE void requireObserverGain(const Mechanism<double>& model, const Eigen::MatrixXd& L, DriveMode mode) {
  const MechanismLayout l(model);
  const Eigen::Index ne = integratedStates(l, mode).size(), d = l.directions;
  const Eigen::Index ny = (mode == DriveMode::torque ? l.cables : 0) + d;
  if ((L.rows() != ne && L.rows() != ne + d) || L.cols() != ny) {
    std::ostringstream os;
    os << "cablestiff: mechanism '" << model.name << "': the observer gain is " << L.rows() << " x " << L.cols()
       << ", its " << driveModeName(mode) << "-mode states and measurement need " << ne << " x " << ny << " ("
       << ne + d << " x " << ny << " with a tip-force estimate)";
    throw std::invalid_argument(os.str());
  }
  for (Eigen::Index i = 0; i < L.size(); ++i)
    if (!std::isfinite(L(i))) {
      std::ostringstream os;
      os << "cablestiff: mechanism '" << model.name << "': observer gain entry " << i << " is not finite: " << L(i);
      throw std::invalid_argument(os.str());
    }
}

}  // namespace detail

CABLESTIFF_INLINE MechanismObserverPoles observerPolesFor(const Mechanism<double>& model, const ObserverPoles& stand,
                                                          bool tip_force) {
  validate(model);
  const int N = model.cableCount(), d = model.directionCount(), M = model.modeCount();
  MechanismObserverPoles p;
  p.drives.resize(N);
  for (int i = 0; i < N; ++i) p.drives[i] = i % 2 == 0 ? stand.w_phi1 : stand.w_phi2;
  p.directions = Eigen::VectorXd::Constant(d, stand.w_xn);
  p.modes.resize(M - 1);
  for (int n = 1; n < M; ++n) {
    const StructureMode<double>& b = model.directions[0].modes[static_cast<std::size_t>(n)];
    p.modes[n - 1] = std::sqrt(b.stiffness / b.mass);
  }
  p.zeta = stand.zeta;
  p.tip_force = tip_force ? stand.w_force : 0.0;
  return p;
}

CABLESTIFF_INLINE MechanismObserver::MechanismObserver(Mechanism<double> model, const Eigen::VectorXd& rest_tensions,
                                                       double sample_period, Eigen::MatrixXd L, DriveMode mode)
    : model_(std::move(model)),
      Ts_(sample_period),
      mode_(mode),
      data_(model_),
      rest_(mechanismRest(model_, rest_tensions)),
      L_(std::move(L)) {
  detail::requireObserverSamplePeriod(Ts_);
  detail::requireObserverGain(model_, L_, mode_);
  const int n = data_.layout.states(), ny = measurementSize();
  const Eigen::VectorXi estimated = integratedStates(data_.layout, mode_);
  const int ne = static_cast<int>(estimated.size());
  x_ = rest_.state;
  f_ = Eigen::VectorXd::Zero(L_.rows() - ne);
  rows_.resize(L_.rows());
  rows_ << estimated, Eigen::VectorXi::LinSpaced(f_.size(), n, n + static_cast<int>(f_.size()) - 1);
  pred_ = Eigen::VectorXd::Zero(n + f_.size());
  world_ = pred_;
  cart_frame_ = x_;
  e_ = Eigen::VectorXd::Zero(ny);
  for (MechanismInput<double>& u : stage_) u = MechanismInput<double>(model_);
  for (Eigen::VectorXd& k : k_) k = pred_;
}

CABLESTIFF_INLINE MechanismObserver::MechanismObserver(Mechanism<double> model, const Eigen::VectorXd& rest_tensions,
                                                       double sample_period, const MechanismObserverPoles& poles,
                                                       DriveMode mode)
    : MechanismObserver(model, rest_tensions, sample_period,
                        placeMechanismObserverPoles(model, rest_tensions, sample_period, poles, mode), mode) {}

CABLESTIFF_INLINE void MechanismObserver::setEstimate(const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (x.size() != x_.size()) {
    std::ostringstream os;
    os << "cablestiff: mechanism '" << model_.name << "': an estimate has " << x_.size() << " states, got "
       << x.size();
    throw std::invalid_argument(os.str());
  }
  x_ = x;
}

CABLESTIFF_INLINE void MechanismObserver::setTipForce(const Eigen::Ref<const Eigen::VectorXd>& f) {
  if (f.size() != f_.size()) {
    std::ostringstream os;
    os << "cablestiff: mechanism '" << model_.name << "': the observer's tip-force estimate has " << f_.size()
       << " entries, got " << f.size();
    throw std::invalid_argument(os.str());
  }
  f_ = f;
}

CABLESTIFF_INLINE void MechanismObserver::measure(const Eigen::Ref<const Eigen::VectorXd>& x,
                                                  Eigen::Ref<Eigen::VectorXd> y) const {
  measuredOutputs(data_.layout, x, y, mode_);
}

CABLESTIFF_INLINE bool MechanismObserver::propagate(const MechanismIntervalInputs& in, double h) {
  const MechanismLayout& l = data_.layout;
  const Eigen::Index N = l.cables, d = l.directions;
  if (in.drive_mode != mode_ || in.currents.size() != N ||
      (mode_ == DriveMode::position && (in.servo_angles.size() != N || in.servo_rates.size() != N)))
    return false;
  for (const TipReference& r : in.cart)
    if (r.x.size() != d || r.dx.size() != d || r.ddx.size() != d) return false;
  in.stages(stage_);
  const int n = l.states(), nf = static_cast<int>(f_.size());
  // The state (the model's, the tip force's) in the world frame; the force constant.
  const auto rate = [&](int s, const Eigen::VectorXd& p, Eigen::VectorXd& d) {
    if (nf > 0) stage_[s].tip_force = p.tail(nf);
    if (!worldFrameRhs(model_, data_, p.head(n), stage_[s], cart_frame_, d.head(n))) return false;
    d.tail(nf).setZero();
    return true;
  };
  copyEntries(world_.head(n), x_);
  if (mode_ == DriveMode::position)  // the servos' ramp from their motion at the start
    placeServos(l, in.servo_angles, in.servo_rates, world_);
  copyEntries(world_.tail(nf), f_);
  shiftCartFrame(l, world_.head(n), stage_[0].cart, stage_[0].cart_rate, +1);
  if (!rk4Step(rate, world_, h, k_, pred_)) return false;
  shiftCartFrame(l, pred_.head(n), stage_[2].cart, stage_[2].cart_rate, -1);
  if (mode_ == DriveMode::position)  // the ramps' end as they are, not as RK4 sums them
    for (int i = 0; i < l.cables; ++i) pred_[l.drive(i)] = in.servo_angles[i] + h * in.servo_rates[i];
  return true;
}

CABLESTIFF_INLINE bool MechanismObserver::predict(const MechanismIntervalInputs& in, double h) {
  if (!propagate(in, h)) return false;
  copyEntries(x_, pred_.head(x_.size()));
  copyEntries(f_, pred_.tail(f_.size()));
  return true;
}

CABLESTIFF_INLINE bool MechanismObserver::step(const Eigen::Ref<const Eigen::VectorXd>& y,
                                               const MechanismIntervalInputs& in, double h) {
  if (y.size() != measurementSize() || !propagate(in, h)) return false;
  const Eigen::Index n = x_.size();
  measure(pred_.head(n), e_);
  for (Eigen::Index j = 0; j < e_.size(); ++j) e_[j] = y[j] - e_[j];
  // (x, f) = (x, f)+ + L e on the estimated entries, each row summed in the order of the
  // stand's observer; the servos' entries (position mode) as predicted.
  if (mode_ == DriveMode::position)
    for (int i = 0; i < data_.layout.cables; ++i) {
      const int k = data_.layout.drive(i);
      x_[k] = pred_[k];
      x_[data_.layout.rate(k)] = pred_[data_.layout.rate(k)];
    }
  for (Eigen::Index r = 0; r < L_.rows(); ++r) {
    double s = L_(r, 0) * e_[0];
    for (Eigen::Index j = 1; j < e_.size(); ++j) s += L_(r, j) * e_[j];
    const int i = rows_[r];
    (i < n ? x_[i] : f_[i - n]) = pred_[i] + s;
  }
  return true;
}

CABLESTIFF_INLINE Eigen::MatrixXd observerJacobian(const Mechanism<double>& model, const Eigen::VectorXd& rest_tensions,
                                                   double sample_period, bool tip_force, DriveMode mode) {
  detail::requireObserverSamplePeriod(sample_period, true);
  const bool sampled = sample_period > 0;
  using AD = JacobianScalar;
  const MechanismRest<double> rest = mechanismRest(model, rest_tensions);
  const Mechanism<AD> ma = model.cast<AD>();
  MechanismData<AD> data(ma);
  MechanismInput<double> u(model);
  u.drive_mode = mode;
  u.currents = rest.holding;
  const Eigen::VectorXi est = integratedStates(data.layout, mode);
  const int n = data.layout.states(), ne = static_cast<int>(est.size());
  const int nf = tip_force ? data.layout.directions : 0, na = ne + nf;
  DynamicVector<AD> k[5], out(n);
  for (DynamicVector<AD>& v : k) v.resize(n);
  // The force's rows: constant (f' = 0).
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(na, na);
  if (sampled) J.setIdentity();
  for (int first = 0; first < na; first += jacobianChunk) {
    const auto seed = [&](int i, double v) { return i >= first && i < first + jacobianChunk ? AD::variable(v, i - first) : AD(v); };
    DynamicVector<AD> xa = rest.state.cast<AD>();  // the servos (position mode) at rest
    for (int a = 0; a < ne; ++a) xa[est[a]] = seed(a, rest.state[est[a]]);
    MechanismInput<AD> ua[3] = {u.cast<AD>(), u.cast<AD>(), u.cast<AD>()};
    for (MechanismInput<AD>& v : ua)
      for (int j = 0; j < nf; ++j) v.tip_force[j] = seed(ne + j, 0.0);
    if (sampled ? !mechanismRk4Step(ma, data, ua, xa, sample_period, k, out)
                : !reachingMechanismRhs(ma, data, xa, ua[0], out))
      throw std::invalid_argument("cablestiff: mechanism '" + model.name + "': the cables do not reach " +
                                  (sampled ? "within one step from the rest" : "at the rest"));
    for (int j = first; j < std::min(na, first + jacobianChunk); ++j)
      for (int a = 0; a < ne; ++a) J(a, j) = out[est[a]].derivatives()[j - first];
  }
  return J;
}

CABLESTIFF_INLINE Eigen::MatrixXd observerMeasurementMatrix(const Mechanism<double>& model, bool tip_force,
                                                            DriveMode mode) {
  const MechanismLayout l(model);
  const Eigen::VectorXi est = integratedStates(l, mode);
  const Eigen::Index ny = (mode == DriveMode::torque ? l.cables : 0) + l.directions;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(ny, est.size() + (tip_force ? l.directions : 0));
  Eigen::VectorXd x = Eigen::VectorXd::Zero(l.states());
  for (Eigen::Index a = 0; a < est.size(); ++a) {
    x[est[a]] = 1;
    measuredOutputs(l, x, C.col(a), mode);
    x[est[a]] = 0;
  }
  return C;
}

CABLESTIFF_INLINE Eigen::MatrixXd observerErrorDynamics(const Mechanism<double>& model,
                                                        const Eigen::VectorXd& rest_tensions, double sample_period,
                                                        const Eigen::MatrixXd& L, DriveMode mode) {
  detail::requireObserverGain(model, L, mode);
  const bool force = L.rows() > integratedStates(MechanismLayout(model), mode).size();
  const Eigen::MatrixXd J = observerJacobian(model, rest_tensions, sample_period, force, mode);
  const Eigen::MatrixXd LC = L * observerMeasurementMatrix(model, force, mode);
  if (sample_period > 0) return (Eigen::MatrixXd::Identity(J.rows(), J.cols()) - LC) * J;
  return J - LC;
}

CABLESTIFF_INLINE Eigen::MatrixXd placeMechanismObserverPoles(const Mechanism<double>& model,
                                                              const Eigen::VectorXd& rest_tensions,
                                                              double sample_period,
                                                              const MechanismObserverPoles& poles, DriveMode mode) {
  validate(model);
  const MechanismLayout l(model);
  const bool torque = mode == DriveMode::torque;
  const int N = l.cables, d = l.directions, M = l.modes, Nq = torque ? N : 0;  // Nq: drives measured
  const auto requireCount = [&](const char* what, Eigen::Index got, int want) {
    if (got != want) {
      std::ostringstream os;
      os << "cablestiff: mechanism '" << model.name << "': " << got << " observer poles for " << what << ", it has "
         << want;
      throw std::invalid_argument(os.str());
    }
  };
  if (torque) requireCount("the drives", poles.drives.size(), N);
  requireCount("the directions", poles.directions.size(), d);
  requireCount("the modes beyond the first", poles.modes.size(), M - 1);
  for (int i = 0; i < Nq; ++i) detail::requireObserverPole(detail::partName("drive", i), poles.drives[i]);
  for (int j = 0; j < d; ++j)
    detail::requireObserverPole("direction '" + model.directions[static_cast<std::size_t>(j)].name + "'",
                                poles.directions[j]);
  for (int m = 0; m + 1 < M; ++m) detail::requireObserverPole("mode " + std::to_string(m + 2), poles.modes[m]);
  if (!std::isfinite(poles.zeta) || !(poles.zeta >= 0) || !(poles.zeta < 1)) {
    std::ostringstream os;
    os << "cablestiff: observer damping zeta must be in [0, 1), got " << poles.zeta;
    throw std::invalid_argument(os.str());
  }
  const bool force = poles.tip_force != 0.0;
  if (force) detail::requireObserverPole("the tip force", poles.tip_force);
  const bool sampled = sample_period > 0;  // Phi: the one-step map's Jacobian, or A (continuous)
  const Eigen::MatrixXd Phi = observerJacobian(model, rest_tensions, sample_period, force, mode);
  if (M == 1 && !force) {
    Eigen::VectorXd w(Nq + d);
    w << poles.drives.head(Nq), poles.directions;
    return sampled ? sampledDecoupledObserverGain(Phi, w, poles.zeta, sample_period)
                   : decoupledObserverGain(Phi, w, poles.zeta);
  }
  // Each pole's image: exp(s Ts) sampled; continuous s itself, in time scaled by w0.
  const double w0 = sampled ? 1.0 : poles.directions[0];
  const auto image = [&](std::complex<double> s) { return sampled ? std::exp(s * sample_period) : s / w0; };
  const auto pair = [&](double w) {  // (b, -a, 1) of z^2 - a z + b at the images of s^2 + 2 zeta w s + w^2
    const std::complex<double> z = image(secondOrderPole(w, poles.zeta));
    return Eigen::Vector3d(std::norm(z), -2 * z.real(), 1);
  };
  // The estimated states' positions: the drives' (torque mode), then the modes'; a layout
  // position p (>= the first estimated) sits at p - first, its rate `count` further on.
  const int first = torque ? 0 : N, count = l.positions() - first, ne = 2 * count;
  // Error polynomials, lowest coefficient first: a drive's pair; a direction's product of
  // its pairs (and the force's real pole).
  const int width = 2 * M + (force ? 1 : 0), na = ne + (force ? d : 0);
  Eigen::MatrixXd poly = Eigen::MatrixXd::Zero(Nq + d, width);
  Eigen::VectorXi degree(Nq + d);
  for (int i = 0; i < Nq; ++i) {
    poly.row(i).head<2>() = pair(poles.drives[i]).head<2>().transpose();
    degree[i] = 2;
  }
  for (int j = 0; j < d; ++j) {
    Eigen::VectorXd c = Eigen::VectorXd::Zero(width + 1);  // monic, lowest first
    c[0] = 1;
    int deg = 0;
    const auto times = [&](const Eigen::VectorXd& factor) {  // c *= factor (monic, lowest first)
      Eigen::VectorXd next = Eigen::VectorXd::Zero(width + 1);
      for (int k = 0; k <= deg; ++k)
        for (Eigen::Index q = 0; q < factor.size(); ++q) next[k + q] += factor[q] * c[k];
      c = next;
      deg += static_cast<int>(factor.size()) - 1;
    };
    for (int m = 0; m < M; ++m) times(pair(m == 0 ? poles.directions[j] : poles.modes[m - 1]));
    if (force) times(Eigen::Vector2d(-image(-poles.tip_force).real(), 1));
    poly.row(Nq + j) = c.head(width).transpose();
    degree[Nq + j] = width;
  }
  Eigen::MatrixXd F, G, C = Eigen::MatrixXd::Zero(Nq + d, na);
  companionErrorDynamics(poly, degree, F, G);
  for (int i = 0; i < Nq; ++i) C(i, l.drive(i) - first) = 1;
  for (int j = 0; j < d; ++j)
    for (int m = 0; m < M; ++m) C(Nq + j, l.mode(j, m) - first) = 1;
  // Scaled states (positions as they are): each rate over its pair's w, each force over
  // m w^2 of its direction's TCP pair (m = 1 / sum_n 1/m_n), which keeps the Sylvester
  // solution well conditioned; C is unchanged by it.
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(na);
  for (int i = 0; i < Nq; ++i) scale[count + l.drive(i) - first] = 1 / poles.drives[i];
  for (int j = 0; j < d; ++j) {
    double inverse_mass = 0;
    for (int m = 0; m < M; ++m) {
      const StructureMode<double>& mode_jm = model.directions[static_cast<std::size_t>(j)].modes[static_cast<std::size_t>(m)];
      inverse_mass += 1 / mode_jm.mass;
      scale[count + l.mode(j, m) - first] = 1 / (m == 0 ? poles.directions[j] : poles.modes[m - 1]);
    }
    if (force) scale[ne + j] = inverse_mass / (poles.directions[j] * poles.directions[j]);
  }
  const Eigen::MatrixXd scaled = scale.asDiagonal() * Phi * scale.cwiseInverse().asDiagonal() / w0;
  const Eigen::MatrixXd Lt = w0 * (scale.cwiseInverse().asDiagonal() * luenbergerObserverGain(scaled, C, F, G));
  return sampled ? detail::solve(Eigen::FullPivLU<Eigen::MatrixXd>(Phi), Lt) : Lt;
}

}  // namespace cablestiff
