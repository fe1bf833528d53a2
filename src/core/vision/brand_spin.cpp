#include "topspin/vision/brand_spin.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
  if (!(axis_sigma_floor >= 0)) return "axis_sigma_floor must be non-negative [rad]";
  if (!(trajectory_prior_sigma >= 0 && std::isfinite(trajectory_prior_sigma)))
    return "trajectory_prior_sigma must be non-negative [rad/s]";
  if (!(trajectory_spin_floor >= 0 && std::isfinite(trajectory_spin_floor)))
    return "trajectory_spin_floor must be non-negative [rad/s]";
  if (!(spin_population_sigma >= 0 && std::isfinite(spin_population_sigma)))
    return "spin_population_sigma must be non-negative [rad/s]";
  if (!(axis_systematic_sigma >= 0 && std::isfinite(axis_systematic_sigma)))
    return "axis_systematic_sigma must be non-negative [rad]";
  return "";
}

std::optional<BrandTrackPoint> fuseSamples(double t, const std::vector<BrandSample>& samples,
                                           double min_confidence) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  bool all_cov = true;
  double conf = 0.0;
  for (const BrandSample& s : samples) {
    if (!s.dir.allFinite() || !std::isfinite(s.confidence) || !s.cov.allFinite()) return std::nullopt;
    if (s.confidence < min_confidence || s.dir.norm() < 1e-9) continue;
    sum += s.confidence * s.dir.normalized();  // 001 Fig. 6b: weighted by confidence
    cov += s.confidence * s.confidence * s.cov;
    all_cov = all_cov && s.cov.trace() > 0.0;
    conf += s.confidence;
  }
  if (conf <= 0.0 || sum.norm() < 1e-9) return std::nullopt;
  BrandTrackPoint p;
  p.t = t;
  p.dir = sum.normalized();
  p.confidence = std::min(1.0, conf);
  if (all_cov) {
    // The weighted mean's covariance, projected on the tangent plane of the normalised mean.
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - p.dir * p.dir.transpose();
    const double k = conf / sum.norm();
    p.cov = k * k * P * (cov / (conf * conf)) * P;
  }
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

