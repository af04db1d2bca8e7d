#pragma once
/// @file mechanism/cascade.hpp
/// The cascade of paper section 3 for any mechanism (docs/mechanisms.md, "The cascade"),
/// continuous in time, on the full state:
///   TCP law, per direction j (loop 2, eq. 30 with the integral part):
///     A_j = x_dj'' + Kp2 e_j + Kd2 e_j' + KI integral(e_j),   e_j = x_dj - x_n,j;
///   the tip force W that gives it on the controller's model of the structure, M modes
///   (m_n, c_n, k_n, Gamma_n) per direction with the TCP deflection w_j = sum_n q_jn =
///   x_n,j - x_j (the cart at the reference), from w_j'' = A_j - x_j'' and M1:
///     W_j = [A_j - x_j'' + sum_n (c_n q_jn' + k_n q_jn + Gamma_n x_j'') / m_n] / sum_n 1/m_n
///   (the lumped beam, M = 1: m (A_j - x_j'') + c w_j' + k w_j + Gamma x_j'');
///   a tension distribution:  A f = W  (TensionDistributor);
///   each cable's inverse filter (eqs. 23 and 34 in one form):
///     s_i r_i (bL phi_id' + kL phi_id) = T_i L_i - kL chi_i - bL chi_i';
///   each drive's inner loop (eqs. 29 and 40):
///     i_i = [I_i (phi_id'' + Kp e_i + Kd e_i') + bM_i phi_i' + tau_C tanh(phi_i'/v_C) + s_i r_i F_i] / kt_i,
///     e_i = phi_id - phi_i,
/// with phi_id'' the exact derivative of the filter along the model's flow. The preload
/// distribution is the paper's: its regulated cable's filter aims at the pre-load, the
/// balance takes that cable's present force, and its drive (loop 1) is computed first,
/// since the others' phi_d'' need its acceleration. The other drives take loop 3's gains.
/// The controller's model is a Mechanism: the lumped beam (M = 1) or as many modes as
/// the plant (docs/mechanisms.md, "Spillover").

#include <type_traits>

#include <Eigen/Core>

#include "cablestiff/compiled.hpp"
#include "cablestiff/jet.hpp"
#include "cablestiff/control/drive_mode.hpp"
#include "cablestiff/control/gains.hpp"
#include "cablestiff/mechanism/tension_distribution.hpp"
#include "cablestiff/trajectory.hpp"

namespace cablestiff {

/// The reference of the tip along each direction: x_d and its first three derivatives
/// (Scalar: double, or a jet for derivatives in them).
template <class Scalar = double>
struct BasicTipReference {
  using Vector = DynamicVector<Scalar>;
  Vector x, dx, ddx, dddx;  ///< [m, m/s, m/s^2, m/s^3], d entries each

  BasicTipReference() = default;
  explicit BasicTipReference(int directions) : x(Vector::Zero(directions)), dx(x), ddx(x), dddx(x) {}

  /// *this = o by copyEntries (the controller's step copies references).
  void assign(const BasicTipReference& o) {
    copyEntries(x, o.x), copyEntries(dx, o.dx), copyEntries(ddx, o.ddx), copyEntries(dddx, o.dddx);
  }

  /// Whether each of the four vectors has d entries.
  bool hasSize(Eigen::Index d) const { return x.size() == d && dx.size() == d && ddx.size() == d && dddx.size() == d; }

