/// @file Trajectories from a rosbag of `BallObservation` messages, for the tools that take
/// `FILE.bag` where they take the trajectory CSV (`topspin audit`).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "topspin/io/trajectory_csv.h"

namespace topspin {
namespace bridge {

/// A bag the tools cannot use; what() names the file and the message index.
class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BagReadOptions {
  std::string topic = "/topspin/observation";  ///< BallObservation topic
  double gap_s = 0.15;  ///< a pause longer than this [s] starts a new trajectory
  std::string frame = "table";  ///< required header.frame_id
};

/// Reads every BallObservation on options.topic (validated by fromMsg: stamp, frame, finite
/// position, covariance), in bag order, and splits them into trajectories "bag-000", ... at
/// pauses longer than gap_s. A bad or out-of-order message is a BagError naming its index.
std::vector<io::Trajectory> readBagTrajectories(const std::string& path,
                                                const BagReadOptions& options = {});

}  // namespace bridge
}  // namespace topspin
