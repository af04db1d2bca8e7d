#pragma once
/// @file identification/drives-inl.hpp
/// The definitions of identification/drives.hpp: included by that header for header-only
/// use, compiled once into cablestiff::compiled otherwise (compiled.hpp).

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "cablestiff/cable.hpp"
#include "cablestiff/identification/drives.hpp"
#include "cablestiff/identification/signal.hpp"

namespace cablestiff {

namespace detail {

/// The columns' Euclidean norms, without overflow for large entries (stableNorm).
/// @throws std::invalid_argument naming a column that is zero.
inline Eigen::VectorXd columnScale(const Eigen::MatrixXd& A,
                                   const std::vector<std::string>& names) {
  Eigen::VectorXd scale(A.cols());
  for (long j = 0; j < A.cols(); ++j) {
    scale[j] = A.col(j).stableNorm();
    if (!(scale[j] > 0))
      throw std::invalid_argument("cablestiff: regression column '" + names[j] +
                                  "' is zero: the record does not excite it");
  }
  return scale;
}

/// Least squares y = A theta solved in unit-norm columns (A = As diag(scale)).
inline Eigen::VectorXd scaledSolve(const Eigen::MatrixXd& A, const Eigen::VectorXd& y,
                                   const Eigen::VectorXd& scale) {
  return (A * scale.cwiseInverse().asDiagonal())
      .colPivHouseholderQr()
      .solve(y)
      .cwiseQuotient(scale);
}

/// @throws std::invalid_argument naming the first estimate whose value or interval is
///   not finite (records with values near the range of double).
inline void requireFiniteEstimates(const Regression& r) {
  for (const Estimate& e : r.unknowns)
    if (!std::isfinite(e.value) || !std::isfinite(e.ls_std_error) || !std::isfinite(e.ci_low) ||
        !std::isfinite(e.ci_high)) {
      std::ostringstream os;
      os << "cablestiff: regression estimate '" << e.name << "' is out of range: " << e.value
         << " (standard error " << e.ls_std_error << ", interval [" << e.ci_low << ", " << e.ci_high
         << "])";
      throw std::invalid_argument(os.str());
    }
}

[[noreturn]] inline void badDriveRecord(const std::string& what) {
  throw std::invalid_argument("cablestiff: drive record: " + what);
}

/// The unknowns of the joint regression, in its columns' order.
inline std::vector<std::string> cableDriveUnknowns(const RegressionOptions& o) {
  std::vector<std::string> names = {"kL", "bL", "kL*c1", "kL*c2", "I1", "bM1", "kt1", "I2", "bM2", "kt2"};
  if (o.coulomb) names.insert(names.end(), {"tauC1", "tauC2"});
  return names;
}

/// The joint regression of both records (see identifyCableAndDrives).
inline std::pair<Eigen::MatrixXd, Eigen::VectorXd> cableDriveRegression(const Parameters<double>& known,
                                                                        const ProcessedRecord (&rec)[2],
                                                                        const RegressionOptions& o) {
  long samples = 0;
  for (const auto& r : rec) samples += r.last - r.first;
  // Unknowns: kL, bL, kL*c1, kL*c2, I1, bM1, kt1, I2, bM2, kt2 (, tauC1, tauC2).
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * samples, o.coulomb ? 12 : 10);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(3 * samples);
  long k = 0;
  for (int j = 0; j < 2; ++j) {
    const ProcessedRecord& r = rec[j];
    for (long i = r.first; i < r.last; ++i, k += 3) {
      CableState<double> c1, c2;
      try {
        c1 = cableState(known, Cable::left, r.xn[i], r.dxn[i], r.phi1[i], r.dphi1[i]);
        c2 = cableState(known, Cable::right, r.xn[i], r.dxn[i], r.phi2[i], r.dphi2[i]);
      } catch (const std::domain_error& e) {  // the tip at or beyond a drive
        badDriveRecord("record " + std::to_string(j + 1) + ", row " + std::to_string(i) + ": " +
                       detail::withoutPrefix(e));
      }
      const double g1 = c1.cos_a / c1.L, g2 = c2.cos_a / c2.L;
      // Eq. 9: m xn'' + b (xn' - x') + k (xn - x) = F2 cos a2 - F1 cos a1, F_i = (kL (xi_i + c_i) + bL xi_i') / L_i.
      y[k] = known.m * r.ddxn[i] + known.b * (r.dxn[i] - r.dx[i]) + known.k * (r.xn[i] - r.x[i]);
      A.row(k).head<4>() << c2.xi * g2 - c1.xi * g1, c2.dxi * g2 - c1.dxi * g1, -g1, g2;
      // Eq. 10 / r1: (I1 phi1'' + bM1 phi1' - kt1 i1) / r1 + F1 = 0.
      A.row(k + 1).head<3>() << c1.xi / c1.L, c1.dxi / c1.L, 1 / c1.L;
      A.row(k + 1).segment<3>(4) << r.ddphi1[i] / known.r1, r.dphi1[i] / known.r1, -r.i1[i] / known.r1;
      // Eq. 10 / r2: (I2 phi2'' + bM2 phi2' - kt2 i2) / r2 - F2 = 0.
      A.row(k + 2).head<2>() << -c2.xi / c2.L, -c2.dxi / c2.L;
      A(k + 2, 3) = -1 / c2.L;
      A.row(k + 2).segment<3>(7) << r.ddphi2[i] / known.r2, r.dphi2[i] / known.r2, -r.i2[i] / known.r2;
      if (o.coulomb) {  // + tau_Ci tanh(phi_i' / v_C) / r_i in eq. 10 / r_i
        A(k + 1, 10) = r.coulomb1[i] / known.r1;
        A(k + 2, 11) = r.coulomb2[i] / known.r2;
      }
      if (!A.middleRows(k, 3).allFinite() || !y.segment(k, 3).allFinite())
        badDriveRecord("record " + std::to_string(j + 1) + ", row " + std::to_string(i) +
                       ": the filtered samples overflow the model's equations");
    }
  }
  return {std::move(A), std::move(y)};
}

/// Standard deviation of white noise on x from its content above `band` Hz: the residual
/// of a zero-phase low-pass holds the share (1 - 2 band / fs) of the noise's variance.
inline double whiteNoiseLevel(const std::vector<double>& x, double dt, double band) {
  const ButterworthLowPass lp(8, band, 1 / dt);
  const std::vector<double> s = filtfilt(lp, x);
  double sum = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sum += (x[i] - s[i]) * (x[i] - s[i]);
  return std::sqrt(sum / x.size() / (1 - 2 * band * dt));
}

}  // namespace detail