Eigen::Matrix3d readingCovariance(const Eigen::Vector3d& dir_cam, const Eigen::Vector3d& los,
                                  double radius_px, double pixel_sigma,
                                  const Eigen::Matrix3d& R_out_cam, double min_cos) {
  const Eigen::Vector3d d = dir_cam.normalized(), l = los.normalized();
  // d = sin(a) e_r - cos(a) l: the brand at view angle a from the line of sight (toward the
  // camera), e_r its offset's direction in the image. An offset error δ [radii] across e_r
  // turns d about l by δ / sin(a) (a move of δ along e_t); along e_r it changes sin(a) by δ,
  // a by δ / cos(a), d by δ / cos(a) along ∂d/∂a = cos(a) e_r + sin(a) l.
  const double c = std::max(-d.dot(l), min_cos);
  Eigen::Vector3d perp = d - d.dot(l) * l;
  const Eigen::Vector3d e_r = perp.norm() > 1e-9 ? Eigen::Vector3d(perp.normalized()) : Eigen::Vector3d(l.unitOrthogonal());
  const Eigen::Vector3d e_t = l.cross(e_r).normalized();
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  const Eigen::Vector3d u_r = (c * e_r + s * l).normalized();
  const double sa = pixel_sigma / std::max(radius_px, 1e-6);  // [radii]
  const Eigen::Matrix3d C = sa * sa * (e_t * e_t.transpose() + u_r * u_r.transpose() / (c * c));
  return R_out_cam * C * R_out_cam.transpose();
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

namespace {

/// The track's axis plane n.x = d (001 section IV) and its inliers.
struct AxisPlane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  std::vector<int> inliers;
};

/// Step 1: RANSAC plane through the brand directions (hypotheses from three frames, scored by
/// inliers), refined by weighted least squares on the inliers, which are then re-selected.
/// False when no three frames span a plane.
bool fitAxisPlane(const BrandSpinConfig& config, const std::vector<Eigen::Vector3d>& pts,
                  const std::vector<double>& wts, AxisPlane* plane) {
  const int n = static_cast<int>(pts.size());
  std::mt19937_64 rng(config.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
  double best_d = 0;
  int best_count = -1;
  double best_cost = 1e300;
  const int iters = n == 3 ? 1 : config.ransac_iterations;
  for (int it = 0; it < iters; ++it) {
    int a = 0, b = 1, c = 2;
    if (n > 3) {
      a = pick(rng), b = pick(rng), c = pick(rng);
      if (a == b || b == c || a == c) continue;
    }
    Eigen::Vector3d nn = (pts[b] - pts[a]).cross(pts[c] - pts[a]);
    if (nn.norm() < 1e-9) continue;
    nn.normalize();
    const double dd = nn.dot(pts[a]);
    int count = 0;
    double cost = 0;
    for (int i = 0; i < n; ++i) {
      const double r = std::abs(nn.dot(pts[i]) - dd);
      if (r < config.inlier_distance) ++count, cost += r * r;
    }
    if (count > best_count || (count == best_count && cost < best_cost))
      best_count = count, best_cost = cost, best_n = nn, best_d = dd;
  }
  if (best_count < 3) return false;
  plane->n = best_n;
  plane->d = best_d;
  for (int pass = 0; pass < 2; ++pass) {
    plane->inliers.clear();
    for (int i = 0; i < n; ++i)
      if (std::abs(plane->n.dot(pts[i]) - plane->d) < config.inlier_distance) plane->inliers.push_back(i);
    if (plane->inliers.size() < 3) break;
    std::vector<Eigen::Vector3d> ip;
    std::vector<double> iw;
    for (int i : plane->inliers) ip.push_back(pts[i]), iw.push_back(wts[i]);
    fitPlane(ip, iw, &plane->n, &plane->d);
  }
  return true;
}

/// Step 2: the readings' spread within the plane must exceed the noise, or the normal is
/// arbitrary (brand on the axis, or no spin).
bool brandMoves(const BrandSpinConfig& config, const std::vector<Eigen::Vector3d>& pts,
                const AxisPlane& plane) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : plane.inliers) c += pts[i];
  c /= static_cast<double>(plane.inliers.size());
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int i : plane.inliers) S += (pts[i] - c) * (pts[i] - c).transpose();
  S /= static_cast<double>(plane.inliers.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  return std::sqrt(std::max(0.0, es.eigenvalues()(1))) >= 0.5 * config.inlier_distance;
}

/// Step 3: the axis's own uncertainty: the plane's tilt δn (⊥ n) from the readings' spread
/// within the plane, cov(δn) = σ² (Σ w (q - q̄)(q - q̄)ᵀ)⁻¹ with each reading's error
/// σ / confidence (w = confidence², the plane fit's weights), σ the weighted plane residual (at
/// least the readings' direction error at full confidence), plus axis_sigma_floor² in both
/// tangent directions (the pose's systematic error: camera pose, ball centre, which averaging
/// over readings does not remove). False when the spread is degenerate; *sigma: the larger
/// tangent σ without the floor [rad].
bool axisCovariance(const BrandSpinConfig& config, const std::vector<Eigen::Vector3d>& pts,
                    const std::vector<double>& wts, const AxisPlane& plane, Eigen::Matrix3d* cov,
                    double* sigma) {
  const Eigen::Vector3d& nrm = plane.n;
  const Eigen::Vector3d b1 = nrm.unitOrthogonal(), b2 = nrm.cross(b1);
  const double N = static_cast<double>(plane.inliers.size());
  double swi = 0;
  for (int i : plane.inliers) swi += wts[i];
  Eigen::Vector2d qm = Eigen::Vector2d::Zero();
  for (int i : plane.inliers) qm += wts[i] * Eigen::Vector2d(pts[i].dot(b1), pts[i].dot(b2)) / swi;
  Eigen::Matrix2d Sq = Eigen::Matrix2d::Zero();
  double plane_ss = 0;
  for (int i : plane.inliers) {
    const Eigen::Vector2d q = Eigen::Vector2d(pts[i].dot(b1), pts[i].dot(b2)) - qm;
    Sq += wts[i] * q * q.transpose();
    plane_ss += wts[i] * std::pow(nrm.dot(pts[i]) - plane.d, 2);
  }
  const double sig2 = std::max(N > 3 ? plane_ss / (N - 3) : 0.0,
                               config.direction_sigma * config.direction_sigma);
  if (!(Sq.determinant() > 1e-12)) return false;
  const Eigen::Matrix2d c2 = sig2 * Sq.inverse();
  *sigma = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(c2).eigenvalues()(1));
  Eigen::Matrix<double, 3, 2> B;
  B << b1, b2;
  const double f2 = config.axis_sigma_floor * config.axis_sigma_floor;
  *cov = B * (c2 + f2 * Eigen::Matrix2d::Identity()) * B.transpose();
  return true;
}

