#include "topspin/vision/brand_recognition.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

namespace topspin {
namespace vision {

std::string BrandRecognitionConfig::validate() const {
  if (crop_size < 21 || crop_size > 401) return "crop_size must be in [21, 401] px";
  if (!(alpha >= 0.0 && alpha <= 1.0)) return "alpha must be in [0, 1]";
  if (!(threshold > 0.0)) return "threshold must be positive [grey levels]";
  if (!(relative_threshold >= 0.0 && relative_threshold < 1.0))
    return "relative_threshold must be in [0, 1)";
  if (!(disc_fraction > 0.3 && disc_fraction <= 1.0)) return "disc_fraction must be in (0.3, 1]";
  if (!(min_area > 0.0)) return "min_area must be positive [px^2]";
  if (!(max_area_fraction > 0.0 && max_area_fraction < 1.0))
    return "max_area_fraction must be in (0, 1)";
  if (!(min_solidity >= 0.0 && min_solidity <= 1.0)) return "min_solidity must be in [0, 1]";
  if (!(max_blur_ratio >= 1.0)) return "max_blur_ratio must be >= 1";
  if (!(min_confidence >= 0.0 && min_confidence < 1.0)) return "min_confidence must be in [0, 1)";
  if (!(min_roundness >= 0.0 && min_roundness <= 1.0)) return "min_roundness must be in [0, 1]";
  if (!(brand_angular_radius >= 0.0 && brand_angular_radius < 1.2))
    return "brand_angular_radius must be in [0, 1.2) rad";
  if (!(min_rim_arc > 0.0 && min_rim_arc <= 2 * M_PI)) return "min_rim_arc must be in (0, 2 pi] rad";
  if (!(max_rim_rms > 0.0)) return "max_rim_rms must be positive [rad]";
  return "";
}

bool locateBall(const cv::Mat& gray, const BallImage& guess, double search, BallImage* found) {
  if (gray.empty() || gray.type() != CV_8UC1 || !std::isfinite(guess.u) ||
      !std::isfinite(guess.v) || !(search > 0))
    return false;
  const cv::Rect full(0, 0, gray.cols, gray.rows);
  const cv::Rect roi = cv::Rect(static_cast<int>(guess.u - search), static_cast<int>(guess.v - search),
                                static_cast<int>(2 * search), static_cast<int>(2 * search)) &
                       full;
  if (roi.area() < 16) return false;
  // Background level from the region's border (the ball sits inside it), threshold just above
  // it: the ball's shadowed side stays in the silhouette (an Otsu split would cut it off and
  // pull the centre toward the lit side).
  const cv::Mat region = gray(roi);
  std::vector<unsigned char> border;
  for (int x = 0; x < region.cols; ++x)
    border.push_back(region.at<unsigned char>(0, x)),
        border.push_back(region.at<unsigned char>(region.rows - 1, x));
  for (int y = 0; y < region.rows; ++y)
    border.push_back(region.at<unsigned char>(y, 0)),
        border.push_back(region.at<unsigned char>(y, region.cols - 1));
  std::nth_element(border.begin(), border.begin() + border.size() / 2, border.end());
  const double bg = border[border.size() / 2];
  double maxv = 0;
  cv::minMaxLoc(region, nullptr, &maxv);
  if (maxv - bg < 30.0) return false;  // nothing bright: no ball
  cv::Mat bin;
  cv::threshold(region, bin, bg + std::min(20.0, 0.25 * (maxv - bg)), 255, cv::THRESH_BINARY);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(bin, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  double best = 0;
  int idx = -1;
  for (size_t i = 0; i < contours.size(); ++i) {
    const double a = cv::contourArea(contours[i]);
    if (a > best) best = a, idx = static_cast<int>(i);
  }
  if (idx < 0 || best < 20.0) return false;
  cv::Point2f c;
  float r;
  cv::minEnclosingCircle(contours[idx], c, r);
  if (best < 0.5 * M_PI * r * r) return false;  // not round
  found->u = c.x + roi.x;  // contour points are pixel centres
  found->v = c.y + roi.y;
  found->radius = r + 0.5;  // to the outer edge of the boundary pixels
  found->roundness = best / (M_PI * r * r);
  return true;
}

namespace {

/// The plain ball's shading in the normalised crop: a robust least-squares fit of a quadratic
/// in the sphere's normal (x, y, z) that drops dark (ink) and bright (specular) outliers. It
/// initialises the adaptive background (001 learns its initial backgrounds off-line per table
/// area; the fit needs no prior data).
cv::Mat plainBallShading(const cv::Mat& crop, const cv::Mat& mask, double threshold) {
  const int n = crop.rows;
  const double c0 = (n - 1) / 2.0, half = n / 2.0;
  auto basis = [&](int x, int y, double* f) {
    const double px = (x - c0) / half, py = (y - c0) / half;
    const double pz = std::sqrt(std::max(0.0, 1.0 - px * px - py * py));
    const double v[9] = {1, px, py, pz, px * px, px * py, py * py, px * pz, py * pz};
    for (int i = 0; i < 9; ++i) f[i] = v[i];
  };
  Eigen::Matrix<double, 9, 1> coef = Eigen::Matrix<double, 9, 1>::Zero();
  cv::Mat use = mask.clone();
  for (int iter = 0; iter < 4; ++iter) {
    Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
    Eigen::Matrix<double, 9, 1> Atb = Eigen::Matrix<double, 9, 1>::Zero();
    int count = 0;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        if (!use.at<unsigned char>(y, x)) continue;
        Eigen::Matrix<double, 9, 1> f;
        basis(x, y, f.data());
        AtA += f * f.transpose();
        Atb += f * crop.at<float>(y, x);
        ++count;
      }
    if (count < 30) break;
    coef = AtA.ldlt().solve(Atb);
    // Keep the pixels the model explains; ink is darker, highlights brighter.
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        if (!mask.at<unsigned char>(y, x)) continue;
        Eigen::Matrix<double, 9, 1> f;
        basis(x, y, f.data());
        const double r = crop.at<float>(y, x) - f.dot(coef);
        use.at<unsigned char>(y, x) = (r > -0.5 * threshold && r < 1.5 * threshold) ? 255 : 0;
      }
  }
  cv::Mat bk = crop.clone();
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      if (!mask.at<unsigned char>(y, x)) continue;
      Eigen::Matrix<double, 9, 1> f;
      basis(x, y, f.data());
      bk.at<float>(y, x) = static_cast<float>(std::max<double>(f.dot(coef), crop.at<float>(y, x)));
    }
  return bk;
}

/// Brand centre from the visible rim of a disc of half-angle rho on the unit sphere: the rim
/// normals n_i satisfy angle(n_i, c) = rho; Gauss-Newton on c from `c0` (tangent-plane steps).
/// Returns the RMS angle residual [rad] and in *arc the rim's span about c [rad].
double fitRim(const std::vector<Eigen::Vector3d>& rim, double rho, Eigen::Vector3d* c,
              double* arc) {
  for (int iter = 0; iter < 25; ++iter) {
    const Eigen::Vector3d e1 = c->unitOrthogonal(), e2 = c->cross(e1);
    Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
    Eigen::Vector2d Jtr = Eigen::Vector2d::Zero();
    for (const Eigen::Vector3d& n : rim) {
      const double cc = std::clamp(n.dot(*c), -1.0, 1.0);
      const double s = std::max(1e-6, std::sqrt(1.0 - cc * cc));
      const Eigen::Vector2d J(-n.dot(e1) / s, -n.dot(e2) / s);
      const double r = std::acos(cc) - rho;
      JtJ += J * J.transpose();
      Jtr += J * r;
    }
    const Eigen::Vector2d d = -JtJ.ldlt().solve(Jtr);
    if (!d.allFinite()) break;
    *c = (*c + d.x() * e1 + d.y() * e2).normalized();
    if (d.norm() < 1e-7) break;
  }
  const Eigen::Vector3d e1 = c->unitOrthogonal(), e2 = c->cross(e1);
  std::vector<double> phi;
  double ss = 0.0;
  for (const Eigen::Vector3d& n : rim) {
    ss += std::pow(std::acos(std::clamp(n.dot(*c), -1.0, 1.0)) - rho, 2);
    phi.push_back(std::atan2(n.dot(e2), n.dot(e1)));
  }
  std::sort(phi.begin(), phi.end());
  double gap = phi.front() + 2 * M_PI - phi.back();
  for (size_t i = 1; i < phi.size(); ++i) gap = std::max(gap, phi[i] - phi[i - 1]);
  *arc = 2 * M_PI - gap;
  return std::sqrt(ss / static_cast<double>(rim.size()));
}

}  // namespace

