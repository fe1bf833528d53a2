/// @file Bounce detection in a stream of filtered states: finds the table contact between the
/// last descending state and the first ascending one, and measures the incident and emergent
/// velocity at the contact instant (the samples the rebound learner fits).
#pragma once

#include <Eigen/Core>

#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"
#include "topspin/physics/types.h"

namespace topspin {
namespace rebound {

/// One observed bounce at the contact instant (table frame).
struct BounceSample {
  double t = 0.0;                                  ///< contact time [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< contact position of the centre [m]
  Eigen::Vector3d v_in = Eigen::Vector3d::Zero();  ///< incident velocity [m/s]
  Eigen::Vector3d w_in = Eigen::Vector3d::Zero();  ///< incident spin [rad/s]
  Eigen::Vector3d v_out = Eigen::Vector3d::Zero(); ///< emergent velocity [m/s]
  Eigen::Vector3d w_out = Eigen::Vector3d::Zero(); ///< emergent spin [rad/s]
  bool spin_out_valid = false;  ///< w_out was measured (not merely predicted)
};

struct BounceDetectorConfig {
  double max_contact_height = 0.10;  ///< last descending state at most this above contact [m]
  int settle_states = 8;             ///< ascending states to wait before measuring v_out [-]
  double max_gap = 0.05;             ///< a longer gap between states resets the detector [s]
};

/// "" when fine, else a sentence naming the bad field.
std::string validate(const BounceDetectorConfig& config);

/// Feeds filtered states one at a time. Not thread-safe.
class BounceDetector {
 public:
  BounceDetector(const physics::Model& model, const BounceDetectorConfig& config);

  /// Adds the state of flight `trajectory_id`; `spin_measured` says whether s.w was measured.
  /// Returns true and fills *sample when a bounce has been measured with this state. A new
  /// trajectory id, a time not after the last one, a gap or a non-finite state resets it.
  bool add(const physics::BallState& s, int trajectory_id, bool spin_measured,
           BounceSample* sample);
  void reset();

 private:
  void measure(const physics::BallState& s, bool spin_measured, BounceSample* sample);
  enum class Phase { kIdle, kDescending, kSettling };
  physics::Propagator prop_;
  BounceDetectorConfig config_;
  Phase phase_ = Phase::kIdle;
  int trajectory_id_ = -1;
  double last_t_ = 0.0;
  int settled_ = 0;
  physics::BallState before_;   ///< last descending state
  physics::BallState contact_;  ///< incident state at contact
};

}  // namespace rebound
}  // namespace topspin