/// The brand's angle about the axis at each inlier (wrapped), times from the first inlier.
struct AngleTrack {
  std::vector<double> t, angle, w;
  double sw = 0.0;  ///< Σ w
  double span() const { return t.back(); }
  /// 1 - |Σ w exp(i (θ - r t))| / Σ w: the circular residual of rate r (≈ mean squared / 2).
  double phaseCost(double r) const {
    double re = 0, im = 0;
    for (size_t k = 0; k < t.size(); ++k)
      re += w[k] * std::cos(angle[k] - r * t[k]), im += w[k] * std::sin(angle[k] - r * t[k]);
    return 1.0 - std::hypot(re, im) / sw;
  }
};

/// Step 4: angles about the axis in the plane, relative to the first inlier's time.
AngleTrack angleTrack(const std::vector<BrandTrackPoint>& track, const std::vector<Eigen::Vector3d>& pts,
                      const std::vector<double>& wts, const AxisPlane& plane) {
  const Eigen::Vector3d e1 = (pts[plane.inliers[0]] - plane.d * plane.n).normalized();
  const Eigen::Vector3d e2 = plane.n.cross(e1);
  AngleTrack a;
  for (int i : plane.inliers) {
    const Eigen::Vector3d q = pts[i] - plane.d * plane.n;
    a.t.push_back(track[i].t - track[plane.inliers[0]].t);
    a.angle.push_back(std::atan2(q.dot(e2), q.dot(e1)));
    a.w.push_back(wts[i]);
    a.sw += wts[i];
  }
  return a;
}

/// The trajectory prior N(μ, C) as the estimator uses it: its covariance inflated by
/// prior_cov_scale² plus prior_rate_floor² (or prior_rate_sigma |μ| + floor without one).
Eigen::Matrix3d priorCovariance(const BrandSpinConfig& config, const Eigen::Vector3d& prior,
                                const std::optional<Eigen::Matrix3d>& prior_cov) {
  if (prior_cov && prior_cov->allFinite())
    return config.prior_cov_scale * config.prior_cov_scale * 0.5 * (*prior_cov + prior_cov->transpose()) +
           config.prior_rate_floor * config.prior_rate_floor * Eigen::Matrix3d::Identity();
  const double s = config.prior_rate_sigma * prior.norm() + config.prior_rate_floor;
  return s * s * Eigen::Matrix3d::Identity();
}

/// Step 5's result: the best rate on the grid and whether a distinct alias fits about as well.
struct RateChoice {
  bool found = false;
  double rate = 0.0;       ///< [rad/s]
  bool ambiguous = false;  ///< an alias within alias_margin (χ²)
};

