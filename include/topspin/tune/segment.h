/// @file Splits recorded trajectories into free flights for tuning: bounces on the table stay
/// inside a flight; a time gap, a racket hit (the horizontal velocity reverses) or the ball
/// dropping below the table surface (it left the table) ends one.
#pragma once

#include <string>
#include <vector>

#include "topspin/audit/fit.h"
#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/model.h"

namespace topspin {
namespace tune {

/// Segmentation settings.
struct SegmentOptions {
  double max_gap = 0.05;       ///< a sample interval longer than this splits [s]
  double reverse_speed = 0.5;  ///< |v_x| on both sides of a reversal counted as a hit [m/s]
  double below_table = 0.03;   ///< centre this far below z = r means the ball left [m]
  size_t min_samples = 15;     ///< shorter flights are dropped [-]
};

/// Why a flight ended.
enum class SplitReason { kEnd, kGap, kRacketHit, kLeftTable };
const char* toString(SplitReason r);

/// One flight cut out of a recording, ready for the fitting engine (table frame).
struct Flight {
  audit::FitData data;      ///< samples; data.id = "<trajectory>#<k>"
  std::string source;       ///< the recording's trajectory id
  SplitReason end = SplitReason::kEnd;
  int bounces = 0;          ///< table bounces seen in the samples
};

/// Index of the first measured bounce (a local minimum of z within 3 cm of contact with z
/// falling before and rising after), -1 when none; also counts them in *count.
int findBounce(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p,
               double radius, int* count = nullptr);

/// Cuts every trajectory into flights (positions already in the table frame).
std::vector<Flight> segmentFlights(const std::vector<io::Trajectory>& trajectories,
                                   const physics::Model& model, const SegmentOptions& opt = {});

}  // namespace tune
}  // namespace topspin
