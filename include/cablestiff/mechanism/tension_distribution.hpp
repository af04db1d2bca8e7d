#pragma once
/// @file mechanism/tension_distribution.hpp
/// Tension distributions (docs/mechanisms.md, "Tension distribution"): the N cable
/// tensions f that give the tip a desired force w (d entries), A f = w, where column i of
/// the structure matrix A is the tip force per newton of tension in cable i (M3). Three
/// methods:
///   preload        the paper's: N = d + 1, one cable held (at `mean`, or at what
///                  setRegulatedTension() gives), the others from the balance (a
///                  square system);
///   closedForm     Pott's closed form around the mean tension (Pott, Bruckmann and
///                  Mikelsons 2009): f = f_m + A^+ (w - A f_m), A^+ = A^T (A A^T)^-1;
///   improved       Pott's improved closed form (2013): a cable that leaves
///                  [min, max] is fixed at the bound it crosses worst and the rest
///                  solved again, while more than d cables remain free; where that
///                  finds nothing, an exact search (every set of cables at their
///                  bounds, 3^N small solves) decides, so that "infeasible" is only
///                  reported where no tensions within the bounds exist.
/// A distributor holds its workspace: after construction, distribute() allocates
/// nothing and throws nothing (the controller's real-time step); tensionsFor() is the
/// throwing form for analysis.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "cablestiff/compiled.hpp"
#include "cablestiff/jet.hpp"
#include "cablestiff/mechanism/dynamics.hpp"

namespace cablestiff {

enum class TensionMethod { preload, closedForm, improved };

/// The tension window and the tension the distributions centre on [N].
struct TensionBounds {
  double min = 10;    ///< F_min [N]
  double max = 100;   ///< F_max [N]
  double mean = 30;   ///< f_m: the pre-load, the closed forms' centre [N]
  int regulated = -1;  ///< preload: the cable held at `mean` (0-based); -1: the last
};

/// No tensions within the bounds give the wrench: what, where and between which bounds.
class InfeasibleTensions : public std::runtime_error {
 public:
  InfeasibleTensions(const std::string& what, Eigen::VectorXd wrench, TensionBounds bounds)
      : std::runtime_error(what), wrench_(std::move(wrench)), bounds_(bounds) {}
  const Eigen::VectorXd& wrench() const { return wrench_; }  ///< [N]
  const TensionBounds& bounds() const { return bounds_; }

 private:
  Eigen::VectorXd wrench_;
  TensionBounds bounds_;
};

/// The error for a wrench w [N] that no tensions within `bounds` give: "no cable tensions
/// within [min, max] N give the tip force (w_1, ...) N".
inline InfeasibleTensions infeasibleTensions(const Eigen::VectorXd& w, const TensionBounds& bounds) {
  std::ostringstream os;
  os << "cablestiff: no cable tensions within [" << bounds.min << ", " << bounds.max << "] N give the tip force (";
  for (Eigen::Index j = 0; j < w.size(); ++j) os << (j ? ", " : "") << w[j];
  os << ") N";
  return InfeasibleTensions(os.str(), w, bounds);
}

/// The cascade could not distribute the tip force it asked for, at time t.
class InfeasibleTensionsAt : public InfeasibleTensions {
 public:
  InfeasibleTensionsAt(double t, const InfeasibleTensions& e)
      : InfeasibleTensions(message(t, e), e.wrench(), e.bounds()), t_(t) {}
  double time() const { return t_; }  ///< [s]