/// Step 5: the rate about n is known only up to multiples of 2π/Δt for the frame spacings Δt
/// (aliasing above π/T = 377 rad/s at 120 fps). Every rate in [-max_rate, max_rate] is scored
/// by the phase fit's χ² (+ the prior's -2 ln N(r n; μ, C + r² Σ_axis) when `prior` is given:
/// knowing ω ∥ n, the components the trajectory does see fix r, and the axis's own error,
/// scaled by the candidate rate, keeps an axis nearly along the velocity from turning a small
/// error into a confident r); the best local minimum wins, ambiguous when a distinct alias
/// (more than π/span away) is within alias_margin.
RateChoice chooseRate(const BrandSpinConfig& config, const AngleTrack& a, double circle_radius,
                      const Eigen::Vector3d& nrm, const Eigen::Matrix3d& axis_cov,
                      const Eigen::Vector3d* prior, const Eigen::Matrix3d& C) {
  const double span = std::max(a.span(), 1e-3);
  const double step = 0.05 / span;
  std::vector<double> grid_r, grid_c;
  for (double r = -config.max_rate; r <= config.max_rate; r += step)
    grid_r.push_back(r), grid_c.push_back(a.phaseCost(r));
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
  // happen to fit well must not make one alias look certain. Each reading's angle error is
  // σ / confidence (weights w = confidence²): χ² = Σ w ε² / σ² ≈ 2 (Σ w) J(r) / σ².
  const double N = static_cast<double>(a.t.size());
  const double sig_floor = config.direction_sigma / std::max(circle_radius, 1e-3);
  const double sig2 = std::max(2.0 * best_c * a.sw / std::max(N - 2.0, 1.0), sig_floor * sig_floor);
  auto total = [&](int k) {
    double pr = 0.0;
    if (prior) {
      const double r = grid_r[k];
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(C + r * r * axis_cov);
      const Eigen::Vector3d dw = r * nrm - *prior;
      pr = dw.dot(ldlt.solve(dw)) + ldlt.vectorD().array().max(1e-300).log().sum();
    }
    return 2.0 * a.sw * grid_c[k] / sig2 + pr;
  };
  RateChoice out;
  int best = -1, second = -1;
  for (int k : minima)
    if (best < 0 || total(k) < total(best)) best = k;
  if (best < 0) return out;
  for (int k : minima)
    if (std::abs(grid_r[k] - grid_r[best]) > M_PI / span && (second < 0 || total(k) < total(second)))
      second = k;
  out.found = true;
  out.rate = grid_r[best];
  out.ambiguous = second >= 0 && total(second) - total(best) < config.alias_margin;
  return out;
}

/// Step 6: unwraps the angles about `rate` and fits the slope (001 eq 17 generalised to all
/// frames); returns the weighted RMS residual [rad], *rate the slope [rad/s], *sxx the weighted
/// spread of the times [s²], *rate_eq17 the two-point form (first to last).
double fitRate(const AngleTrack& a, double* rate, double* sxx, double* rate_eq17,
               std::vector<double>* unwrapped = nullptr) {
  std::vector<double> th(a.t.size());
  double re = 0, im = 0;
  for (size_t k = 0; k < a.t.size(); ++k)
    re += a.w[k] * std::cos(a.angle[k] - *rate * a.t[k]), im += a.w[k] * std::sin(a.angle[k] - *rate * a.t[k]);
  const double phi0 = std::atan2(im, re);
  for (size_t k = 0; k < a.t.size(); ++k)
    th[k] = phi0 + *rate * a.t[k] + wrapPi(a.angle[k] - phi0 - *rate * a.t[k]);
  const double rms = fitLine(a.t, th, a.w, rate, sxx);
  if (unwrapped) *unwrapped = th;
  // 001 eq (17): φ = (m 2π + θ_{n-1}) / ((n-1) T), the unwrapped angle from the first point.
  *rate_eq17 = (th.back() - th.front()) / (a.t.back() - a.t.front());
  return rms;
}

/// Each inlier's direction covariance: its pose-error model (BrandTrackPoint::cov), else
/// (direction_sigma / confidence)² in both tangent directions [rad²].
Eigen::Matrix3d pointCovariance(const BrandSpinConfig& config, const BrandTrackPoint& p) {
  if (p.cov.allFinite() && p.cov.trace() > 0.0) return p.cov;
  const double s = config.direction_sigma / std::max(p.confidence, 1e-3);
  return s * s * (Eigen::Matrix3d::Identity() - p.dir * p.dir.transpose());
}

