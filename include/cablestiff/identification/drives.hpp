#pragma once
/// @file identification/drives.hpp
/// Cable (paper 2.1.2, eq. 9) and drive (2.1.3, eq. 10) identification by linear least
/// squares from the sweep-cosine records: the measured positions are low-pass filtered
/// without phase (filtfilt) and differentiated, the equations of motion are written as
/// rows linear in the unknowns, and the offsets a stand does not know (encoder zeros,
/// unstretched cable lengths) are extra unknowns. Uncertainty: a moving-block bootstrap
/// (residuals of filtered data are correlated, so plain least-squares errors are too small).
/// The definitions are in identification/drives-inl.hpp (compiled.hpp).

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cablestiff/compiled.hpp"
#include "cablestiff/identification/records.hpp"
#include "cablestiff/parameters.hpp"

namespace cablestiff {

/// Settings of the regressions.
struct RegressionOptions {
  double cutoff = 10.0;   ///< zero-phase low-pass cut-off [Hz], applied to every signal alike
  int filter_order = 4;
  double trim = 0.5;      ///< seconds dropped at each end of a record (filter edges)
  double block = 0.5;     ///< bootstrap block length [s], longer than the residuals' correlation
  int replicates = 500;   ///< bootstrap replicates
  /// Simulation-extrapolation (SIMEX) of the bias that the x_n sensor's noise causes
  /// (errors in the regressors: the estimates shrink by a share that grows with the noise
  /// variance): the record's noise level is estimated from its content above
  /// `noise_band` Hz, the identification is repeated with that much and twice that much
  /// noise added, and the estimates are extrapolated quadratically to zero noise. The
  /// bootstrap interval moves with its estimate.
  bool correct_noise_bias = true;
  double noise_band = 100.0;  ///< [Hz]; above the sweep's content
  int simex_replicates = 4;   ///< noisy copies per added level
  unsigned seed = 7;
  /// Coulomb friction per drive as two more unknowns tauC1, tauC2 [N m], in eq. 10 as
  /// tau_C tanh(phi' / coulomb_velocity). The records separate it from the viscous
  /// damping only where the drives move faster than coulomb_velocity; where they do not,
  /// identifyCableAndDrives says so (detail::maxCoulombInflation).
  bool coulomb = false;
  double coulomb_velocity = 0.01;  ///< [rad/s]
};

/// One estimated unknown.
struct Estimate {
  std::string name;
  double value;
  double ls_std_error;    ///< plain least squares (white-residual assumption)
  double ci_low, ci_high; ///< 95 % bootstrap percentile interval
  double noise_bias = 0;  ///< the SIMEX correction added to the plain estimate (0: none)
  /// Variance inflation 1 / (1 - R^2), R^2 the share of this unknown's column that the
  /// others explain: 1 for a column orthogonal to the rest; its standard error grows
  /// with its square root.
  double inflation = 1;
};

/// A solved regression y = A theta.
struct Regression {
  std::vector<Estimate> unknowns;
  double residual_rms;    ///< of y - A theta
  double y_rms;           ///< of y
  double condition;       ///< of A with unit-norm columns
  long rows;
  const Estimate& operator[](const std::string& name) const {
    for (const Estimate& e : unknowns)
      if (e.name == name) return e;
    throw std::out_of_range("cablestiff: regression has no unknown '" + name + "'");
  }
};

namespace detail {

/// The largest condition number of the column-scaled regression that solveRegression
/// accepts: beyond it the normal equations' smallest eigenvalue (cond^-2 of the largest)
/// is within about 50 round-off units, so the unknowns and their covariance are noise.
/// The joint regression of the paper stand's records has 293 (its tip equation alone 1.1e4,
/// docs/identification.md).
constexpr double maxRegressionCondition = 1e7;

/// The largest variance inflation of a Coulomb friction unknown that identifyCableAndDrives
/// accepts: beyond it the records explain 99 % of its column by the others (the viscous
/// damping above all, which tau_C tanh(phi' / v_C) resembles where |phi'| < v_C), so its
/// estimate trades against theirs. The paper stand's sweeps give about 5
/// (docs/identification.md, "Under model mismatch").
constexpr double maxCoulombInflation = 100;

}  // namespace detail

/// Least squares with column scaling and a moving-block bootstrap over the rows (blocks
/// of `block_rows` consecutive rows drawn with replacement).
/// @throws std::invalid_argument for inconsistent sizes, too few rows, non-finite entries
///   (the first named), a zero column, a condition number of the scaled columns above
///   detail::maxRegressionCondition, a bootstrap replicate whose blocks do not
///   determine the unknowns (blocks too long for the record), or estimates out of the
///   range of double.
CABLESTIFF_INLINE Regression solveRegression(const Eigen::MatrixXd& A, const Eigen::VectorXd& y,
                                             const std::vector<std::string>& names, long block_rows,
                                             int replicates, unsigned seed);

/// A record filtered and differentiated: positions, velocities, accelerations.
struct ProcessedRecord {
  double dt;
  long first, last;  ///< rows used: [first, last)
  std::vector<double> x, dx, xn, dxn, ddxn, phi1, dphi1, ddphi1, phi2, dphi2, ddphi2;
  std::vector<double> i1, i2;  ///< filtered like the positions, so that no regressor lags another
  /// With RegressionOptions::coulomb: tanh(phi_i' / v_C) from the velocity below
  /// noise_band, then filtered like the rest (the law is not linear, so it must be formed
  /// before the low-pass that the equations' other terms pass through).
  std::vector<double> coulomb1, coulomb2;
};

/// `p` with the tip position x_n (same length and step) filtered and differentiated
/// (SIMEX changes only the tip's record, the rest is not filtered again).
CABLESTIFF_INLINE ProcessedRecord withTip(ProcessedRecord p, const std::vector<double>& x_n,
                                          const RegressionOptions& o);

/// `r` filtered and differentiated for the regression (and, with RegressionOptions::coulomb,
/// the friction's law formed).
/// @throws std::invalid_argument for unequal columns, time that does not increase
///   uniformly, a trim that leaves fewer than 100 rows, a non-finite sample, or (with
///   RegressionOptions::coulomb) a noise_band outside (cutoff, Nyquist frequency).
CABLESTIFF_INLINE ProcessedRecord processRecord(const DriveSweepRecord& r, const RegressionOptions& o);

/// Result of the cable and drive identification.
struct CableDriveIdentification {
  /// kL, bL, the offset forces kL*c1, kL*c2 (c_i: the stretch the model's zero misses,
  /// from encoder zeros and unstretched lengths), I1, bM1, kt1, I2, bM2, kt2, and with
  /// RegressionOptions::coulomb tauC1, tauC2.
  Regression regression;
  Parameters<double> parameters;  ///< `known` with the identified values
  std::array<double, 2> x_n_noise{};  ///< the records' estimated x_n noise [m] (with the SIMEX correction)
  std::array<double, 2> coulomb{};    ///< tauC1, tauC2 [N m] with RegressionOptions::coulomb (else 0)
};

/// Identifies the cable (eq. 9) and both drives (eq. 10) in one regression over both
/// records: per sample, the tip equation (9) and both drive equations (10), the latter
/// divided by r_i so that every row is a force [N]. With the offsets written out, the
/// drives' static balance kt_i i_i = -/+ F_i r_i fixes the offset forces, which the tip
/// equation alone barely separates from kL (they differ there only by the geometry's
/// small variation). `known` supplies the beam (m, k, b: section 2.1.1) and the geometry;
/// its cable and drive values are not used.
/// @throws std::invalid_argument for invalid `known` parameters or options, a record that
///   processRecord rejects, a row whose tip position puts a cable out of its geometry
///   (record and row named), a regression the records do not determine, or (with
///   RegressionOptions::coulomb) a Coulomb friction they do not separate from the rest.
CABLESTIFF_INLINE CableDriveIdentification identifyCableAndDrives(const Parameters<double>& known,
                                                                  const DriveSweepRecord& sweep1,
                                                                  const DriveSweepRecord& sweep2,
                                                                  const RegressionOptions& o = {});

}  // namespace cablestiff

#ifndef CABLESTIFF_COMPILED
#include "cablestiff/identification/drives-inl.hpp"
#endif