 private:
  static std::string message(double t, const InfeasibleTensions& e) {
    std::ostringstream os;
    os << e.what() << " at t = " << t << " s";
    return os.str();
  }
  double t_;
};

/// The structure matrix A (d x N) at the state `data` was last evaluated at:
/// A_ji = -g_i . e_j (M3).
template <class Scalar>
void structureMatrix(const Mechanism<Scalar>& m, const MechanismData<Scalar>& data,
                     Eigen::Ref<DynamicMatrix<detail::NonDeduced<Scalar>>> A) {
  for (int i = 0; i < data.layout.cables; ++i)
    for (int j = 0; j < data.layout.directions; ++j)
      A(j, i) = -data.cables[static_cast<std::size_t>(i)].pull.dot(m.directions[static_cast<std::size_t>(j)].axis);
}

namespace detail {
/// G = A_k B_k^T for the first k columns of A and B (d x N each), each entry summed over
/// the columns in order: the Gram products of the distributions, without the dispatch a
/// dynamic-size product costs at these sizes (d <= 3, N a few).
template <class Scalar>
void gramProduct(const DynamicMatrix<Scalar>& A, const DynamicMatrix<Scalar>& B, int k, DynamicMatrix<Scalar>& G) {
  for (Eigen::Index b = 0; b < G.cols(); ++b)
    for (Eigen::Index a = 0; a < G.rows(); ++a) {
      Scalar s(0);
      for (int c = 0; c < k; ++c) s += A(a, c) * B(b, c);
      G(a, b) = s;
    }
}
}  // namespace detail

/// The Cholesky factor G = L L^T of a distribution's Gram matrix G = A_F A_F^T (d x d,
/// symmetric positive definite where A_F has full rank; its lower triangle is read), as
/// plain loops with the reciprocals of L's diagonal kept: each solve multiplies where a
/// triangular solve divides, and neither pays a dynamic-size decomposition's dispatch at
/// d <= 3 (the controller's step solves with one factor up to five times). No allocation
/// after construction for its size.
template <class Scalar>
class GramFactor {
 public:
  using Matrix = DynamicMatrix<Scalar>;
  using Vector = DynamicVector<Scalar>;
  explicit GramFactor(int d = 0) : L_(Matrix::Zero(d, d)), inv_diag_(Vector::Zero(d)) {}
  /// Factorises the d x d matrix G. @return false where a pivot is not > 0 (G not
  /// positive definite, or not a number); an infinite pivot passes, its reciprocal 0 (the
  /// distributor checks its answer's finiteness and balance).
  bool compute(const Eigen::Ref<const Matrix>& G) {
    using std::sqrt;
    const Eigen::Index n = L_.rows();
    eigen_assert(G.rows() == n && G.cols() == n);
    for (Eigen::Index j = 0; j < n; ++j) {
      Scalar p = G(j, j);
      for (Eigen::Index k = 0; k < j; ++k) p -= L_(j, k) * L_(j, k);
      if (!(value(p) > 0.0)) return false;
      L_(j, j) = sqrt(p);
      inv_diag_[j] = Scalar(1) / L_(j, j);
      for (Eigen::Index i = j + 1; i < n; ++i) {
        Scalar s = G(i, j);
        for (Eigen::Index k = 0; k < j; ++k) s -= L_(i, k) * L_(j, k);
        L_(i, j) = s * inv_diag_[j];
      }
    }
    return true;
  }
  /// y = G^-1 y: the forward and the back substitution, column by column.
  void solveInPlace(Vector& y) const {
    const Eigen::Index n = y.size();
    eigen_assert(n == L_.rows());
    for (Eigen::Index i = 0; i < n; ++i) {
      y[i] *= inv_diag_[i];
      for (Eigen::Index r = i + 1; r < n; ++r) y[r] -= L_(r, i) * y[i];
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      y[i] *= inv_diag_[i];
      for (Eigen::Index r = 0; r < i; ++r) y[r] -= L_(i, r) * y[i];
    }
  }
 private:
  Matrix L_;
  Vector inv_diag_;
};

/// Distributes wrenches over N cables for d directions with one method and window. The
/// structure matrix, the wrench and the tensions are Scalars: double, or Jet<double, K>
/// for their derivatives, which follow the choices the values make (the active set); the
/// window [N] and the balance check's tolerance are double's.
template <class Scalar = double>
class BasicTensionDistributor {
 public:
  using Matrix = DynamicMatrix<Scalar>;
  using Vector = DynamicVector<Scalar>;

  /// @throws std::invalid_argument for d < 1, N < d + 1 (N = d + 1 for preload), bounds
  ///         not finite with 0 <= min < max and mean inside, or a regulated cable out of range.
  BasicTensionDistributor(int cables, int directions, TensionMethod method, TensionBounds bounds = {});

  int cables() const { return N_; }
  int directions() const { return d_; }
  TensionMethod method() const { return method_; }
  const TensionBounds& bounds() const { return bounds_; }

  /// preload: the regulated cable's tension in the balance [N] (default `mean`; a
  /// controller sets its cable's present force, as the paper's eq. 34 does).
  void setRegulatedTension(const Scalar& T) { held_ = T; }