CABLESTIFF_INLINE Regression solveRegression(const Eigen::MatrixXd& A, const Eigen::VectorXd& y,
                                             const std::vector<std::string>& names, long block_rows,
                                             int replicates, unsigned seed) {
  const long n = A.rows(), p = A.cols();
  if (static_cast<long>(names.size()) != p || y.size() != n)
    throw std::invalid_argument("cablestiff: regression with " + std::to_string(p) + " columns, " +
                                std::to_string(names.size()) + " names and " + std::to_string(y.size()) +
                                " values for " + std::to_string(n) + " rows");
  if (n <= p) throw std::invalid_argument("cablestiff: regression needs more rows than unknowns, got " + std::to_string(n));
  for (long i = 0; i < n; ++i)
    if (!A.row(i).allFinite() || !std::isfinite(y[i]))
      throw std::invalid_argument("cablestiff: regression row " + std::to_string(i) +
                                  " is not finite");
  if (replicates < 2)
    throw std::invalid_argument("cablestiff: bootstrap needs at least 2 replicates, got " +
                                std::to_string(replicates));
  const Eigen::VectorXd scale = detail::columnScale(A, names);
  const Eigen::MatrixXd As = A * scale.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd G = As.transpose() * As;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(G);
  Regression r;
  r.rows = n;
  r.condition = std::sqrt(eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff());
  if (!(r.condition <= detail::maxRegressionCondition)) {
    std::ostringstream os;
    os << "cablestiff: the records do not determine the unknowns: the scaled regression's "
          "condition number is "
       << r.condition << " (at most " << detail::maxRegressionCondition << ")";
    throw std::invalid_argument(os.str());
  }
  const Eigen::VectorXd theta = detail::scaledSolve(A, y, scale);
  const Eigen::VectorXd res = y - A * theta;
  r.residual_rms = res.stableNorm() / std::sqrt(double(n));
  r.y_rms = y.stableNorm() / std::sqrt(double(n));
  const double sigma = res.stableNorm() / std::sqrt(double(n - p));  // residual standard deviation
  const Eigen::VectorXd g_inv_diag = G.inverse().diagonal();
  for (long j = 0; j < p; ++j)  // the intervals follow from the bootstrap
    r.unknowns.push_back({names[j], theta[j], sigma * std::sqrt(g_inv_diag[j]) / scale[j], theta[j],
                          theta[j], 0, g_inv_diag[j]});
  detail::requireFiniteEstimates(r);
  // Bootstrap from per-block normal equations.
  const long nb = std::max<long>(2, n / std::max<long>(1, block_rows));
  std::vector<Eigen::MatrixXd> Gb(nb);
  std::vector<Eigen::VectorXd> hb(nb);
  for (long b = 0; b < nb; ++b) {
    const long i0 = b * n / nb, i1 = (b + 1) * n / nb;
    const auto Ab = As.middleRows(i0, i1 - i0);
    Gb[b] = Ab.transpose() * Ab;
    hb[b] = Ab.transpose() * y.segment(i0, i1 - i0);
  }
  std::mt19937 rng(seed);
  std::uniform_int_distribution<long> pick(0, nb - 1);
  std::vector<std::vector<double>> draws(p);
  for (int k = 0; k < replicates; ++k) {
    Eigen::MatrixXd Gs = Eigen::MatrixXd::Zero(p, p);
    Eigen::VectorXd hs = Eigen::VectorXd::Zero(p);
    for (long b = 0; b < nb; ++b) {
      const long c = pick(rng);
      Gs += Gb[c];
      hs += hb[c];
    }
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(Gs);
    const Eigen::VectorXd t = ldlt.solve(hs).cwiseQuotient(scale);
    // A replicate must be determined within the same limit as the whole record (the
    // ratio of its LDLT pivots is at least that of its extreme eigenvalues).
    const double ratio = ldlt.vectorD().minCoeff() / ldlt.vectorD().maxCoeff();
    const std::string replicate = "cablestiff: bootstrap replicate " + std::to_string(k + 1) +
                                  " of " + std::to_string(nb) + " blocks of " +
                                  std::to_string(n / nb) + " rows";
    if (!(ratio * detail::maxRegressionCondition * detail::maxRegressionCondition >= 1))
      throw std::invalid_argument(replicate +
                                  " does not determine the unknowns: shorten the blocks");
    if (!t.allFinite())
      throw std::invalid_argument(replicate + " gives estimates out of the range of double");
    for (long j = 0; j < p; ++j) draws[j].push_back(t[j]);
  }
  for (long j = 0; j < p; ++j) {
    std::sort(draws[j].begin(), draws[j].end());
    const auto q = [&](double f) { return draws[j][static_cast<std::size_t>(f * (draws[j].size() - 1))]; };
    r.unknowns[j].ci_low = q(0.025);
    r.unknowns[j].ci_high = q(0.975);
  }
  return r;
}