  bool operator==(const BasicTipReference& o) const {
    return x == o.x && dx == o.dx && ddx == o.ddx && dddx == o.dddx;
  }
  bool operator!=(const BasicTipReference& o) const { return !(*this == o); }
};
using TipReference = BasicTipReference<double>;

/// A tip reference is a callable that fills a TipReference r (d entries each) at time t:
/// reference(t, r) where x_d and its first three derivatives are continuous, or
/// reference(t, side, r) where some of them jump, giving at such a time the limit from
/// before (Side::left) or after (Side::right); tipReferenceHasSides tells the second kind.
template <class ReferenceFn>
inline constexpr bool tipReferenceHasSides = std::is_invocable_v<const ReferenceFn&, double, Side, TipReference&>;
template <class ReferenceFn>
inline constexpr bool isTipReference =
    std::is_invocable_v<const ReferenceFn&, double, TipReference&> || tipReferenceHasSides<ReferenceFn>;

/// r = reference(t) from `side` (a continuous reference has one value).
template <class ReferenceFn>
void tipReferenceAt(const ReferenceFn& reference, double t, Side side, TipReference& r) {
  static_assert(isTipReference<ReferenceFn>,
                "cablestiff: a tip reference is given as reference(t, TipReference& r) or, where it jumps, "
                "reference(t, Side side, TipReference& r)");
  if constexpr (tipReferenceHasSides<ReferenceFn>)
    reference(t, side, r);
  else
    reference(t, r);
}

struct MechanismCascadeSettings {
  ControlGains gains{};  ///< loop 1: the preload distribution's regulated drive; 2: TCP; 3: every other drive
  TensionMethod method = TensionMethod::preload;
  TensionBounds bounds{};  ///< the window and the pre-load (mean) [N]
};

/// What the cascade computes at one instant.
template <class Scalar = double>
struct BasicMechanismCascadeOutput {
  using Vector = DynamicVector<Scalar>;
  Vector rates;          ///< filter rates (phi_1d'..phi_Nd', e_1..e_d)
  Vector accelerations;  ///< phi_id'' along the model's flow [rad/s^2]
  Vector currents;       ///< i_i [A]; position mode: zero
  Vector wrench;         ///< the tip force the TCP law asks for, w [N]
  Vector targets;        ///< the cable forces the filters aim at, T_i [N]
  bool feasible = false;  ///< false: no tensions within the bounds give `wrench`

  BasicMechanismCascadeOutput() = default;
  BasicMechanismCascadeOutput(int cables, int directions)
      : rates(Vector::Zero(cables + directions)),
        accelerations(Vector::Zero(cables)),
        currents(Vector::Zero(cables)),
        wrench(Vector::Zero(directions)),
        targets(Vector::Zero(cables)) {}
};
using MechanismCascadeOutput = BasicMechanismCascadeOutput<double>;

/// The cascade with its model and workspace: evaluate() allocates nothing and throws
/// nothing. Filter state c = (phi_1d..phi_Nd [rad], integral e_1..e_d [m s]). Scalar:
/// double, or Jet<double, K> for the laws' derivatives in the state, the filters, the
/// reference and the model (along the choices the values make: the distribution's active
/// set, the cable laws' branches).
template <class Scalar = double>
class BasicMechanismCascade {
 public:
  using Vector = DynamicVector<Scalar>;
  using Matrix = DynamicMatrix<Scalar>;
  using Reference = BasicTipReference<Scalar>;
  using Output = BasicMechanismCascadeOutput<Scalar>;

  /// @param model the controller's belief of the mechanism
  /// @throws std::invalid_argument for an invalid model, bad gains, bounds, or a method
  ///         the cable count does not allow.
  BasicMechanismCascade(Mechanism<Scalar> model, const MechanismCascadeSettings& s = {});

  const Mechanism<Scalar>& model() const { return model_; }
  const MechanismCascadeSettings& settings() const { return settings_; }
  int filterSize() const { return layout_.filters(); }

  /// The filter state at the pre-loaded rest (phi_id at the rest angles of the tensions
  /// that the distribution gives a zero wrench, no integral), and those tensions.
  /// @throws InfeasibleTensions if even the rest has no tensions within the bounds.
  Vector restFilter(Vector* tensions = nullptr);

  /// The laws at filter state c, measured state m (as MechanismLayout) and reference r;
  /// the cart is taken at the reference. On an infeasible wrench `out.feasible` is false:
  /// the wrench and the integrals' rates are set, the filters' other rates and the
  /// currents are left as they were. The same as prepare(m, r), then laws(c, out).
  void evaluate(const Eigen::Ref<const Vector>& c, const Eigen::Ref<const Vector>& m,
                                  const Reference& r, Output& out);