/// Step 8: the published covariance of ω = r n. The readings' covariances C_i (pose-error
/// model) through the fits as they are weighted (w_i = confidence², not 1 / variance, so the
/// sandwich form): the plane's tilt δn = -S_q⁻¹ Σ w_i q_i (n·δp_i), cov = S_q⁻¹ (Σ w_i² σ_i² q_i
/// q_iᵀ) S_q⁻¹ with σ_i² = nᵀ C_i n and q_i the in-plane offsets; the slope of the unwrapped
/// angles, var r = Σ w_i² (t_i - t̄)² σ_θi² / (Σ w_i (t_i - t̄)²)² with σ_θi² = τ_iᵀ C_i τ_i / ρ_i²
/// (τ_i the circle's tangent, ρ_i the radius). Each scaled by its fit's χ² per degree of
/// freedom where that exceeds 1 (residuals larger than the model: a misread the inlier test
/// kept), never shrunk; axis_systematic_sigma² added to the tilt in both directions.
Eigen::Matrix3d spinCovariance(const BrandSpinConfig& config, const std::vector<BrandTrackPoint>& track,
                               const std::vector<Eigen::Vector3d>& pts, const std::vector<double>& wts,
                               const AxisPlane& plane, const AngleTrack& angles,
                               const std::vector<double>& unwrapped, double rate) {
  const Eigen::Vector3d& n = plane.n;
  const Eigen::Vector3d b1 = n.unitOrthogonal(), b2 = n.cross(b1);
  const size_t N = plane.inliers.size();
  double sw = 0, st = 0, sth = 0;
  Eigen::Vector2d qm = Eigen::Vector2d::Zero();
  for (size_t k = 0; k < N; ++k) {
    const int i = plane.inliers[k];
    sw += wts[i];
    qm += wts[i] * Eigen::Vector2d(pts[i].dot(b1), pts[i].dot(b2));
    st += wts[i] * angles.t[k];
    sth += wts[i] * unwrapped[k];
  }
  qm /= sw;
  const double tm = st / sw, thm = sth / sw;
  Eigen::Matrix2d Sq = Eigen::Matrix2d::Zero(), M = Eigen::Matrix2d::Zero();
  double sxx = 0, var_num = 0, chi_plane = 0, chi_rate = 0;
  for (size_t k = 0; k < N; ++k) {
    const int i = plane.inliers[k];
    const Eigen::Matrix3d C = pointCovariance(config, track[i]);
    const Eigen::Vector2d q = Eigen::Vector2d(pts[i].dot(b1), pts[i].dot(b2)) - qm;
    const double sn2 = std::max(n.dot(C * n), 1e-12);
    Sq += wts[i] * q * q.transpose();
    M += wts[i] * wts[i] * sn2 * q * q.transpose();
    chi_plane += std::pow(n.dot(pts[i]) - plane.d, 2) / sn2;
    const Eigen::Vector3d radial = pts[i] - plane.d * n;
    const double rho = std::max(radial.norm(), 1e-3);
    const Eigen::Vector3d tau = n.cross(radial).normalized();
    const double sth2 = std::max(tau.dot(C * tau) / (rho * rho), 1e-12);
    const double dt = angles.t[k] - tm;
    sxx += wts[i] * dt * dt;
    var_num += wts[i] * wts[i] * dt * dt * sth2;
    chi_rate += std::pow(unwrapped[k] - (thm + rate * dt), 2) / sth2;
  }
  const double Nd = static_cast<double>(N);
  const double k_plane = Nd > 3 ? std::max(1.0, chi_plane / (Nd - 3)) : 1.0;
  const double k_rate = Nd > 2 ? std::max(1.0, chi_rate / (Nd - 2)) : 1.0;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Constant(std::numeric_limits<double>::infinity());
  if (!(Sq.determinant() > 1e-12) || !(sxx > 0)) return cov;
  const Eigen::Matrix2d Si = Sq.inverse();
  const double f2 = config.axis_systematic_sigma * config.axis_systematic_sigma;
  const Eigen::Matrix2d c2 = k_plane * Si * M * Si + f2 * Eigen::Matrix2d::Identity();
  Eigen::Matrix<double, 3, 2> B;
  B << b1, b2;
  // The rate is fitted about the fitted axis, so an axis error δa moves it too: to first order
  // by J δa (J = ∂r/∂a, central differences: the angles about the tilted axis, with the plane's
  // offset refitted; over part of a turn the angles about a wrong axis and centre run
  // unevenly, and slow spins with a short arc showed rate errors of 4-14 % against a σ of
  // 0.5 % without it), to second order by about r ε² / 2 (E[ε²] = tr(c2), in quadrature).
  // δω = n (δr + J δa) + r B δa.
  Eigen::RowVector2d J = Eigen::RowVector2d::Zero();
  const double h = 1e-3;  // [rad]
  for (int k = 0; k < 2; ++k) {
    double r_pm[2] = {rate, rate};
    for (int sgn = 0; sgn < 2; ++sgn) {
      AxisPlane tilted = plane;
      tilted.n = (n + (sgn == 0 ? h : -h) * (k == 0 ? b1 : b2)).normalized();
      double sd = 0.0;
      for (int i : plane.inliers) sd += wts[i] * tilted.n.dot(pts[i]);
      tilted.d = sd / sw;
      double sxx_t = 0.0, eq17 = 0.0;
      fitRate(angleTrack(track, pts, wts, tilted), &r_pm[sgn], &sxx_t, &eq17);
    }
    J(k) = (r_pm[0] - r_pm[1]) / (2.0 * h);
  }
  if (!J.allFinite()) J.setZero();
  const double tilt_rate = 0.5 * std::abs(rate) * c2.trace();
  const double var_rate = k_rate * var_num / (sxx * sxx) + tilt_rate * tilt_rate + J * c2 * J.transpose();
  const Eigen::Vector3d cross = rate * B * c2 * J.transpose();  // cov(r B δa, J δa)
  cov = var_rate * n * n.transpose() + rate * rate * B * c2 * B.transpose() +
        n * cross.transpose() + cross * n.transpose();
  return 0.5 * (cov + cov.transpose());
}