CABLESTIFF_INLINE ProcessedRecord withTip(ProcessedRecord p, const std::vector<double>& x_n,
                                          const RegressionOptions& o) {
  const ButterworthLowPass lp(o.filter_order, o.cutoff, 1 / p.dt);
  p.xn = filtfilt(lp, x_n);
  p.dxn = derivative(p.xn, p.dt);
  p.ddxn = derivative(p.dxn, p.dt);
  return p;
}

CABLESTIFF_INLINE ProcessedRecord processRecord(const DriveSweepRecord& r, const RegressionOptions& o) {
  const std::size_t n = r.t.size();
  for (const auto* c : {&r.x, &r.x_n, &r.phi1, &r.phi2, &r.i1, &r.i2})
    if (c->size() != n)
      detail::badDriveRecord("columns of unequal length: t has " + std::to_string(n) +
                             " rows, another column " + std::to_string(c->size()));
  if (n < 100)
    detail::badDriveRecord("too short for identification: " + std::to_string(n) + " rows");
  std::ostringstream os;
  os.precision(10);
  const double dt = (r.t.back() - r.t.front()) / (n - 1);
  if (!std::isfinite(dt) || !(dt > 0)) {
    os << "time must increase: it runs from " << r.t.front() << " s to " << r.t.back() << " s";
    detail::badDriveRecord(os.str());
  }
  for (std::size_t i = 1; i < n; ++i)
    if (!(std::abs(r.t[i] - r.t[i - 1] - dt) <= 1e-6 * dt)) {
      os << "sampling is not uniform at row " << i << " (t = " << r.t[i] << " s after "
         << r.t[i - 1] << " s, the mean step is " << dt << " s)";
      detail::badDriveRecord(os.str());
    }
  // The trim in rows: checked as a real number before it becomes an index (a tiny step
  // would overflow a long), then as the rows it leaves.
  if (!std::isfinite(o.trim) || !(o.trim >= 0)) {
    os << "trim must be >= 0 s and finite, got " << o.trim;
    detail::badDriveRecord(os.str());
  }
  const double trim_rows = o.trim / dt;
  const long first = trim_rows <= static_cast<double>(n) / 2 ? std::lround(trim_rows) : 0;
  if (!(trim_rows <= static_cast<double>(n) / 2) || static_cast<long>(n) - 2 * first < 100) {
    os << "too short for the trim of " << o.trim << " s at each end: " << n << " rows at a step of "
       << dt << " s";
    detail::badDriveRecord(os.str());
  }
  const ButterworthLowPass lp(o.filter_order, o.cutoff, 1 / dt);
  ProcessedRecord p;
  p.dt = dt;
  const auto smooth = [&](const std::vector<double>& v, std::vector<double>& x, std::vector<double>& dx,
                          std::vector<double>* ddx) {
    x = filtfilt(lp, v);
    dx = derivative(x, dt);
    if (ddx) *ddx = derivative(dx, dt);
  };
  smooth(r.x, p.x, p.dx, nullptr);
  p = withTip(std::move(p), r.x_n, o);
  smooth(r.phi1, p.phi1, p.dphi1, &p.ddphi1);
  smooth(r.phi2, p.phi2, p.dphi2, &p.ddphi2);
  p.i1 = filtfilt(lp, r.i1);
  p.i2 = filtfilt(lp, r.i2);
  if (o.coulomb) {
    if (!(o.noise_band > o.cutoff) || !(o.noise_band < 0.5 / dt)) {
      os << "Coulomb friction needs the velocity below noise_band, between the cut-off (" << o.cutoff
         << " Hz) and the Nyquist frequency (" << 0.5 / dt << " Hz), got " << o.noise_band << " Hz";
      detail::badDriveRecord(os.str());
    }
    const ButterworthLowPass wide(o.filter_order, o.noise_band, 1 / dt);
    const auto law = [&](const std::vector<double>& phi) {
      std::vector<double> s = derivative(filtfilt(wide, phi), dt);
      for (double& v : s) v = std::tanh(v / o.coulomb_velocity);
      return filtfilt(lp, s);
    };
    p.coulomb1 = law(r.phi1);
    p.coulomb2 = law(r.phi2);
  }
  p.first = first;
  p.last = static_cast<long>(n) - first;
  return p;
}

