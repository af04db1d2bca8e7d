#pragma once
/// @file mechanism/cascade-inl.hpp
/// The definitions of mechanism/cascade.hpp's class template, included by that header;
/// in the compiled mode the library holds BasicMechanismCascade<double>'s and those on
/// Jet<double, 16> (compiled.hpp).

#include <utility>

#include <Eigen/Core>

#include "cablestiff/mechanism/cascade.hpp"
#include "cablestiff/mechanism/statics.hpp"

namespace cablestiff {

template <class Scalar>
BasicMechanismCascade<Scalar>::BasicMechanismCascade(Mechanism<Scalar> model, const MechanismCascadeSettings& s)
    : model_(std::move(model)),
      settings_(s),
      data_(model_),
      layout_(model_),
      distributor_(model_.cableCount(), model_.directionCount(), s.method, s.bounds),
      input_(model_) {
  validate(s.gains);
  const int N = layout_.cables, d = layout_.directions;
  inverse_mass_ = Vector::Zero(d);
  for (int j = 0; j < d; ++j)
    for (const StructureMode<Scalar>& b : model_.directions[static_cast<std::size_t>(j)].modes)
      inverse_mass_[j] += 1 / b.mass;
  A_.resize(d, N);
  dA_.resize(d, N);
  f_.resize(N);
  df_.resize(N);
  rhs_.resize(d);
  sol_.resize(d);
  y_.resize(d);
  dy_.resize(d);
  Hv_.resize(3, N);
  dAF_.resize(d, N);
  dG_.resize(d, d);
  m_ = Vector::Zero(layout_.states());
  r_ = Reference(d);
  tcp_ = Matrix::Zero(5, d);
  tip_acc_ = Vector3<Scalar>::Zero();
}

template <class Scalar>
typename BasicMechanismCascade<Scalar>::Vector BasicMechanismCascade<Scalar>::restFilter(Vector* tensions) {
  const int N = layout_.cables, d = layout_.directions;
  computeCables(model_, data_, DynamicVector<Scalar>::Zero(layout_.states()), MechanismInput<Scalar>(model_));
  structureMatrix(model_, data_, A_);
  distributor_.setRegulatedTension(settings_.bounds.mean);
  const Vector T = distributor_.tensionsFor(A_, Vector::Zero(d));
  const MechanismRest<Scalar> rest = mechanismRest(model_, T);
  Vector c = Vector::Zero(N + d);
  c.head(N) = rest.state.head(N);
  if (tensions) *tensions = T;
  return c;
}

template <class Scalar>
void BasicMechanismCascade<Scalar>::evaluate(const Eigen::Ref<const Vector>& c,
                                             const Eigen::Ref<const Vector>& m, const Reference& r,
                                             Output& out) {
  prepare(m, r);
  laws(c, out);
}

template <class Scalar>
void BasicMechanismCascade<Scalar>::prepare(const Eigen::Ref<const Vector>& m, const Reference& r) {
  const int N = layout_.cables, d = layout_.directions;
  copyEntries(m_, m);
  r_.assign(r);
  for (int j = 0; j < d; ++j) {
    input_.cart[j] = r.x[j];
    input_.cart_rate[j] = r.dx[j];
    input_.cart_acceleration[j] = r.ddx[j];
  }
  computeCables(model_, data_, m, input_);
  structureMatrix(model_, data_, A_);
  // The Hessians for A' and each cable's chi'' = g . P'' + P'^T H P'.
  for (int i = 0; i < N; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const MechanismCable<Scalar>& cb = data_.cables[k];
    Hv_.col(i) = cableHessianTimes(data_.frames[k], cb.shape, data_.rho[k], data_.tip_rate);
    for (int j = 0; j < d; ++j) dA_(j, i) = -Hv_.col(i).dot(model_.directions[static_cast<std::size_t>(j)].axis);
  }
  stateTerms();
}

template <class Scalar>
void BasicMechanismCascade<Scalar>::stateTerms() {
  const int d = layout_.directions;
  const Vector& m = m_;
  const Reference& r = r_;
  // The TCP law's terms of the state; the model's tip acceleration (M1 per mode, the
  // cables' pull at m and the cart at the reference).
  tip_acc_.setZero();
  for (int j = 0; j < d; ++j) {
    const TipDirection<Scalar>& dir = model_.directions[static_cast<std::size_t>(j)];
    // w = sum_n q_n; W enters mode n as W / m_n, so w'' = W sum_n 1/m_n - flex with
    // flex = sum_n (c_n q_n' + k_n q_n + Gamma_n x'') / m_n [m/s^2], and dflex its rate.
    Scalar w(0), dw(0), ddw(0), flex(0), dflex(0);
    for (int n = 0; n < layout_.modes; ++n) {
      const StructureMode<Scalar>& b = dir.modes[static_cast<std::size_t>(n)];
      const Scalar q = m[layout_.mode(j, n)], dq = m[layout_.rate(layout_.mode(j, n))];
      const Scalar ddq = modeAcceleration(b, data_.cable_pull[j], q, dq, r.ddx[j]);
      w += q, dw += dq, ddw += ddq;
      flex += (b.damping * dq + b.stiffness * q + b.participation * r.ddx[j]) / b.mass;
      dflex += (b.damping * ddq + b.stiffness * dq + b.participation * r.dddx[j]) / b.mass;
    }
    tcp_(0, j) = -w, tcp_(1, j) = -dw, tcp_(2, j) = -ddw, tcp_(3, j) = flex, tcp_(4, j) = dflex;
    tip_acc_ += dir.axis * (r.ddx[j] + ddw);
  }
}

template <class Scalar>
void BasicMechanismCascade<Scalar>::moveDrives() {
  recomputeCableForces(model_, data_, m_);
  stateTerms();
}

template <class Scalar>
bool BasicMechanismCascade<Scalar>::distributeAt(const Eigen::Ref<const Vector>& c, Output& out) {
  const int N = layout_.cables, d = layout_.directions;
  const ControlGains& g = settings_.gains;
  for (int j = 0; j < d; ++j) {
    const Scalar e = tcp_(0, j), de = tcp_(1, j), dde = tcp_(2, j);
    const Scalar A = r_.ddx[j] + g.tcp.kp() * e + g.tcp.kd() * de + g.ki * c[N + j];
    const Scalar dA = r_.dddx[j] + g.tcp.kp() * de + g.tcp.kd() * dde + g.ki * e;
    // w'' = A - x'' solved for the tip force, and its rate.
    out.wrench[j] = (A - r_.ddx[j] + tcp_(3, j)) / inverse_mass_[j];
    rhs_[j] = (dA - r_.dddx[j] + tcp_(4, j)) / inverse_mass_[j];
    out.rates[N + j] = e;
  }
  const bool preload = settings_.method == TensionMethod::preload;
  const int reg = distributor_.bounds().regulated;
  if (preload) distributor_.setRegulatedTension(data_.cables[static_cast<std::size_t>(reg)].force);
  out.feasible = distributor_.distribute(A_, out.wrench, f_);
  if (!out.feasible) return false;
  out.targets = f_;
  if (preload) out.targets[reg] = settings_.bounds.mean;
  return true;
}

template <class Scalar>
bool BasicMechanismCascade<Scalar>::filterRates(const Eigen::Ref<const Vector>& c, Output& out) {
  if (!distributeAt(c, out)) return false;
  for (int i = 0; i < layout_.cables; ++i) out.rates[i] = filterRate(i, c[i], out.targets[i]);
  return true;
}

template <class Scalar>
void BasicMechanismCascade<Scalar>::laws(const Eigen::Ref<const Vector>& c, Output& out, DriveMode mode) {
  if (!distributeAt(c, out)) return;
  const ControlGains& g = settings_.gains;
  const bool preload = settings_.method == TensionMethod::preload;
  const int reg = distributor_.bounds().regulated;
  // The regulated drive first (its target is constant), then the distribution's rate.
  const Scalar regulated_rate = preload ? driveLaw(reg, c, out, Scalar(0), g.preload, mode) : Scalar(0);
  distributionRate(preload ? reg : -1, regulated_rate);
  for (int i = 0; i < layout_.cables; ++i)
    if (!(preload && i == reg)) driveLaw(i, c, out, df_[i], g.drive1, mode);
}

template <class Scalar>
bool BasicMechanismCascade<Scalar>::seatServos(const Eigen::Ref<const Vector>& c, Output& out) {
  const int N = layout_.cables;
  for (int i = 0; i < N; ++i) m_[layout_.drive(i)] = c[i];
  if (settings_.method == TensionMethod::preload) {  // its filter rate needs the tip's motion alone
    const int reg = distributor_.bounds().regulated;
    m_[layout_.rate(layout_.drive(reg))] = filterRate(reg, c[reg], settings_.bounds.mean);
    moveDrives();
  }
  if (!filterRates(c, out)) return false;
  for (int i = 0; i < N; ++i) m_[layout_.rate(layout_.drive(i))] = out.rates[i];
  moveDrives();
  return true;
}

template <class Scalar>
Scalar BasicMechanismCascade<Scalar>::filterRate(int i, const Scalar& phid, const Scalar& T) const {
  const std::size_t k = static_cast<std::size_t>(i);
  const CableSpec<Scalar>& spec = model_.cables[k];
  const MechanismCable<Scalar>& cb = data_.cables[k];
  const Scalar sr = spec.winding * spec.radius;
  return ((T * cb.shape.L - spec.kL * cb.chi - spec.bL * cb.dchi) / sr - spec.kL * phid) / spec.bL;
}

template <class Scalar>
Scalar BasicMechanismCascade<Scalar>::driveLaw(int i, const Eigen::Ref<const Vector>& c,
                                               Output& out, const Scalar& dT, const LoopGains& loop,
                                               DriveMode mode) {
  const std::size_t k = static_cast<std::size_t>(i);
  const CableSpec<Scalar>& spec = model_.cables[k];
  const DriveSpec<Scalar>& drive = model_.drives[k];
  const MechanismCable<Scalar>& cb = data_.cables[k];
  const Vector& m = m_;
  const Scalar sr = spec.winding * spec.radius, L = cb.shape.L;
  const Scalar T = out.targets[i];
  const Scalar phid = c[i];
  const Scalar dphid = filterRate(i, phid, T);
  const Scalar ddchi = cb.pull.dot(tip_acc_) + data_.tip_rate.dot(Hv_.col(i));
  const Scalar ddphid = ((dT * L + T * cb.dL - spec.kL * cb.dchi - spec.bL * ddchi) / sr - spec.kL * dphid) / spec.bL;
  out.rates[i] = dphid;
  out.accelerations[i] = ddphid;
  // F' = (kL xi' + bL xi'') / L - F L' / L, xi'' = chi'' + s r phi'' (M4; the model's drive
  // under the current, or the servo).
  Scalar ddphi = ddphid;
  if (mode == DriveMode::torque) {
    const Scalar phi = m[layout_.drive(i)], dphi = m[layout_.rate(layout_.drive(i))];
    const Scalar e = phid - phi, de = dphid - dphi;
    const Scalar friction = driveFriction(drive, dphi);
    const Scalar i_cmd = (drive.inertia * (ddphid + loop.kp() * e + loop.kd() * de) + friction + sr * cb.force) /
                         drive.torque_constant;
    out.currents[i] = i_cmd;
    ddphi = (drive.torque_constant * i_cmd - sr * cb.force - friction) / drive.inertia;
  } else {
    out.currents[i] = 0;
  }
  return (spec.kL * cb.dxi + spec.bL * (ddchi + sr * ddphi)) / L - cb.elastic * cb.dL / L;
}

template <class Scalar>
void BasicMechanismCascade<Scalar>::distributionRate(int reg, const Scalar& regulated_rate) {
  // Plain loops at d <= 3 (as the distribution's solve, mechanism/tension_distribution-inl.hpp).
  const int N = layout_.cables, d = layout_.directions;
  const Eigen::VectorXi& set = distributor_.activeSet();
  const double mean = settings_.bounds.mean;  // [N]
  Vector& dr = rhs_;  // holds w' on entry
  for (int i = 0; i < N; ++i) {
    if (set[i] != 0) {
      const Scalar held = f_[i];
      const Scalar dheld = i == reg ? regulated_rate : Scalar(0);
      for (int j = 0; j < d; ++j) dr[j] -= dA_(j, i) * held + A_(j, i) * dheld;
    } else {
      for (int j = 0; j < d; ++j) dr[j] -= dA_(j, i) * mean;
    }
  }
  // G is positive definite: the distribution solved with this set.
  const GramFactor<Scalar>& gram = distributor_.activeGram(A_);
  const int k = distributor_.freeCount();
  const Eigen::VectorXi& free = distributor_.freeCables();
  const Matrix& AF = distributor_.freeColumns();
  for (int c = 0; c < k; ++c)
    for (int j = 0; j < d; ++j) dAF_(j, c) = dA_(j, free[c]);
  // r = A_F (f_F - f_m) for the answer in f_; y from G y = r.
  for (int j = 0; j < d; ++j) sol_[j] = 0;
  for (int c = 0; c < k; ++c)
    for (int j = 0; j < d; ++j) sol_[j] += AF(j, c) * (f_[free[c]] - mean);
  // G' = A_F' A_F^T + A_F A_F'^T = X + X^T.
  detail::gramProduct(dAF_, AF, k, dG_);
  for (Eigen::Index a = 0; a < dG_.rows(); ++a)
    for (Eigen::Index b = 0; b <= a; ++b) dG_(a, b) = dG_(b, a) = dG_(a, b) + dG_(b, a);
  copyEntries(y_, sol_);
  gram.solveInPlace(y_);
  for (int j = 0; j < d; ++j) {  // dr -= G' y
    Scalar s(0);
    for (int b = 0; b < d; ++b) s += dG_(j, b) * y_[b];
    dr[j] -= s;
  }
  copyEntries(dy_, dr);
  gram.solveInPlace(dy_);
  for (int i = 0; i < N; ++i) df_[i] = 0;
  for (int c = 0; c < k; ++c) df_[free[c]] = dAF_.col(c).dot(y_) + AF.col(c).dot(dy_);
}

template <class Scalar>
void BasicMechanismCascade<Scalar>::integralSlopes(Eigen::Ref<Matrix> B) {
  // The free cables of the last distribution and their Gram matrix G = A_F A_F^T.
  const GramFactor<Scalar>& gram = distributor_.activeGram(A_);
  const Eigen::VectorXi& free = distributor_.freeCables();
  B.setZero();
  for (int c = 0; c < distributor_.freeCount(); ++c) {
    const int i = free[c];
    const CableSpec<Scalar>& spec = model_.cables[static_cast<std::size_t>(i)];
    y_ = A_.col(i);
    gram.solveInPlace(y_);  // row i of dT_F / dW (G symmetric)
    const Scalar dT = data_.cables[static_cast<std::size_t>(i)].shape.L / (spec.winding * spec.radius * spec.bL);
    for (Eigen::Index j = 0; j < B.cols(); ++j) B(i, j) = dT * y_[j] * settings_.gains.ki / inverse_mass_[j];
  }
}

}  // namespace cablestiff
