#include "topspin/ros/bag_trajectories.h"

#include <cstdio>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "topspin/ros/converters.h"

namespace topspin {
namespace bridge {

std::vector<io::Trajectory> readBagTrajectories(const std::string& path,
                                                const BagReadOptions& options) {
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw BagError(path + ": cannot open the bag: " + e.what());
  }
  std::vector<io::Trajectory> out;
  rosbag::View view(bag, rosbag::TopicQuery(options.topic));
  long index = 0;
  double last_t = -1e300;
  for (const rosbag::MessageInstance& mi : view) {
    ++index;
    const auto msg = mi.instantiate<topspin::BallObservation>();
    const std::string where =
        path + ": message " + std::to_string(index) + " on " + options.topic + ": ";
    if (!msg) throw BagError(where + "is not a topspin/BallObservation (" + mi.getDataType() + ")");
    Observation o;
    const std::string err = fromMsg(*msg, &o);
    if (!err.empty()) throw BagError(where + err);
    if (o.frame != options.frame)
      throw BagError(where + "frame '" + o.frame + "' is not '" + options.frame + "'");
    if (o.t <= last_t) throw BagError(where + "stamp is not after the previous message's");
    if (out.empty() || o.t - last_t > options.gap_s) {
      char id[32];
      std::snprintf(id, sizeof(id), "bag-%03zu", out.size());
      out.emplace_back();
      out.back().id = id;
    }
    out.back().t.push_back(o.t);
    out.back().p.push_back(o.p);
    last_t = o.t;
  }
  bag.close();
  if (out.empty()) throw BagError(path + ": no BallObservation on " + options.topic);
  return out;
}

}  // namespace bridge
}  // namespace topspin
