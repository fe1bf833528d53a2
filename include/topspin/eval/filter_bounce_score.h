/// @file How the prediction filter (estimation::BallEkf) gets through table bounces, scored on
/// simulated shots: per bounce, the observations gated and the restarts in the frames after it,
/// whether a bounce hypothesis kept the flight, and the error of the filter's state (extended
/// with the filter's model to each frame's time, as a consumer of /topspin/state does) against
/// the truth in the frames after the contact. The flight is flown by a `world` model that may
/// differ from the filter's (another rebound, a table offset).
#pragma once

#include <string>
#include <vector>

#include "topspin/estimation/ekf.h"
#include "topspin/physics/model.h"
#include "topspin/sim/scene.h"

namespace topspin {
namespace eval {

struct FilterBounceConfig {
  estimation::EkfConfig ekf;  ///< the filter (spin_as_state as in the demo by default)
  double noise_sigma = 0.002;  ///< σ of the observation covariance given to the filter [m]
  int frames_after = 10;       ///< frames scored after each bounce [-]
  int error_frame = 5;         ///< the frame after the contact whose error is summarised [-]
};

/// One table bounce of one shot.
struct BounceRecord {
  std::string shot;
  int bounce = 0;          ///< index of the bounce in its shot (0 = first)
  double t_contact = 0.0;  ///< true contact time [s]
  int frames = 0;          ///< observed frames scored after the contact (<= frames_after)
  int gated = 0;           ///< of those, observations the filter gated
  bool restarted = false;  ///< the filter restarted (new flight) in those frames
  bool hypothesis = false; ///< a bounce hypothesis was accepted in those frames
  /// Per frame after the contact: |p̂ - p| [m] and |v̂ - v| [m/s] of the filter's state
  /// extended to the frame's time.
  std::vector<double> position_error, velocity_error;
  /// Per frame after the contact: the filter's velocity σ, largest axis [m/s] (what the pan-tilt
  /// trackers compare with their max_velocity_sigma).
  std::vector<double> velocity_sigma;
};

struct FilterBounceSummary {
  int shots = 0;
  int observations = 0;          ///< fed to the filter
  int gated = 0;                 ///< gated, over every frame
  int restarts = 0;              ///< restarts inside a shot (its first observation excluded)
  int hypotheses = 0;            ///< hypotheses accepted (filter counter; one bounce may take two)
  int searches = 0;              ///< hypothesis searches run (filter counter)
  std::vector<BounceRecord> bounces;
  int bouncesWithGating() const;
  int bouncesRestarted() const;
  int bouncesByHypothesis() const;
  /// Errors at frame `k` after the contact (1-based) over the bounces that have it.
  std::vector<double> positionErrorsAt(int k) const;
  std::vector<double> velocityErrorsAt(int k) const;
  std::vector<double> velocitySigmasAt(int k) const;
  /// Errors over frames 1..frames_after of every bounce.
  std::vector<double> positionErrorsAll() const;
  int frames_after = 10, error_frame = 5;
  /// Human-readable table and a JSON object (medians, p90s, counts).
  std::string table() const;
  std::string json() const;
};

/// Runs one filter per shot over the measured trajectory and scores every table bounce.
FilterBounceSummary scoreFilterBounces(const std::vector<sim::SimulatedShot>& shots,
                                       const physics::Model& world,
                                       const physics::Model& filter_model,
                                       const FilterBounceConfig& config);

}  // namespace eval
}  // namespace topspin
