#include "topspin/vision/brand_spin.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>

namespace topspin {
namespace vision {

namespace {

double wrapPi(double a) { return std::remainder(a, 2.0 * M_PI); }

/// Weighted least-squares slope and intercept of y(t); returns the weighted RMS residual.
double fitLine(const std::vector<double>& t, const std::vector<double>& y,
               const std::vector<double>& w, double* slope, double* sxx_out) {
  double sw = 0, st = 0, sy = 0;
  for (size_t i = 0; i < t.size(); ++i) sw += w[i], st += w[i] * t[i], sy += w[i] * y[i];
  const double tm = st / sw, ym = sy / sw;
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    sxx += w[i] * (t[i] - tm) * (t[i] - tm);
    sxy += w[i] * (t[i] - tm) * (y[i] - ym);
  }
  *slope = sxx > 0 ? sxy / sxx : 0.0;
  double ss = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    const double r = y[i] - (ym + *slope * (t[i] - tm));
    ss += w[i] * r * r;
  }
  if (sxx_out) *sxx_out = sxx / sw * static_cast<double>(t.size());
  return std::sqrt(ss / sw);
}

}  // namespace

std::string BrandSpinConfig::validate() const {
  if (min_frames < 3) return "min_frames must be at least 3 (a plane needs three points)";
  if (!(min_confidence >= 0 && min_confidence < 1)) return "min_confidence must be in [0, 1)";
  if (!(inlier_distance > 0 && inlier_distance < 0.5)) return "inlier_distance must be in (0, 0.5)";
  if (ransac_iterations < 1) return "ransac_iterations must be positive";
  if (!(min_inlier_fraction > 0 && min_inlier_fraction <= 1))
    return "min_inlier_fraction must be in (0, 1]";
  if (!(min_circle_radius >= 0 && min_circle_radius < 1)) return "min_circle_radius must be in [0, 1)";
  if (!(max_angle_residual > 0)) return "max_angle_residual must be positive [rad]";
  if (!(direction_sigma > 0)) return "direction_sigma must be positive [rad]";
  if (!(max_axis_sigma > 0)) return "max_axis_sigma must be positive [rad]";
  if (!(max_gap > 0)) return "max_gap must be positive [s]";
  if (!(max_rate > 0)) return "max_rate must be positive [rad/s]";
  if (!(prior_rate_sigma > 0)) return "prior_rate_sigma must be positive [-]";
  if (!(prior_rate_floor > 0)) return "prior_rate_floor must be positive [rad/s]";
  if (!(prior_cov_scale > 0)) return "prior_cov_scale must be positive [-]";
  if (!(prior_gate > 0)) return "prior_gate must be positive [-]";
  if (!(alias_margin >= 0)) return "alias_margin must be non-negative [-]";
  return "";
}

std::optional<BrandTrackPoint> fuseSamples(double t, const std::vector<BrandSample>& samples,
                                           double min_confidence) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double conf = 0.0;
  for (const BrandSample& s : samples) {
    if (!s.dir.allFinite() || !std::isfinite(s.confidence)) return std::nullopt;
    if (s.confidence < min_confidence || s.dir.norm() < 1e-9) continue;
    sum += s.confidence * s.dir.normalized();  // 001 Fig. 6b: weighted by confidence
    conf += s.confidence;
  }
  if (conf <= 0.0 || sum.norm() < 1e-9) return std::nullopt;
  BrandTrackPoint p;
  p.t = t;
  p.dir = sum.normalized();
  p.confidence = std::min(1.0, conf);
  return p;
}

void fitPlane(const std::vector<Eigen::Vector3d>& pts, const std::vector<double>& weights,
              Eigen::Vector3d* n, double* d) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double sw = 0;
  for (size_t i = 0; i < pts.size(); ++i) c += weights[i] * pts[i], sw += weights[i];
  c /= sw;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < pts.size(); ++i) S += weights[i] * (pts[i] - c) * (pts[i] - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  *n = es.eigenvectors().col(0);  // smallest eigenvalue: the plane normal
  *d = n->dot(c);
  if (*d < 0) *n = -*n, *d = -*d;
}

