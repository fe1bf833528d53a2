#include "topspin/vision/detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace topspin {
namespace vision {

const char* toString(DetectStatus s) {
  switch (s) {
    case DetectStatus::kFound: return "found";
    case DetectStatus::kNone: return "no ball";
    case DetectStatus::kMultiple: return "more than one ball candidate";
    case DetectStatus::kBadImage: return "bad image";
    case DetectStatus::kLearning: return "learning the background";
  }
  return "?";
}

std::string validate(const DetectorParams& p) {
  if (!(p.min_diff > 0.0 && p.min_diff < 765.0)) return "min_diff must be in (0, 765) DN";
  if (!(p.min_red_minus_blue >= 0.0 && p.min_red_minus_blue < 255.0))
    return "min_red_minus_blue must be in [0, 255) DN";
  if (!(p.noise_floor >= 0.0 && p.noise_floor < p.min_diff))
    return "noise_floor must be in [0, min_diff)";
  if (p.min_area_px < 1 || p.max_area_px < p.min_area_px)
    return "need 1 <= min_area_px <= max_area_px";
  if (!(p.min_fill >= 0.0 && p.min_fill <= 1.0)) return "min_fill must be in [0, 1]";
  if (!(p.max_aspect >= 1.0)) return "max_aspect must be >= 1";
  if (!(p.background_alpha > 0.0 && p.background_alpha <= 1.0))
    return "background_alpha must be in (0, 1]";
  if (p.background_every < 1) return "background_every must be >= 1";
  if (p.roi_half_size < 4) return "roi_half_size must be >= 4 px";
  return "";
}

std::string checkImage(const cv::Mat& image, const std::string& encoding, int width, int height) {
  if (encoding != "bgr8" && encoding != "rgb8")
    return "encoding '" + encoding + "' is not bgr8 or rgb8 (a colour camera is needed)";
  if (image.empty()) return "empty image";
  if (image.type() != CV_8UC3) return "image is not 8-bit 3-channel";
  if (image.cols != width || image.rows != height)
    return "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
           " but the calibration says " + std::to_string(width) + "x" + std::to_string(height);
  return "";
}

BallDetector::BallDetector(DetectorParams params) : params_(params) {
  const std::string err = validate(params_);
  if (!err.empty()) throw std::invalid_argument("detector: " + err);
}

void BallDetector::setBackground(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::invalid_argument("detector: background must be a non-empty BGR8 image");
  bgr.convertTo(background_, CV_32FC3);
  background8_ = bgr.clone();
}

void BallDetector::resetBackground() {
  background_.release();
  background8_.release();
}

std::vector<Detection> BallDetector::search(const cv::Mat& bgr, const cv::Rect& region) const {
  const int w = region.width, h = region.height;
  cv::Mat mask(h, w, CV_8U), diff(h, w, CV_16U);
  const int min_diff = static_cast<int>(std::ceil(params_.min_diff));
  const int min_rb = static_cast<int>(std::ceil(params_.min_red_minus_blue));
  for (int y = 0; y < h; ++y) {
    const uchar* f = bgr.ptr<uchar>(region.y + y) + 3 * region.x;
    const uchar* b = background8_.ptr<uchar>(region.y + y) + 3 * region.x;
    uchar* m = mask.ptr<uchar>(y);
    ushort* d = diff.ptr<ushort>(y);
    for (int x = 0; x < w; ++x, f += 3, b += 3) {
      const int dd = std::abs(f[0] - b[0]) + std::abs(f[1] - b[1]) + std::abs(f[2] - b[2]);
      d[x] = static_cast<ushort>(dd);
      // Foreground (background model) AND ball colour (orange: R > G > B, R - B large).
      m[x] = (dd >= min_diff && f[2] - f[0] >= min_rb && f[2] >= f[1]) ? 255 : 0;
    }
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<Detection> out;
  const double floor = params_.noise_floor;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < params_.min_area_px || area > params_.max_area_px) continue;
    const int bx = stats.at<int>(i, cv::CC_STAT_LEFT), by = stats.at<int>(i, cv::CC_STAT_TOP),
              bw = stats.at<int>(i, cv::CC_STAT_WIDTH), bh = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    // Shape: second moments of the mask -> ellipse axes; fill = area / ellipse area.
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    int maxd = 0;
    for (int y = by; y < by + bh; ++y)
      for (int x = bx; x < bx + bw; ++x)
        if (labels.at<int>(y, x) == i) {
          sx += x;
          sy += y;
          sxx += double(x) * x;
          syy += double(y) * y;
          sxy += double(x) * y;
          maxd = std::max<int>(maxd, diff.at<ushort>(y, x));
        }
    const double mx = sx / area, my = sy / area;
    // + 1/12: the variance of a pixel's own extent.
    const double cxx = sxx / area - mx * mx + 1.0 / 12, cyy = syy / area - my * my + 1.0 / 12,
                 cxy = sxy / area - mx * my;
    const double tr = cxx + cyy, det = cxx * cyy - cxy * cxy;
    const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
    const double l1 = tr / 2 + disc, l2 = std::max(1e-9, tr / 2 - disc);
    Detection det_out;
    det_out.area_px = area;
    det_out.radius_px = std::sqrt(area / M_PI);
    det_out.aspect = std::sqrt(l1 / l2);
    det_out.fill = area / (M_PI * 4.0 * std::sqrt(l1 * l2));  // axes a = 2 sqrt(lambda)
    if (det_out.aspect > params_.max_aspect) continue;
    if (area >= params_.fill_check_min_area_px && det_out.fill < params_.min_fill) continue;
    // Sub-pixel centre: centroid of the ball's coverage over the blob's box grown by 2 px.
    // A pixel mixes ball and background: I = alpha * E * a + (1 - alpha) * B, with a the
    // ball's colour, E its unknown shading and B the background model. I - B = u a - alpha B
    // is linear in (u = alpha E, alpha): least squares over the 3 channels gives alpha, free
    // of the shading across the ball. Where a and B are nearly parallel (a dark or
    // ball-coloured background) the weight falls back to min(1, (|I - B| - floor) / sat).
    const double sat = std::max(floor + 1.0, 0.3 * maxd);
    const Eigen::Vector3d a = params_.ball_bgr.normalized();
    double ws = 0, wx = 0, wy = 0;
    for (int y = std::max(0, by - 2); y < std::min(h, by + bh + 2); ++y)
      for (int x = std::max(0, bx - 2); x < std::min(w, bx + bw + 2); ++x) {
        const int l = labels.at<int>(y, x);
        if (l != 0 && l != i) continue;
        const uchar* f = bgr.ptr<uchar>(region.y + y) + 3 * (region.x + x);
        const uchar* b = background8_.ptr<uchar>(region.y + y) + 3 * (region.x + x);
        const Eigen::Vector3d B(b[0], b[1], b[2]);
        const Eigen::Vector3d d = Eigen::Vector3d(f[0], f[1], f[2]) - B;
        const double ab = a.dot(B), bb = B.dot(B), det2 = bb - ab * ab;  // |a| = 1
        double wgt;
        if (det2 > 0.1 * bb && bb > 400.0) {
          const double alpha = (ab * a.dot(d) - B.dot(d)) / det2;  // Cramer's rule
          wgt = alpha < params_.min_coverage ? 0.0 : std::min(1.0, alpha);
        } else {
          wgt = std::min(1.0, std::max(0.0, (diff.at<ushort>(y, x) - floor) / (sat - floor)));
        }
        ws += wgt;
        wx += wgt * x;
        wy += wgt * y;
      }
    det_out.centre = Eigen::Vector2d(region.x + wx / ws, region.y + wy / ws);
    out.push_back(det_out);
  }
  std::sort(out.begin(), out.end(),
            [](const Detection& a, const Detection& b) { return a.area_px > b.area_px; });
  return out;
}

