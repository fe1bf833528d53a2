/// @file 001's Table I protocol of `topspin bench accuracy`: shots at 6-10 m/s with 60-200 rad/s
/// of spin, 120 fps, ~0.9 cm localisation error, prediction at the last frame before the ball
/// passes 1/4 of the table; bounce and hit errors of every method beside the Cramér-Rao floor.
#pragma once

#include <cstdint>

#include "topspin/eval/accuracy_common.h"

namespace topspin {
namespace eval {
namespace accuracy {

struct Options001 {
  int shots = 15;            ///< trajectories (001 used 15)
  double noise = 0.009;      ///< 001's localisation error [m]
  bool noise_is_mean = false;  ///< noise is the mean 3-D error (else the 3-D RMS error)
  bool cut_from_start = false;  ///< 1/4 of the length flown from the first frame
  std::uint64_t seed = 1;
  bool detail = false;       ///< print one line per shot
};

/// Per-axis σ [m]: the 3-D RMS error is √3 σ, the mean 3-D error (Maxwell) √(8/π) σ.
double sigma001(const Options001& o);

/// Runs the protocol and prints its table; returns whether both 001 targets are met.
bool runProtocol001(const Options001& o, const Settings& settings);

}  // namespace accuracy
}  // namespace eval
}  // namespace topspin