  /// What the laws need of the measured state m and the reference r, whatever the filter
  /// state: the cables, the structure matrix, the TCP law's state terms (for a sampled
  /// controller, which evaluates the laws at two filter states of one sample).
  void prepare(const Eigen::Ref<const Vector>& m, const Reference& r);
  /// The laws at filter state c for the prepared state, as evaluate(). Position mode: the
  /// drives are ideal servos (phi_i'' = phi_id''), no currents.
  void laws(const Eigen::Ref<const Vector>& c, Output& out,
                              DriveMode mode = DriveMode::torque);
  /// Position mode with the servos at the command (ServoReading::command): moves the
  /// prepared state's drives to the filter states, each at its angle phi_id and rate
  /// phi_id' (the laws' own at c); the tip and the reference as prepared, so that the
  /// cables' geometry stands and only their forces are evaluated again. The preload
  /// distribution's other targets need the regulated cable's force, so its drive is
  /// placed first.
  /// @return false where the wrench has no tensions within the bounds (`out` as filterRates)
  bool seatServos(const Eigen::Ref<const Vector>& c, Output& out);
  /// The prepared state (seatServos: with the servos at the filter states).
  const Vector& preparedState() const { return m_; }
  /// The filter rates alone at c for the prepared state (the wrench, the distribution, the
  /// targets and the rates of `out`; its currents left as they were).
  /// @return false where the wrench has no tensions within the bounds
  bool filterRates(const Eigen::Ref<const Vector>& c, Output& out);

  /// The slopes of the filter rates in the integrals at the last feasible distribution:
  /// B(i, j) = d phi_id' / d integral(e_j) [rad/s per m s], N x d. At a fixed measured
  /// state and active set the rates are affine in the filter state: slope -kL_i / bL_i
  /// of phi_id' in phi_id, B in the integrals (through the TCP law's KI, the tip force's
  /// 1 / sum_n 1/m_n and the distribution's dT_F / dW = A_F^T (A_F A_F^T)^-1), zero for
  /// the integrals' own rates. Allocates nothing.
  void integralSlopes(Eigen::Ref<Matrix> B);

 private:
  /// Cable i's filter rate, its derivative along the flow and drive i's current (torque
  /// mode), with the target's rate dT [N/s] and the inner loop's gains.
  /// @return the cable force's rate F_i' [N/s] with drive i under that current, or at the
  ///         servo's acceleration (the distribution's rate needs the regulated cable's)
  Scalar driveLaw(int i, const Eigen::Ref<const Vector>& c, Output& out,
                                    const Scalar& dT, const LoopGains& loop, DriveMode mode);
  /// The TCP law's terms of the prepared state and the model's tip acceleration there.
  void stateTerms();
  /// The cables' forces and stateTerms again after the prepared state's drives moved.
  void moveDrives();
  /// Cable i's filter rate phi_id' at phi_id with target T [N] (the inverse filter).
  Scalar filterRate(int i, const Scalar& phid, const Scalar& T) const;
  /// The TCP law's tip force at the integrals of c, and the distribution of it into out.
  bool distributeAt(const Eigen::Ref<const Vector>& c, Output& out);

  /// df_ = d f / dt along the flow for the distribution's last active set: the free
  /// cables solve A_F f_F = w - A_B f_B (f_B the held ones) around the mean,
  ///   f_F = f_m + A_F^T y,  G y = r,  G = A_F A_F^T,  r = w - A_B f_B - A_F f_m,
  /// so G y' = r' - G' y and f_F' = A_F'^T y + A_F^T y'. The preload's regulated cable
  /// (index reg) is held at its present force, whose rate is `regulated_rate`.
  void distributionRate(int reg, const Scalar& regulated_rate);

  Mechanism<Scalar> model_;
  MechanismCascadeSettings settings_;
  MechanismData<Scalar> data_;
  MechanismLayout layout_;
  BasicTensionDistributor<Scalar> distributor_;
  MechanismInput<Scalar> input_;
  Matrix A_, dA_, dAF_, dG_;
  Vector inverse_mass_;  // per direction sum_n 1/m_n of the model [1/kg]
  Vector f_, df_, rhs_, sol_, y_, dy_;
  Vector m_;      // the prepared measured state
  Reference r_;   // and reference
  Matrix tcp_;    // per direction (column): e, e', e'' [m, m/s, m/s^2], flex, flex' [m/s^2, m/s^3]
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic> Hv_;  // column i: cable i's world Hessian times the tip's velocity [1/s]
  Vector3<Scalar> tip_acc_;
};

using MechanismCascade = BasicMechanismCascade<double>;

}  // namespace cablestiff

#include "cablestiff/mechanism/cascade-inl.hpp"

#ifdef CABLESTIFF_COMPILED
namespace cablestiff {
extern template class BasicMechanismCascade<double>;
extern template class BasicMechanismCascade<Jet<double, 16>>;  // the jets of loops of up to 16 states (LoopJet)
}  // namespace cablestiff
#endif
