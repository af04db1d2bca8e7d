#pragma once
/// @file analysis/workspace.hpp
/// Wrench-feasible workspace and stiffness maps of a mechanism (docs/mechanisms.md,
/// "Workspace"). At a pose, with the cart at x and the tip deflected by w (d entries each),
/// the cables hold the tip still against an external tip force F if tensions f within
/// [F_min, F_max] exist with
///   A(P) f = K_s w - F,   K_s = diag_j (sum_n 1/k_n)^-1   (M1 and M3 at rest),
/// A(P) the structure matrix at the tip's position P = tip_rest + sum_j axis_j (x_j + w_j).
/// The forces that can be held form a convex set, so a set's corners decide for its
/// convex hull (forceBox: the corners of a box). The distribution is the exact one
/// (TensionMethod::improved): "infeasible" means that no tensions exist. There, also the
/// tip's static stiffness (statics.hpp) with the tensions that hold it free of external
/// force, and the least stiffness over directions: the smallest eigenvalue of its
/// symmetric part. Eigen only.

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "cablestiff/mechanism/statics.hpp"
#include "cablestiff/mechanism/tension_distribution.hpp"
#include "cablestiff/series.hpp"

namespace cablestiff {

/// The least stiffness of a tip stiffness matrix K [N/m] over directions: the smallest
/// eigenvalue of its symmetric part (K is not symmetric in general).
inline double leastStiffness(const Eigen::MatrixXd& K) {
  const Eigen::MatrixXd symmetric = 0.5 * (K + K.transpose());
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(symmetric, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

/// Where the cart and the tip are: x_j and w_j [m], d entries each.
struct WorkspacePose {
  Eigen::VectorXd cart;
  Eigen::VectorXd deflection;
};

/// What the cables can do at one pose.
struct WorkspacePoint {
  WorkspacePose pose;
  bool reachable = false;  ///< every cable's geometry exists there
  bool feasible = false;   ///< tensions within the bounds hold the tip against every force
  double tension_min = NAN, tension_max = NAN;  ///< over the forces' distributions [N] (feasible points)
  Eigen::VectorXd holding;          ///< the tensions that hold the tip free of external force [N] (empty: none)
  Eigen::VectorXd holding_state;    ///< the mechanism's state at rest there with them (MechanismLayout)
  double least_stiffness = NAN;     ///< smallest eigenvalue of (K + K^T) / 2 with `holding` [N/m]
};

/// The 2^d corners of the box of tip forces |F_j| <= half_width_j [N].
inline std::vector<Eigen::VectorXd> forceBox(const Eigen::VectorXd& half_width) {
  const int d = static_cast<int>(half_width.size());
  for (int j = 0; j < d; ++j)
    if (!(half_width[j] >= 0) || !std::isfinite(half_width[j])) {
      std::ostringstream os;
      os << "cablestiff: workspace: the force box's half width " << j + 1 << " must be >= 0 and finite, got "
         << half_width[j];
      throw std::invalid_argument(os.str());
    }
  std::vector<Eigen::VectorXd> corners;
  for (int c = 0; c < (1 << d); ++c) {
    Eigen::VectorXd F(d);
    for (int j = 0; j < d; ++j) F[j] = (c >> j & 1) ? half_width[j] : -half_width[j];
    corners.push_back(F);
  }
  return corners;
}

/// Every combination of the listed carts and deflections (per direction; an empty list
/// is {0}), the first direction's cart slowest, then the other carts, then the
/// deflections.
/// @throws std::invalid_argument for more lists than the mechanism's directions or a
///         non-finite value.
inline std::vector<WorkspacePose> workspaceGrid(const Mechanism<double>& m, const std::vector<std::vector<double>>& cart,
                                                const std::vector<std::vector<double>>& deflection) {
  const int d = m.directionCount();
  std::vector<std::vector<double>> axes;
  for (const auto* lists : {&cart, &deflection}) {
    if (static_cast<int>(lists->size()) > d) {
      std::ostringstream os;
      os << "cablestiff: workspace grid: " << lists->size() << " lists of values for a mechanism of " << d
         << " direction(s)";
      throw std::invalid_argument(os.str());
    }
    for (int j = 0; j < d; ++j) {
      const bool given = j < static_cast<int>(lists->size()) && !(*lists)[static_cast<std::size_t>(j)].empty();
      axes.push_back(given ? (*lists)[static_cast<std::size_t>(j)] : std::vector<double>{0.0});
      for (double v : axes.back())
        if (!std::isfinite(v)) throw std::invalid_argument("cablestiff: workspace grid: a value is not finite");
    }
  }
  std::vector<WorkspacePose> poses;
  std::vector<std::size_t> at(axes.size(), 0);
  while (true) {
    WorkspacePose p{Eigen::VectorXd(d), Eigen::VectorXd(d)};
    for (int j = 0; j < d; ++j) {
      p.cart[j] = axes[static_cast<std::size_t>(j)][at[static_cast<std::size_t>(j)]];
      p.deflection[j] = axes[static_cast<std::size_t>(d + j)][at[static_cast<std::size_t>(d + j)]];
    }
    poses.push_back(p);
    std::size_t k = axes.size();  // the last list turns fastest
    while (k > 0 && ++at[k - 1] == axes[k - 1].size()) at[--k] = 0;
    if (k == 0) return poses;
  }
}

/// The workspace at each pose for the tip forces `forces` (d entries each, [N]) within
/// `bounds` (the holding tensions by Pott's improved closed form around bounds.mean, or,
/// where it finds none, the exact search's closest to the mean).
/// @throws std::invalid_argument for an invalid mechanism, bounds or pose/force sizes,
///         non-finite entries, or no forces.
inline std::vector<WorkspacePoint> wrenchFeasibleWorkspace(const Mechanism<double>& m,
                                                           const std::vector<WorkspacePose>& poses,
                                                           const std::vector<Eigen::VectorXd>& forces,
                                                           const TensionBounds& bounds) {
  MechanismData<double> data(m);
  const MechanismLayout& l = data.layout;
  const int N = l.cables, d = l.directions;
  TensionDistributor distributor(N, d, TensionMethod::improved, bounds);
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument("cablestiff: workspace of '" + m.name + "': " + what);
  };
  if (forces.empty()) fail("no tip forces given (forceBox gives a box's corners)");
  for (std::size_t k = 0; k < forces.size(); ++k)
    if (forces[k].size() != d || !forces[k].allFinite())
      fail("tip force " + std::to_string(k + 1) + " must have " + std::to_string(d) + " finite entries");
  // The structure's static stiffness per direction, K_s = (sum_n 1/k_n)^-1 [N/m], and how
  // a static deflection spreads over the modes: q_n = w (1/k_n) / (sum 1/k_m).
  Eigen::VectorXd Ks(d);
  for (int j = 0; j < d; ++j) Ks[j] = structureStiffness(m, j);
  Eigen::VectorXd state = Eigen::VectorXd::Zero(l.states()), f(N), tensions(N);
  Eigen::MatrixXd A(d, N);
  MechanismInput<double> input(m);
  std::vector<WorkspacePoint> out;
  for (std::size_t p = 0; p < poses.size(); ++p) {
    const WorkspacePose& pose = poses[p];
    if (pose.cart.size() != d || pose.deflection.size() != d || !pose.cart.allFinite() ||
        !pose.deflection.allFinite())
      fail("pose " + std::to_string(p + 1) + " must have " + std::to_string(d) + " finite cart and deflection entries");
    WorkspacePoint point;
    point.pose = pose;
    state.setZero();
    for (int j = 0; j < d; ++j)
      for (int n = 0; n < l.modes; ++n)
        state[l.mode(j, n)] = pose.deflection[j] * Ks[j] / m.directions[static_cast<std::size_t>(j)].modes[static_cast<std::size_t>(n)].stiffness;
    input.cart = pose.cart;
    try {
      computeCables(m, data, state, input);
    } catch (const std::domain_error&) {
      out.push_back(point);  // no cable geometry there
      continue;
    }
    point.reachable = true;
    structureMatrix(m, data, A);
    const Eigen::VectorXd held = Ks.cwiseProduct(pose.deflection);
    point.feasible = true;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Eigen::VectorXd& F : forces) {
      if (!distributor.distribute(A, held - F, f)) {
        point.feasible = false;
        break;
      }
      lo = std::min(lo, f.minCoeff()), hi = std::max(hi, f.maxCoeff());
    }
    if (point.feasible) point.tension_min = lo, point.tension_max = hi;
    if (distributor.distribute(A, held, tensions)) {
      point.holding = tensions;
      // The drive angles that give these tensions at rest: xi_i = F_i L_i / kL_i = chi_i + s_i r_i phi_i (M4).
      for (int i = 0; i < N; ++i) {
        const auto& spec = m.cables[static_cast<std::size_t>(i)];
        const auto& c = data.cables[static_cast<std::size_t>(i)];
        state[l.drive(i)] = (tensions[i] * c.shape.L / spec.kL - c.chi) / (spec.winding * spec.radius);
      }
      computeCables(m, data, state, input);
      point.holding_state = state;
      point.least_stiffness = leastStiffness(tipStiffness(m, data).total());
    }
    out.push_back(point);
  }
  return out;
}

/// The workspace as a table, a row per pose: "cart <dir> [m]" and "deflection <dir> [m]"
/// per direction, "reachable [-]", "feasible [-]" (1 or 0), "tension min [N]", "tension
/// max [N]", "least stiffness [N/m]" (NaN where not found).
inline Series workspaceSeries(const Mechanism<double>& m, const std::vector<WorkspacePoint>& points) {
  const int d = m.directionCount();
  std::vector<std::vector<double>> cart(static_cast<std::size_t>(d)), deflection(cart);
  std::vector<double> reachable, feasible, lo, hi, stiffness;
  for (const WorkspacePoint& p : points) {
    for (int j = 0; j < d; ++j) {
      cart[static_cast<std::size_t>(j)].push_back(p.pose.cart[j]);
      deflection[static_cast<std::size_t>(j)].push_back(p.pose.deflection[j]);
    }
    reachable.push_back(p.reachable), feasible.push_back(p.feasible);
    lo.push_back(p.tension_min), hi.push_back(p.tension_max), stiffness.push_back(p.least_stiffness);
  }
  Series t;
  for (int j = 0; j < d; ++j) t.add("cart " + m.directions[static_cast<std::size_t>(j)].name + " [m]", cart[static_cast<std::size_t>(j)]);
  for (int j = 0; j < d; ++j)
    t.add("deflection " + m.directions[static_cast<std::size_t>(j)].name + " [m]", deflection[static_cast<std::size_t>(j)]);
  t.add("reachable [-]", reachable).add("feasible [-]", feasible).add("tension min [N]", lo);
  t.add("tension max [N]", hi).add("least stiffness [N/m]", stiffness);
  return t;
}

}  // namespace cablestiff
