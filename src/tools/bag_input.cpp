#include "bag_input.h"

#include <cmath>

#include "cli.h"

#ifdef TOPSPIN_WITH_ROS
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <topspin/BallObservation.h>
#endif

namespace topspin {
namespace cli {

#ifdef TOPSPIN_WITH_ROS
bool bagSupport() { return true; }

std::vector<io::Trajectory> readBagObservations(const std::string& path, const std::string& topic,
                                                int* dropped) {
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw UsageError(path + ": cannot read the bag: " + e.what());
  }
  rosbag::View all(bag);
  std::string topics;
  bool found = false;
  for (const rosbag::ConnectionInfo* c : all.getConnections()) {
    topics += (topics.empty() ? "" : ", ") + c->topic;
    if (c->topic == topic) {
      found = true;
      if (c->datatype != "topspin/BallObservation")
        throw UsageError(path + ": topic " + topic + " carries " + c->datatype +
                         ", not topspin/BallObservation");
    }
  }
  if (!found)
    throw UsageError(path + ": no topic " + topic + " in the bag (it has: " +
                     (topics.empty() ? std::string("nothing") : topics) + ")");
  io::Trajectory tr;
  tr.id = "bag";
  *dropped = 0;
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  for (const rosbag::MessageInstance& m : view) {
    const auto obs = m.instantiate<topspin::BallObservation>();
    if (!obs) continue;
    const double t = obs->header.stamp.toSec();
    const Eigen::Vector3d p(obs->position.x, obs->position.y, obs->position.z);
    if (!p.allFinite() || (!tr.t.empty() && t <= tr.t.back())) {
      ++*dropped;
      continue;
    }
    tr.t.push_back(t);
    tr.p.push_back(p);
  }
  bag.close();
  if (tr.t.empty()) return {};
  return {tr};
}
#else
bool bagSupport() { return false; }

std::vector<io::Trajectory> readBagObservations(const std::string& path, const std::string&,
                                                int*) {
  throw UsageError(path + ": this build has no ROS, so it cannot read bags; convert to CSV");
}
#endif

}  // namespace cli
}  // namespace topspin
