#include "topspin/pantilt/sight_line_predictor.h"

#include <cmath>

namespace topspin {
namespace pantilt {

void SightLinePredictor::add(double t, const Eigen::Isometry3d& T_table_cam,
                             const vision::LongLensIntrinsics& K, const Eigen::Vector2d& px, double depth) {
  if (!std::isfinite(t) || !px.allFinite() || !(depth > 0) || !std::isfinite(depth)) return;
  if (!pts_.empty() && (t <= pts_.back().t || t - pts_.back().t > cfg_.max_gap)) pts_.clear();
  const Eigen::Vector3d ray = (T_table_cam.linear() * K.ray(px.x(), px.y())).normalized();
  pts_.push_back({t, T_table_cam.translation() + depth * ray, depth});
  while (static_cast<int>(pts_.size()) > cfg_.points) pts_.pop_front();
}

std::optional<double> SightLinePredictor::lastDepth() const {
  if (pts_.empty()) return std::nullopt;
  return pts_.back().depth;
}

std::optional<Eigen::Vector3d> SightLinePredictor::predict(double t) const {
  if (pts_.size() < 2 || t - pts_.back().t > cfg_.max_horizon) return std::nullopt;
  // Least squares p(t) = a + b (t - t0) - g/2 (t - t0)^2 z per axis (gravity removed first).
  const double t0 = pts_.back().t;
  double S = 0, St = 0, Stt = 0;
  Eigen::Vector3d Sp = Eigen::Vector3d::Zero(), Stp = Eigen::Vector3d::Zero();
  for (const Point& q : pts_) {
    const double dt = q.t - t0;
    const Eigen::Vector3d p = q.p + Eigen::Vector3d(0, 0, 0.5 * cfg_.gravity * dt * dt);
    S += 1;
    St += dt;
    Stt += dt * dt;
    Sp += p;
    Stp += dt * p;
  }
  const double det = S * Stt - St * St;
  if (!(std::abs(det) > 1e-15)) return std::nullopt;
  const Eigen::Vector3d b = (S * Stp - St * Sp) / det;
  const Eigen::Vector3d a = (Sp - St * b) / S;
  const double dt = t - t0;
  return Eigen::Vector3d(a + b * dt - Eigen::Vector3d(0, 0, 0.5 * cfg_.gravity * dt * dt));
}

}  // namespace pantilt
}  // namespace topspin