/// Steps 1-3 of BrandSpinEstimator::estimate: the axis, the normal of the plane of the brand's
/// circle (001 section IV), and the axis's own error; a short arc leaves it loose and is
/// refused. "" or why there is no axis; sets out->inliers and out->circle_radius on the way.
std::string fitAxis(const BrandSpinConfig& config, const std::vector<Eigen::Vector3d>& pts,
                    const std::vector<double>& wts, AxisPlane* plane, Eigen::Matrix3d* axis_cov,
                    BrandSpinEstimate* out) {
  const int n = static_cast<int>(pts.size());
  if (!fitAxisPlane(config, pts, wts, plane)) return "brand track does not span a plane";
  out->inliers = static_cast<int>(plane->inliers.size());
  if (out->inliers < config.min_frames ||
      out->inliers < config.min_inlier_fraction * static_cast<double>(n))
    return "brand track inconsistent (" + std::to_string(out->inliers) + " of " +
           std::to_string(n) + " frames on one plane)";
  // The brand must move on its circle, and the circle must not be a point.
  if (!brandMoves(config, pts, *plane)) return "brand hardly moves (on the spin axis, or no spin)";
  out->circle_radius = std::sqrt(std::max(0.0, 1.0 - plane->d * plane->d));
  if (out->circle_radius < config.min_circle_radius) return "brand near the spin axis";
  double axis_sigma = 0.0;
  if (!axisCovariance(config, pts, wts, *plane, axis_cov, &axis_sigma))
    return "brand hardly moves (on the spin axis, or no spin)";
  if (axis_sigma > config.max_axis_sigma)
    return "brand arc too short to fix the axis (sigma " +
           std::to_string(static_cast<int>(std::lround(axis_sigma * 180 / M_PI))) + " deg)";
  return "";
}