  /// How the last successful distribute() ended, per cable: 0 free (solved), -1 at
  /// F_min, +1 at F_max or (preload) the regulated cable. The answer is the closed form
  /// on the free cables with the others held: its time derivative follows from this set.
  const Eigen::VectorXi& activeSet() const { return active_; }

  /// Tensions f (N) with A f = w within the bounds, for A (d x N) and w (d) [N].
  /// @return false, f untouched, where the method finds none. No allocation, no throw.
  bool distribute(const Eigen::Ref<const Matrix>& A,
                                    const Eigen::Ref<const Vector>& w, Eigen::Ref<Vector> f);

  /// The Cholesky factor of G = A_F A_F^T for the free cables of the last successful
  /// distribute() (activeSet() == 0) at A (d x N), for a caller that needs the
  /// distribution's derivatives; freeCables() then lists those cables, in order. The
  /// factor distribute() computed is reused where A and the free cables are its own.
  /// No allocation, no throw.
  const GramFactor<Scalar>& activeGram(const Eigen::Ref<const Matrix>& A);
  /// The free cables of the last activeGram(): their number, in the first entries of
  /// freeCables() their indices and in the first columns of freeColumns() theirs of A.
  int freeCount() const { return gram_k_; }
  const Eigen::VectorXi& freeCables() const { return gram_free_; }
  const Matrix& freeColumns() const { return AF_; }

  /// distribute(), throwing where it finds nothing.
  /// @throws InfeasibleTensions naming the wrench and the bounds.
  Vector tensionsFor(const Eigen::Ref<const Matrix>& A,
                                                const Eigen::Ref<const Vector>& w);

 private:
  // state_[i]: 0 free, -1 at min, +1 at max (preload: +1 means held at held_).
  Scalar fixedValue(int i, bool held) const {
    if (held) return held_;
    return Scalar(state_[i] < 0 ? bounds_.min : bounds_.max);
  }

  /// The answer in trial_ with its set in state_, if found, to f and active_.
  bool finish(bool found, Eigen::Ref<Vector> f);
  bool inside(const Eigen::Ref<const Vector>& f) const;

  /// Solves A f = w with the cables of state_ != 0 fixed and the free ones
  /// f_F = mean + A_F^T (A_F A_F^T)^-1 (w - A_fixed f_fixed - A_F mean); false where fewer
  /// than d cables are free or A_F A_F^T is singular.
  bool solveWith(const Eigen::Ref<const Matrix>& A,
                                   const Eigen::Ref<const Vector>& w, Eigen::Ref<Vector> f,
                                   bool held);

  /// G = A_F A_F^T of the first k columns of AF_ (the cables free_ lists) factorised into
  /// gram_, unless gram_ already holds it for these cables and this A.
  /// @return whether G is positive definite
  bool factorise(const Eigen::Ref<const Matrix>& A, int k);

  /// Pott's improved closed form; the answer in trial_, its set in state_.
  bool improved(const Eigen::Ref<const Matrix>& A,
                                  const Eigen::Ref<const Vector>& w);

  /// The tensions closest to the mean (2-norm) among every choice of cables at their
  /// bounds whose free cables' solution stays within them: the minimiser of the convex
  /// problem lies on one such face, so none found means none exists.
  bool exact(const Eigen::Ref<const Matrix>& A,
                               const Eigen::Ref<const Vector>& w);

  int N_, d_;
  TensionMethod method_;
  TensionBounds bounds_;
  Scalar held_ = Scalar(0);
  Eigen::VectorXi free_, state_, best_state_, active_;
  Matrix AF_, G_;
  Vector fF_, r_, y_, best_, trial_;
  GramFactor<Scalar> gram_;
  // What gram_ factorises: the A and the free cables it was computed for (gram_k_ < 0: none).
  Matrix gram_A_;
  Eigen::VectorXi gram_free_;
  int gram_k_ = -1;
  bool gram_ok_ = false;
};

using TensionDistributor = BasicTensionDistributor<double>;

}  // namespace cablestiff

#include "cablestiff/mechanism/tension_distribution-inl.hpp"

#ifdef CABLESTIFF_COMPILED
namespace cablestiff {
extern template class BasicTensionDistributor<double>;
extern template class BasicTensionDistributor<Jet<double, 16>>;  // the jets of loops of up to 16 states (LoopJet)
}  // namespace cablestiff
#endif