CABLESTIFF_INLINE CableDriveIdentification identifyCableAndDrives(const Parameters<double>& known,
                                                                  const DriveSweepRecord& sweep1,
                                                                  const DriveSweepRecord& sweep2,
                                                                  const RegressionOptions& o) {
  validate(known);
  if (!std::isfinite(o.block) || !(o.block > 0)) {
    std::ostringstream os;
    os << "bootstrap block must be > 0 s and finite, got " << o.block;
    detail::badDriveRecord(os.str());
  }
  if (o.coulomb && (!std::isfinite(o.coulomb_velocity) || !(o.coulomb_velocity > 0))) {
    std::ostringstream os;
    os << "Coulomb friction's velocity scale must be > 0 rad/s and finite, got " << o.coulomb_velocity;
    detail::badDriveRecord(os.str());
  }
  const ProcessedRecord rec[2] = {processRecord(sweep1, o), processRecord(sweep2, o)};
  const std::vector<std::string> names = detail::cableDriveUnknowns(o);
  const long unknowns = static_cast<long>(names.size());
  const auto [A, y] = detail::cableDriveRegression(known, rec, o);
  CableDriveIdentification id;
  // Three regression rows per sample; a block longer than the record is the record.
  const double block_samples = std::min(o.block / rec[0].dt, static_cast<double>(A.rows()) / 3);
  id.regression =
      solveRegression(A, y, names, 3 * std::lround(block_samples), o.replicates, o.seed);
  for (int d = 0; o.coulomb && d < 2; ++d) {
    const double inflation = id.regression[d == 0 ? "tauC1" : "tauC2"].inflation;
    if (!(inflation <= detail::maxCoulombInflation)) {
      std::ostringstream os;
      os << "the records cannot separate drive " << d + 1 << "'s Coulomb friction from its other unknowns: "
         << "variance inflation " << inflation << " (at most " << detail::maxCoulombInflation
         << "); its speed rarely exceeds the friction's velocity scale of " << o.coulomb_velocity
         << " rad/s, where tau_C tanh(phi' / v_C) acts like viscous damping";
      detail::badDriveRecord(os.str());
    }
  }
  if (o.correct_noise_bias && o.noise_band < 0.5 / rec[0].dt) {
    // SIMEX: estimates with lambda = 1 and 2 times the noise variance added, then the
    // quadratic through lambda = 0, 1, 2 evaluated at -1: 3 t0 - 3 t1 + t2.
    const double sigma[2] = {detail::whiteNoiseLevel(sweep1.x_n, rec[0].dt, o.noise_band),
                             detail::whiteNoiseLevel(sweep2.x_n, rec[1].dt, o.noise_band)};
    std::mt19937 rng(o.seed + 1);
    std::normal_distribution<double> g(0.0, 1.0);
    Eigen::VectorXd mean[2] = {Eigen::VectorXd::Zero(unknowns), Eigen::VectorXd::Zero(unknowns)};
    for (int level = 1; level <= 2; ++level)
      for (int b = 0; b < o.simex_replicates; ++b) {
        std::vector<double> noisy[2] = {sweep1.x_n, sweep2.x_n};
        for (int j = 0; j < 2; ++j)
          for (double& v : noisy[j]) v += std::sqrt(double(level)) * sigma[j] * g(rng);
        const ProcessedRecord pr[2] = {withTip(rec[0], noisy[0], o), withTip(rec[1], noisy[1], o)};
        const auto [An, yn] = detail::cableDriveRegression(known, pr, o);
        const Eigen::VectorXd t = detail::scaledSolve(An, yn, detail::columnScale(An, names));
        if (!t.allFinite())
          detail::badDriveRecord("the noise-bias correction's regression with " +
                                 std::to_string(level) +
                                 " times the records' x_n noise is not finite");
        mean[level - 1] += t / o.simex_replicates;
      }
    id.x_n_noise = {sigma[0], sigma[1]};
    for (long j = 0; j < unknowns; ++j) {
      Estimate& e = id.regression.unknowns[j];
      e.noise_bias = 2 * e.value - 3 * mean[0][j] + mean[1][j];  // (3 t0 - 3 t1 + t2) - t0
      e.value += e.noise_bias, e.ci_low += e.noise_bias, e.ci_high += e.noise_bias;
    }
    detail::requireFiniteEstimates(id.regression);
  }
  const Regression& g = id.regression;
  if (o.coulomb) id.coulomb = {g["tauC1"].value, g["tauC2"].value};
  Parameters<double> p = known;
  p.kL = g["kL"].value, p.bL = g["bL"].value;
  p.I1 = g["I1"].value, p.bM1 = g["bM1"].value, p.kt1 = g["kt1"].value;
  p.I2 = g["I2"].value, p.bM2 = g["bM2"].value, p.kt2 = g["kt2"].value;
  id.parameters = p;
  return id;
}

}  // namespace cablestiff