/// Step 6 from the rate r0 chosen among the aliases: the slope of the unwrapped angle (001 eq 17
/// over all frames) and step 8, the spin's covariance from the readings' pose-error model
/// (spinCovariance; the floors of steps 3 and 5 guard only the decisions). Sets out's rate,
/// rate_eq17 and candidate spin.
struct RateFit {
  double rate = 0.0, rms = 0.0;
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
};
RateFit fitSlope(const BrandSpinConfig& config, const std::vector<BrandTrackPoint>& track,
                 const std::vector<Eigen::Vector3d>& pts, const std::vector<double>& wts,
                 const AxisPlane& plane, const AngleTrack& angles, double r0,
                 BrandSpinEstimate* out) {
  RateFit f;
  double sxx = 0;
  f.rate = r0;
  std::vector<double> unwrapped;
  f.rms = fitRate(angles, &f.rate, &sxx, &out->rate_eq17, &unwrapped);
  f.w = f.rate * plane.n;
  f.cov = spinCovariance(config, track, pts, wts, plane, angles, unwrapped, f.rate);
  out->rate = std::abs(f.rate);
  out->w_candidate = f.w;
  out->cov_candidate = f.cov;
  return f;
}

}  // namespace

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
  // 1.-3. The axis and its own error.
  AxisPlane plane;
  Eigen::Matrix3d axis_cov;
  out.reason = fitAxis(config_, pts, wts, &plane, &axis_cov, &out);
  if (!out.reason.empty()) return out;
  const Eigen::Vector3d nrm = plane.n;
  // 4.-5. The rate among its aliases, with the prior's help where there is one.
  const AngleTrack angles = angleTrack(track_, pts, wts, plane);
  const bool use_prior = prior && prior->allFinite();
  const Eigen::Matrix3d C =
      use_prior ? priorCovariance(config_, *prior, prior_cov) : Eigen::Matrix3d::Identity();
  const RateChoice choice = chooseRate(config_, angles, out.circle_radius, nrm, axis_cov,
                                       use_prior ? &*prior : nullptr, C);
  if (!choice.found) {
    out.reason = "brand angles give no rate";
    return out;
  }
  // 6. and 8. The slope of the unwrapped angle and the spin's covariance.
  RateFit fit = fitSlope(config_, track_, pts, wts, plane, angles, choice.rate, &out);
  if (!fit.cov.allFinite()) {
    out.reason = "brand hardly moves (on the spin axis, or no spin)";
    return out;
  }
  if (fit.rms > config_.max_angle_residual) {
    out.reason = "brand angles inconsistent with a constant rate";
    return out;
  }
  if (choice.ambiguous) {
    out.reason = use_prior ? "rate ambiguous: aliases fit alike and the prior cannot tell them apart"
                           : "rate ambiguous at this frame rate (aliases 2 pi / T apart): needs "
                             "the trajectory estimate";
    return out;
  }
  if (use_prior) {
    // 7. The brand's spin must agree with the trajectory's within the prior's uncertainty
    // (the brand's own is far smaller). When it does not, the brand alone decides: a track
    // whose rate is unambiguous without the prior is kept with that rate (the prior is what
    // is wrong: the trajectory's covariance is often too small early in a flight); otherwise
    // refused.
    const Eigen::Vector3d dw = fit.w - *prior;
    const double m2 = dw.dot((C + fit.cov).ldlt().solve(dw));
    if (m2 > config_.prior_gate) {
      const RateChoice alone =
          chooseRate(config_, angles, out.circle_radius, nrm, axis_cov, nullptr, C);
      if (!alone.found || alone.ambiguous) {
        out.reason = "brand spin contradicts the trajectory prior (Mahalanobis² " +
                     std::to_string(static_cast<int>(std::lround(m2))) +
                     ") and its aliases fit alike without it";
        return out;
      }
      fit = fitSlope(config_, track_, pts, wts, plane, angles, alone.rate, &out);
      if (fit.rms > config_.max_angle_residual) {
        out.reason = "brand angles inconsistent with a constant rate";
        return out;
      }
      out.prior_contradicted = true;
    }
  }
  out.valid = true;
  out.w = fit.w;
  out.axis = fit.rate >= 0 ? nrm : Eigen::Vector3d(-nrm);
  out.cov = fit.cov;
  out.confidence = std::clamp(static_cast<double>(out.inliers) / n * std::min(1.0, out.circle_radius / 0.6) *
                                  (1.0 - fit.rms / config_.max_angle_residual),
                              0.0, 1.0);
  return out;
}

