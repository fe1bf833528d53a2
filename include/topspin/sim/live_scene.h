/// @file The simulated scene in real time: an endless (or counted) sequence of shots, each flown
/// by the model, separated by a pause, sampled at whatever instants the caller asks (the
/// camera's exposure times) with noise, drops and outliers. Drives topspin/BallSimulator.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "topspin/sim/scene.h"

namespace topspin {
namespace sim {

/// What the camera system sees at one instant.
struct LiveFrame {
  bool in_shot = false;     ///< a ball is in flight (else nothing to observe)
  bool new_shot = false;    ///< first frame of a new shot: truth() describes it
  bool dropped = false;     ///< the frame is lost
  bool outlier = false;     ///< `measured` is a gross outlier
  bool finished = false;    ///< every requested shot has been flown
  int shot_index = -1;
  physics::BallState truth;  ///< true state at the frame time (absolute time) [SI]
  Eigen::Vector3d measured = Eigen::Vector3d::Zero();  ///< measured centre [m]
};

class LiveScene {
 public:
  /// `shots.shots` == 0 flies forever (drawn in batches). Shot k starts `gap_s` after the end
  /// of shot k-1 (its hitting-plane crossing + meas.tail_s); the first starts at `t0` [s].
  /// Throws std::runtime_error for an invalid configuration.
  LiveScene(const physics::Model& model, const ShotConfig& shots, const MeasurementConfig& meas,
            double gap_s, double t0);

  /// The frame at absolute time t [s]; times must not decrease (a smaller t is clamped).
  LiveFrame frameAt(double t);
  /// Truth of the current (or last) shot, times absolute.
  const ShotTruth& truth() const { return truth_; }
  /// End time of the current shot (last instant it is observed) [s].
  double shotEnd() const { return end_; }
  int shotsStarted() const { return index_ + 1; }
  /// True state of the current shot at absolute time t [s] (clamped to its flight) [SI];
  /// for the exposure path of a rendered frame. Only after a frame reported in_shot.
  physics::BallState stateAt(double t) const { return trueStateAt(t); }

 private:
  void startShot(double start);
  physics::BallState trueStateAt(double t) const;

  physics::Model model_;
  ShotConfig shots_;
  MeasurementConfig meas_;
  double gap_s_;
  std::mt19937_64 rng_;
  std::vector<physics::BallState> batch_;
  int index_ = -1;
  double start_ = 0.0, end_ = 0.0, next_start_ = 0.0, last_t_ = -1e300;
  bool fresh_ = false;
  ShotTruth truth_;
  std::vector<physics::BallState> grid_;  ///< true states every grid_dt_ from start_
  double grid_dt_ = 0.0005;
};

}  // namespace sim
}  // namespace topspin