BrandRecognizer::BrandRecognizer(const BrandRecognitionConfig& config) : config_(config) {}

void BrandRecognizer::reset() { background_.release(); }

BrandDetection BrandRecognizer::process(const cv::Mat& image, const BallImage& ball) {
  BrandDetection out;
  if (image.empty() || image.type() != CV_8UC1) {
    out.reason = "image is empty or not 8-bit grey";
    return out;
  }
  if (!std::isfinite(ball.u) || !std::isfinite(ball.v) || !(ball.radius > 2.0)) {
    out.reason = "ball centre or radius invalid";
    return out;
  }
  if (ball.u + ball.radius < 0 || ball.v + ball.radius < 0 || ball.u - ball.radius > image.cols ||
      ball.v - ball.radius > image.rows) {
    out.reason = "ball out of view";
    return out;
  }
  if (ball.roundness < config_.min_roundness) {
    out.reason = "ball smeared (motion blur)";
    return out;
  }
  const int n = config_.crop_size;
  const double half = n / 2.0;
  // Normalise the ball to n x n (the ball radius maps to `half`): an affine warp around it.
  const double scale = half / ball.radius;
  const double c0 = (n - 1) / 2.0;  // crop centre (pixel centres at integers)
  cv::Mat A = (cv::Mat_<double>(2, 3) << scale, 0, c0 - scale * ball.u, 0, scale,
               c0 - scale * ball.v);
  cv::Mat crop;
  cv::warpAffine(image, crop, A, cv::Size(n, n), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  crop.convertTo(crop, CV_32F);
  cv::Mat mask = cv::Mat::zeros(n, n, CV_8U);
  const double rin = config_.disc_fraction * half;
  cv::circle(mask, cv::Point(n / 2, n / 2), static_cast<int>(rin), cv::Scalar(255), cv::FILLED);
  if (background_.empty()) background_ = plainBallShading(crop, mask, config_.threshold);
  // 001 eq (5): I_bd = 1 where I_bk - I_bl > T_r.
  // T_r(x, y) = max(T_r, τ I_bk(x, y)): the ink darkens in proportion to the local light, so
  // the per-pixel threshold follows the background's brightness (shadowed and lit sides alike).
  cv::Mat diff = background_ - crop;
  cv::Mat t_r = cv::max(background_ * config_.relative_threshold, config_.threshold);
  cv::Mat bd = diff > t_r;
  bd &= mask;
  // 001 eq (6): I_bk <- (1 - α) I_bk + α I_bl where I_bd = 0.
  cv::Mat updated = (1.0 - config_.alpha) * background_ + config_.alpha * crop;
  updated.copyTo(background_, ~bd);
  cv::morphologyEx(bd, bd, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(bd, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  int idx = -1;
  double best = 0.0;
  for (size_t i = 0; i < contours.size(); ++i) {
    const double a = cv::contourArea(contours[i]);
    if (a > best) best = a, idx = static_cast<int>(i);
  }
  if (idx < 0 || best < config_.min_area) {
    out.reason = "no brand blob";
    return out;
  }
  out.area = best;
  if (best > config_.max_area_fraction * M_PI * half * half) {
    out.reason = "dark blob too large for the brand (shadow or occlusion)";
    return out;
  }
  std::vector<cv::Point> hull;
  cv::convexHull(contours[idx], hull);
  const double solidity = best / std::max(1.0, cv::contourArea(hull));
  if (solidity < config_.min_solidity) {
    out.reason = "brand contour not compact";
    return out;
  }
  const cv::Moments m = cv::moments(contours[idx]);
  // Brand centre: the area-weighted mean surface normal of the blob's pixels on the sphere
  // (each pixel covers 1/cos(view) of surface; orthographic within the long lens's narrow
  // view). By symmetry it points at the printed disc's centre, unlike the 2-D centroid that
  // foreshortening pulls toward the limb's opposite side.
  cv::Mat blob = cv::Mat::zeros(n, n, CV_8U);
  cv::drawContours(blob, contours, idx, cv::Scalar(255), cv::FILLED);
  blob &= bd;
  Eigen::Vector3d nsum = Eigen::Vector3d::Zero();
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      if (!blob.at<unsigned char>(y, x)) continue;
      const double px = (x - c0) / half, py = (y - c0) / half;
      const double rho2 = px * px + py * py;
      if (rho2 >= 0.999) continue;
      const double cz = std::sqrt(1.0 - rho2);
      nsum += Eigen::Vector3d(px, py, cz) / cz;
    }
  if (!(nsum.z() > 0.0)) {
    out.reason = "no brand blob";
    return out;
  }
  nsum.normalize();
  // Cut by the search disc (the brand near the limb): the blob lacks its outer part and its
  // area-weighted normal lies too near the ball centre. Its uncut rim lies on the printed
  // disc's circle of known size about the brand centre: fit that instead.
  bool cut = false;
  for (const cv::Point& p : contours[idx])
    if (std::hypot(p.x - c0, p.y - c0) >= rin - 1.5) cut = true;
  if (cut && config_.brand_angular_radius > 0.0) {
    const double mx = m.m10 / m.m00, my = m.m01 / m.m00;
    std::vector<Eigen::Vector3d> rim;
    for (const cv::Point& p : contours[idx]) {
      if (std::hypot(p.x - c0, p.y - c0) >= rin - 1.5) continue;  // the cut, not the rim
      // Boundary pixel centres lie about half a pixel inside the blob's edge.
      const double ex = p.x - mx, ey = p.y - my, el = std::max(1e-9, std::hypot(ex, ey));
      const double px = (p.x + 0.5 * ex / el - c0) / half, py = (p.y + 0.5 * ey / el - c0) / half;
      const double rho2 = px * px + py * py;
      if (rho2 >= 0.999) continue;
      rim.emplace_back(px, py, std::sqrt(1.0 - rho2));
    }
    double arc = 0.0;
    const double rms =
        rim.size() >= 8 ? fitRim(rim, config_.brand_angular_radius, &nsum, &arc) : 1e9;
    if (rim.size() < 8 || arc < config_.min_rim_arc) {
      out.reason = "brand cut by the limb (rim too short to fit)";
      return out;
    }
    if (rms > config_.max_rim_rms || !(nsum.z() > 0.0)) {
      out.reason = "brand rim does not fit the printed disc";
      return out;
    }
    out.rim_fit = true;
  }
  const double dx = nsum.x() * half, dy = nsum.y() * half;
  const double d = std::hypot(dx, dy) / half;  // distance from the ball centre / R
  out.confidence = d < 1.0 ? std::sqrt(1.0 - d * d) : 0.0;
  // Elongation: minor/major axis ratio of the blob against the foreshortening cos(view) that
  // a disc at that distance from the centre shows.
  const double mu20 = m.mu20 / m.m00, mu02 = m.mu02 / m.m00, mu11 = m.mu11 / m.m00;
  const double tr = mu20 + mu02, det = mu20 * mu02 - mu11 * mu11;
  const double l1 = tr / 2 + std::sqrt(std::max(0.0, tr * tr / 4 - det));
  const double l2 = tr / 2 - std::sqrt(std::max(0.0, tr * tr / 4 - det));
  const double ratio = std::sqrt(std::max(l2, 1e-9) / std::max(l1, 1e-9));
  const double expected = std::max(0.2, out.confidence);
  // (A cut blob is elongated by the cut; its rim fit's residual checks its shape instead.)
  if (!out.rim_fit && ratio * config_.max_blur_ratio < expected) {
    out.reason = "brand smeared (motion blur)";
    out.confidence = 0.0;
    return out;
  }
  if (out.confidence < config_.min_confidence) {
    out.reason = "brand too close to the limb";
    return out;
  }
  out.found = true;
  out.u = dx / scale + ball.u;
  out.v = dy / scale + ball.v;
  return out;
}

}  // namespace vision
}  // namespace topspin