Eigen::Matrix3d BrandSpinEstimator::fallbackCovariance(const BrandSpinEstimate& brand,
                                                       const Eigen::Vector3d& trajectory_w,
                                                       const Eigen::Matrix3d& trajectory_cov) const {
  Eigen::Matrix3d C = priorCovariance(config_, trajectory_w, trajectory_cov);
  // A brand candidate the trajectory spin contradicts (refused for an alias or the prior
  // gate): the trajectory spin is at least as far off as the two disagree, along that line.
  if (brand.w_candidate.allFinite() && brand.w_candidate.squaredNorm() > 0.0) {
    const Eigen::Vector3d dw = brand.w_candidate - trajectory_w;
    const double m2 = dw.dot((C + brand.cov_candidate).ldlt().solve(dw));
    if (m2 > config_.prior_gate) C += dw * dw.transpose();
  }
  return C;
}

std::pair<Eigen::Vector3d, Eigen::Matrix3d> BrandSpinEstimator::fallbackSpin(
    const BrandSpinEstimate& brand, const Eigen::Vector3d& trajectory_w,
    const Eigen::Matrix3d& trajectory_cov) const {
  // The trajectory's spin as the estimator believes it (priorCovariance: its covariance
  // inflated by prior_cov_scale², plus prior_rate_floor²), and so its prior S₀ likewise.
  Eigen::Vector3d w = trajectory_w;
  Eigen::Matrix3d C = priorCovariance(config_, trajectory_w, trajectory_cov);
  const double sp = config_.spin_population_sigma;
  const double s02 = config_.prior_cov_scale * config_.prior_cov_scale * config_.trajectory_prior_sigma *
                         config_.trajectory_prior_sigma +
                     config_.prior_rate_floor * config_.prior_rate_floor;
  const Eigen::LDLT<Eigen::Matrix3d> P(C);
  if (sp > 0.0 && config_.trajectory_prior_sigma > 0.0 && P.info() == Eigen::Success && P.isPositive()) {
    const Eigen::Matrix3d Pi = P.solve(Eigen::Matrix3d::Identity());
    // Λ = P⁻¹ - S₀⁻¹: what the trajectory's observations say beyond the filter's prior; its
    // information vector P⁻¹ w (the prior's mean is zero).
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (Pi + Pi.transpose()) -
                                                      Eigen::Matrix3d::Identity() / s02);
    // Each eigen-direction's information at most 1 / trajectory_spin_floor², its likelihood
    // mean (information vector over information) kept; none where it has none.
    const Eigen::Matrix3d& V = es.eigenvectors();
    const Eigen::Vector3d eta = V.transpose() * (Pi * trajectory_w);
    const double cap = config_.trajectory_spin_floor > 0.0
                           ? 1.0 / (config_.trajectory_spin_floor * config_.trajectory_spin_floor)
                           : std::numeric_limits<double>::infinity();
    Eigen::Vector3d lam, eta_c;
    for (int i = 0; i < 3; ++i) {
      const double l = std::max(0.0, es.eigenvalues()(i));
      lam(i) = std::min(l, cap);
      eta_c(i) = l > 0.0 ? eta(i) * lam(i) / l : 0.0;
    }
    const Eigen::Matrix3d L = V * lam.asDiagonal() * V.transpose();
    const Eigen::Matrix3d Cn = (L + Eigen::Matrix3d::Identity() / (sp * sp)).inverse();
    w = Cn * (V * eta_c);
    C = 0.5 * (Cn + Cn.transpose());
  }
  if (brand.w_candidate.allFinite() && brand.w_candidate.squaredNorm() > 0.0) {
    const Eigen::Vector3d dw = brand.w_candidate - w;
    const double m2 = dw.dot((C + brand.cov_candidate).ldlt().solve(dw));
    if (m2 > config_.prior_gate) C += dw * dw.transpose();
  }
  return {w, C};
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
