/// @file Splits recorded trajectories into free flights for tuning: bounces on the table stay
/// inside a flight; a time gap, a racket hit (the horizontal velocity reverses away from the
/// net), a net hit (at the net, below its top, the ball loses most of its v_x) or the ball
/// dropping below the table surface (it left the table: floor) ends one.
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
  double net_margin = 0.03;    ///< |x| <= r + this counts as at the net plane [m]
  double net_speed_ratio = 0.5;  ///< |v_x| after / before below this at the net: a net hit [-]
  size_t min_samples = 15;     ///< shorter flights are dropped [-]
};

/// Why a flight ended.
enum class SplitReason { kEnd, kGap, kRacketHit, kNetHit, kLeftTable };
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

/// The flight phase of each flight: its samples before the first measured bounce that are at
/// least `clearance` above contact (z >= surface + r + clearance, the model's table), so that no model prediction on them
/// reaches the table and the rebound parameters cannot enter a fit of the flight parameters.
/// A flight without a bounce keeps all its samples above the clearance; flights left with
/// fewer than `min_samples` are dropped. The result has bounces = 0, bounce_index = -1.
std::vector<Flight> preBounceFlights(const std::vector<Flight>& flights,
                                     const physics::Model& model, size_t min_samples = 15,
                                     double clearance = 0.03);

/// Cuts every trajectory into flights (positions already in the table frame).
std::vector<Flight> segmentFlights(const std::vector<io::Trajectory>& trajectories,
                                   const physics::Model& model, const SegmentOptions& opt = {});

}  // namespace tune
}  // namespace topspin