void BallDetector::updateBackground(const cv::Mat& bgr, const std::vector<Detection>& exclude) {
  cv::Mat mask(bgr.size(), CV_8U, cv::Scalar(255));
  for (const auto& d : exclude)
    cv::circle(mask, cv::Point(cvRound(d.centre.x()), cvRound(d.centre.y())),
               static_cast<int>(3.0 * d.radius_px + 6.0), cv::Scalar(0), cv::FILLED);
  cv::accumulateWeighted(bgr, background_, params_.background_alpha, mask);  // 001 eq (6)
  background_.convertTo(background8_, CV_8UC3);
}

void BallDetector::learn(const cv::Mat& bgr, const DetectResult& r) {
  // The first frame became the background; a bad image teaches nothing.
  if (r.status == DetectStatus::kLearning || r.status == DetectStatus::kBadImage) return;
  if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.size() != background_.size()) return;
  if (++frames_ % params_.background_every == 0) updateBackground(bgr, r.candidates);
}

DetectResult BallDetector::detect(const cv::Mat& bgr, const Eigen::Vector2d* predicted,
                                  bool learn_now) {
  DetectResult r;
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    r.status = DetectStatus::kBadImage;
    r.message = "image is empty or not BGR8";
    return r;
  }
  if (!hasBackground() || background_.size() != bgr.size()) {
    setBackground(bgr);
    r.status = DetectStatus::kLearning;
    r.message = "first frame taken as the background";
    return r;
  }
  const cv::Rect full(0, 0, bgr.cols, bgr.rows);
  if (predicted && predicted->allFinite()) {
    const int hs = params_.roi_half_size;
    const cv::Rect roi = cv::Rect(cvRound(predicted->x()) - hs, cvRound(predicted->y()) - hs,
                                  2 * hs + 1, 2 * hs + 1) & full;
    if (roi.area() > 0) {
      r.candidates = search(bgr, roi);
      r.used_roi = !r.candidates.empty();
    }
  }
  if (r.candidates.empty()) {  // full-frame fallback
    r.candidates = search(bgr, full);
    r.full_frame = true;
  }
  if (r.candidates.empty()) {
    r.status = DetectStatus::kNone;
    r.message = "no ball-coloured moving blob";
  } else if (r.candidates.size() > 1) {
    r.status = DetectStatus::kMultiple;
    r.message = std::to_string(r.candidates.size()) + " ball candidates";
  } else {
    r.status = DetectStatus::kFound;
  }
  if (learn_now) learn(bgr, r);
  return r;
}

}  // namespace vision
}  // namespace topspin
