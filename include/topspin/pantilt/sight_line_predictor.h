/// @file A short-horizon ball predictor from the pan-tilt camera's own detections: each
/// detection is the ray through the ball's pixel from the camera centre (table frame, from the
/// head's pose at the exposure), placed at a depth taken from the trajectory prediction (or the
/// last known one); a straight line with gravity fitted to the last few points extrapolates the
/// ball over the command latency. The tracker leads the head with it when the trajectory
/// prediction disagrees with the image (the filter missed a bounce, or restarted): the line of
/// sight is what the head must follow, and the image measures it to a fraction of a pixel.
#pragma once

#include <deque>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "topspin/vision/long_lens.h"

namespace topspin {
namespace pantilt {

struct SightLineConfig {
  int points = 2;            ///< detections fitted (the newest) [-]
  double max_gap = 0.03;     ///< a detection older than this before the next breaks the line [s]
  double max_horizon = 0.05; ///< no extrapolation further than this past the newest point [s]
  double gravity = 9.81;     ///< [m/s^2] along -z of the table frame
};

class SightLinePredictor {
 public:
  explicit SightLinePredictor(const SightLineConfig& config = {}) : cfg_(config) {}
  /// Adds the ball seen at pixel px [px] at time t [s] by a camera at T_table_cam (optical
  /// frame), at distance `depth` [m] from the camera centre. Non-finite input is ignored.
  void add(double t, const Eigen::Isometry3d& T_table_cam, const vision::LongLensIntrinsics& K,
           const Eigen::Vector2d& px, double depth);
  void reset() { pts_.clear(); }
  /// The ball at time t [s], table frame [m]; nullopt with fewer than 2 recent points or
  /// beyond the horizon.
  std::optional<Eigen::Vector3d> predict(double t) const;
  /// Depth of the newest point [m]; nullopt when empty.
  std::optional<double> lastDepth() const;

 private:
  struct Point {
    double t;
    Eigen::Vector3d p;
    double depth;
  };
  SightLineConfig cfg_;
  std::deque<Point> pts_;
};

}  // namespace pantilt
}  // namespace topspin
