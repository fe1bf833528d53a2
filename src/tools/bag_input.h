/// @file Reading `topspin/BallObservation` messages from a rosbag as one recording (tools layer;
/// needs the ROS build, TOPSPIN_WITH_ROS).
#pragma once

#include <string>
#include <vector>

#include "topspin/io/trajectory_csv.h"

namespace topspin {
namespace cli {

/// True when this build can read bags.
bool bagSupport();

/// The observations on `topic` in time order as one trajectory with id `bag` (header stamps
/// [s], positions [m]); non-finite positions and out-of-order stamps are dropped and counted
/// in *dropped. Throws UsageError for an unreadable bag or a bag without the topic.
std::vector<io::Trajectory> readBagObservations(const std::string& path, const std::string& topic,
                                                int* dropped);

}  // namespace cli
}  // namespace topspin