BrandSpinEstimator::BrandSpinEstimator(const BrandSpinConfig& config) : config_(config) {}

void BrandSpinEstimator::restart() {
  track_.clear();
}

bool BrandSpinEstimator::addFrame(double t, const std::vector<BrandSample>& samples) {
  if (!std::isfinite(t) || t <= last_t_) return false;
  for (const BrandSample& s : samples)
    if (!s.dir.allFinite() || !std::isfinite(s.confidence)) return false;
  last_t_ = t;
  const auto p = fuseSamples(t, samples, config_.min_confidence);
  if (!p) return true;
  if (!track_.empty() && t - track_.back().t > config_.max_gap) track_.clear();
  track_.push_back(*p);
  return true;
}

BrandSpinEstimate BrandSpinEstimator::estimate(const std::optional<Eigen::Vector3d>& prior,
                                               const std::optional<Eigen::Matrix3d>& prior_cov) const {
  BrandSpinEstimate out;
  const int n = static_cast<int>(track_.size());
  out.frames = n;
  if (n == 0) {
    out.reason = "brand not seen";
    return out;
  }
  if (n < config_.min_frames) {
    out.reason = "too few brand frames (" + std::to_string(n) + " of " +
                 std::to_string(config_.min_frames) + ")";
    return out;
  }
  std::vector<Eigen::Vector3d> pts(n);
  std::vector<double> wts(n);
  // Weights ∝ confidence^2: the direction error grows as 1 / cos(view) toward the limb.
  for (int i = 0; i < n; ++i)
    pts[i] = track_[i].dir, wts[i] = track_[i].confidence * track_[i].confidence;

  // RANSAC plane fit (001 section IV): hypotheses from three frames, scored by inliers.
  std::mt19937_64 rng(config_.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
  double best_d = 0;
  int best_count = -1;
  double best_cost = 1e300;
  const int iters = n == 3 ? 1 : config_.ransac_iterations;
  for (int it = 0; it < iters; ++it) {
    int a = 0, b = 1, c = 2;
    if (n > 3) {
      a = pick(rng), b = pick(rng), c = pick(rng);
      if (a == b || b == c || a == c) continue;
    }
    Eigen::Vector3d nn = (pts[b] - pts[a]).cross(pts[c] - pts[a]);
    if (nn.norm() < 1e-9) continue;
    nn.normalize();
    double dd = nn.dot(pts[a]);
    int count = 0;
    double cost = 0;
    for (int i = 0; i < n; ++i) {
      const double r = std::abs(nn.dot(pts[i]) - dd);
      if (r < config_.inlier_distance) ++count, cost += r * r;
    }
    if (count > best_count || (count == best_count && cost < best_cost))
      best_count = count, best_cost = cost, best_n = nn, best_d = dd;
  }
  if (best_count < 3) {
    out.reason = "brand track does not span a plane";
    return out;
  }
  // Refine by weighted least squares on the inliers, then re-select them.
  std::vector<int> inl;
  Eigen::Vector3d nrm = best_n;
  double d = best_d;
  for (int pass = 0; pass < 2; ++pass) {
    inl.clear();
    for (int i = 0; i < n; ++i)
      if (std::abs(nrm.dot(pts[i]) - d) < config_.inlier_distance) inl.push_back(i);
    if (inl.size() < 3) break;
    std::vector<Eigen::Vector3d> ip;
    std::vector<double> iw;
    for (int i : inl) ip.push_back(pts[i]), iw.push_back(wts[i]);
    fitPlane(ip, iw, &nrm, &d);
  }
  out.inliers = static_cast<int>(inl.size());
  if (out.inliers < config_.min_frames ||
      out.inliers < config_.min_inlier_fraction * static_cast<double>(n)) {
    out.reason = "brand track inconsistent (" + std::to_string(out.inliers) + " of " +
                 std::to_string(n) + " frames on one plane)";
    return out;
  }
  // The spread within the plane must exceed the noise, or the normal is arbitrary.
  {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i : inl) c += pts[i];
    c /= static_cast<double>(inl.size());
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (int i : inl) S += (pts[i] - c) * (pts[i] - c).transpose();
    S /= static_cast<double>(inl.size());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
    if (std::sqrt(std::max(0.0, es.eigenvalues()(1))) < 0.5 * config_.inlier_distance) {
      out.reason = "brand hardly moves (on the spin axis, or no spin)";
      return out;
    }
  }
  out.circle_radius = std::sqrt(std::max(0.0, 1.0 - d * d));
  if (out.circle_radius < config_.min_circle_radius) {
    out.reason = "brand near the spin axis";
    return out;
  }
  // The axis's own uncertainty: the plane's tilt δn (⊥ n) from the readings' spread within
  // the plane, cov(δn) = σ² (Σ w (q - q̄)(q - q̄)ᵀ)⁻¹ with each reading's error σ / confidence
  // (w = confidence², the plane fit's weights: a reading near the limb widens the arc only as
  // much as its accuracy allows), σ the weighted plane residual (at least the readings'
  // direction error at full confidence). A short arc leaves the axis loose: refused.
  Eigen::Matrix3d axis_cov = Eigen::Matrix3d::Zero();
  {
    const Eigen::Vector3d b1 = nrm.unitOrthogonal(), b2 = nrm.cross(b1);
    const double N = static_cast<double>(inl.size());
    double swi = 0;
    for (int i : inl) swi += wts[i];
    Eigen::Vector2d qm = Eigen::Vector2d::Zero();
    for (int i : inl) qm += wts[i] * Eigen::Vector2d(pts[i].dot(b1), pts[i].dot(b2)) / swi;
    Eigen::Matrix2d Sq = Eigen::Matrix2d::Zero();
    double plane_ss = 0;
    for (int i : inl) {
      const Eigen::Vector2d q = Eigen::Vector2d(pts[i].dot(b1), pts[i].dot(b2)) - qm;
      Sq += wts[i] * q * q.transpose();
      plane_ss += wts[i] * std::pow(nrm.dot(pts[i]) - d, 2);
    }
    const double sig2 = std::max(N > 3 ? plane_ss / (N - 3) : 0.0,
                                 config_.direction_sigma * config_.direction_sigma);
    if (!(Sq.determinant() > 1e-12)) {
      out.reason = "brand hardly moves (on the spin axis, or no spin)";
      return out;
    }
    const Eigen::Matrix2d c2 = sig2 * Sq.inverse();
    Eigen::Matrix<double, 3, 2> B;
    B << b1, b2;
    axis_cov = B * c2 * B.transpose();
    const double axis_sigma = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(c2).eigenvalues()(1));
    if (axis_sigma > config_.max_axis_sigma) {
      out.reason = "brand arc too short to fix the axis (sigma " +
                   std::to_string(static_cast<int>(std::lround(axis_sigma * 180 / M_PI))) + " deg)";
      return out;
    }
  }
  // Angles about the axis in the plane (wrapped), relative to the first inlier's time.
  const Eigen::Vector3d e1 = (pts[inl[0]] - d * nrm).normalized();
  const Eigen::Vector3d e2 = nrm.cross(e1);
  std::vector<double> ts, ang, ws;
  for (int i : inl) {
    const Eigen::Vector3d q = pts[i] - d * nrm;
    ts.push_back(track_[i].t - track_[inl[0]].t);
    ang.push_back(std::atan2(q.dot(e2), q.dot(e1)));
    ws.push_back(wts[i]);
  }
  // The rate about n is known only up to multiples of 2π/Δt for the frame spacings Δt
  // (aliasing above π/T = 377 rad/s at 120 fps). Search every rate in [-max_rate, max_rate]
  // for the phase fit J(r) = circular residual (+ the prior's term), keep the best, and
  // refuse when a distinct alias fits about as well.
  const double span = ts.back();
  const double step = 0.05 / std::max(span, 1e-3);
  double sw = 0;
  for (double w : ws) sw += w;
  auto phaseCost = [&](double r) {
    double re = 0, im = 0;
    for (size_t k = 0; k < ts.size(); ++k)
      re += ws[k] * std::cos(ang[k] - r * ts[k]), im += ws[k] * std::sin(ang[k] - r * ts[k]);
    return 1.0 - std::hypot(re, im) / sw;  // ≈ mean squared residual / 2
  };
  const bool use_prior = prior && prior->allFinite();
  // The prior N(μ, C) (C inflated, with the floor) scores each alias candidate r n by
  // -2 ln N(r n; μ, C + r² Σ_axis): the Mahalanobis distance plus ln det. This is what makes a
  // trajectory spin useful here: it barely sees ω along the velocity, but knowing ω ∥ n, the
  // components it does see fix r; the axis's own error Σ_axis, scaled by the candidate rate,
  // keeps an axis nearly along the velocity from turning a small error into a confident r.
  Eigen::Matrix3d C = Eigen::Matrix3d::Identity();
  if (use_prior) {
    if (prior_cov && prior_cov->allFinite()) {
      C = config_.prior_cov_scale * config_.prior_cov_scale * 0.5 *
              (*prior_cov + prior_cov->transpose()) +
          config_.prior_rate_floor * config_.prior_rate_floor * Eigen::Matrix3d::Identity();
    } else {
      const double s = config_.prior_rate_sigma * prior->norm() + config_.prior_rate_floor;
      C = s * s * Eigen::Matrix3d::Identity();
    }
  }
  auto priorMahalanobis = [&](double r, double* log_det) {
    const Eigen::Matrix3d Cr = C + r * r * axis_cov;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(Cr);
    const Eigen::Vector3d dw = r * nrm - *prior;
    if (log_det) *log_det = ldlt.vectorD().array().max(1e-300).log().sum();
    return dw.dot(ldlt.solve(dw));
  };
  std::vector<double> grid_r, grid_c;
  for (double r = -config_.max_rate; r <= config_.max_rate; r += step)
    grid_r.push_back(r), grid_c.push_back(phaseCost(r));
  // Local minima of the data cost.
  std::vector<int> minima;
  for (size_t k = 0; k < grid_c.size(); ++k) {
    const bool left = k == 0 || grid_c[k] <= grid_c[k - 1];
    const bool right = k + 1 == grid_c.size() || grid_c[k] <= grid_c[k + 1];
    if (left && right) minima.push_back(static_cast<int>(k));
  }
  double best_c = 1e300;
  for (int k : minima) best_c = std::min(best_c, grid_c[k]);
  // Angle noise variance [rad^2]: the fit's residual (corrected for the two fitted parameters)
  // but at least the readings' direction error over the circle radius; a few frames that
  // happen to fit well must not make one alias look certain.
  // Each reading's angle error is σ / confidence (weights w = confidence²): χ² of the phase
  // residuals = Σ w ε² / σ² ≈ 2 (Σ w) J(r) / σ².
  const double N = static_cast<double>(ts.size());
  const double sig_floor = config_.direction_sigma / std::max(out.circle_radius, 1e-3);
  const double sig2 = std::max(2.0 * best_c * sw / std::max(N - 2.0, 1.0), sig_floor * sig_floor);
  auto total = [&](int k) {
    const double data = 2.0 * sw * grid_c[k] / sig2;  // ~ chi^2 of the phase residuals
    double log_det = 0.0;
    const double pr = use_prior ? priorMahalanobis(grid_r[k], &log_det) + log_det : 0.0;
    return data + pr;
  };
  int best = -1, second = -1;
  for (int k : minima)
    if (best < 0 || total(k) < total(best)) best = k;
  for (int k : minima)
    if (std::abs(grid_r[k] - grid_r[best]) > M_PI / std::max(span, 1e-3) &&
        (second < 0 || total(k) < total(second)))
      second = k;
  if (best < 0) {
    out.reason = "brand angles give no rate";
    return out;
  }
  double rate = grid_r[best];
  // Unwrap about the chosen rate, then fit the slope (001 eq 17 generalised to all frames).
  std::vector<double> th(ts.size());
  {
    double re = 0, im = 0;
    for (size_t k = 0; k < ts.size(); ++k)
      re += ws[k] * std::cos(ang[k] - rate * ts[k]), im += ws[k] * std::sin(ang[k] - rate * ts[k]);
    const double phi0 = std::atan2(im, re);
    for (size_t k = 0; k < ts.size(); ++k)
      th[k] = phi0 + rate * ts[k] + wrapPi(ang[k] - phi0 - rate * ts[k]);
  }
  const bool ambiguous = second >= 0 && total(second) - total(best) < config_.alias_margin;
  double sxx = 0;
  const double rms = fitLine(ts, th, ws, &rate, &sxx);
  // 001 eq (17): φ = (m 2π + θ_{n-1}) / ((n-1) T), the unwrapped angle from the first point.
  out.rate_eq17 = (th.back() - th.front()) / (ts.back() - ts.front());
  if (rms > config_.max_angle_residual) {
    out.reason = "brand angles inconsistent with a constant rate";
    return out;
  }
  if (ambiguous) {
    out.rate = std::abs(rate);
    out.reason = use_prior ? "rate ambiguous: aliases fit alike and the prior cannot tell them apart"
                           : "rate ambiguous at this frame rate (aliases 2 pi / T apart): needs "
                             "the trajectory estimate";
    return out;
  }
  if (use_prior) {
    // The spin the brand gives must agree with the trajectory's (within the prior's
    // uncertainty; the brand's own is far smaller).
    const double m2 = priorMahalanobis(rate, nullptr);
    if (m2 > config_.prior_gate) {
      out.rate = std::abs(rate);
      out.reason = "brand spin contradicts the trajectory prior (Mahalanobis² " +
                   std::to_string(static_cast<int>(std::lround(m2))) + ")";
      return out;
    }
  }
  out.valid = true;
  out.w = rate * nrm;
  out.rate = std::abs(rate);
  out.axis = rate >= 0 ? nrm : Eigen::Vector3d(-nrm);
  const double sig_theta = std::max(rms, 0.01);
  const double var_rate = sig_theta * sig_theta / std::max(sxx, 1e-12);
  out.cov = var_rate * nrm * nrm.transpose() + rate * rate * axis_cov;
  out.confidence = std::clamp(static_cast<double>(out.inliers) / n * std::min(1.0, out.circle_radius / 0.6) *
                                  (1.0 - rms / config_.max_angle_residual),
                              0.0, 1.0);
  return out;
}

const char* toString(SpinMethod m) {
  switch (m) {
    case SpinMethod::kBrand: return "BRAND";
    case SpinMethod::kTrajectory: return "TRAJECTORY";
    case SpinMethod::kNone: return "NONE";
  }
  return "NONE";
}

SpinChoice chooseSpin(const BrandSpinEstimate& brand,
                      const std::optional<Eigen::Vector3d>& trajectory_w,
                      const Eigen::Matrix3d& trajectory_cov) {
  SpinChoice c;
  if (brand.valid) {
    c.method = SpinMethod::kBrand;
    c.w = brand.w;
    c.cov = brand.cov;
    return c;
  }
  c.note = "brand: " + brand.reason;
  if (trajectory_w && trajectory_w->allFinite()) {
    c.method = SpinMethod::kTrajectory;
    c.w = *trajectory_w;
    c.cov = trajectory_cov;
  }
  return c;
}

}  // namespace vision
}  // namespace topspin
