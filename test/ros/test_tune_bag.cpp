// Bag round trip of `topspin tune` (issue 8): simulated observations recorded with the rosbag
// API as topspin/BallObservation on /topspin/observation give the same tuned parameters as
// the same observations in the trajectory CSV; a bag without the topic is a clear error.
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>
#include "../tool_run.h"
#include <rosbag/bag.h>
#include <std_msgs/String.h>
#include <topspin/BallObservation.h>

#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"

namespace fs = std::filesystem;
using namespace topspin;

namespace {

using Result = topspin::testing_tools::ToolResult;

Result tune(const std::string& args) {
  return topspin::testing_tools::runTool("tune " + args);
}

/// Shots with restitution e, one every 2 s (a gap splits them), 200 Hz, 1.5 mm noise.
std::vector<io::Trajectory> shots(int n, double e, unsigned seed) {
  physics::Model m = physics::preset("chen2010");
  m.rebound.restitution = e;
  physics::Propagator prop(m);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<io::Trajectory> trs;
  for (int i = 0; i < n; ++i) {
    physics::BallState s;
    s.t = 2.0 * (i + 1);
    s.p = Eigen::Vector3d(1.5, 0.3 * u(rng), 0.3 + 0.03 * u(rng));
    s.v = Eigen::Vector3d(-5.0 + 0.4 * u(rng), 0.3 * u(rng), 1.6 + 0.2 * u(rng));
    s.w = Eigen::Vector3d(0, -80 + 40 * u(rng), 10 * u(rng));
    std::vector<double> t;
    for (int k = 0; k < 120; ++k) t.push_back(s.t + k * 0.005);
    const auto st = prop.statesAt(s, t, 0.002);
    io::Trajectory tr;
    tr.id = "s" + std::to_string(i);
    for (size_t k = 0; k < st.size() && st[k].p.x() > -1.9; ++k) {
      tr.t.push_back(t[k]);
      tr.p.push_back(st[k].p + 0.0015 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    }
    trs.push_back(tr);
  }
  return trs;
}

}  // namespace

TEST(TuneBag, RecordedBagGivesTheSameParametersAsTheCsv) {
  const fs::path d = fs::temp_directory_path() / ("topspin_tune_bag_" + std::to_string(getpid()));
  fs::create_directories(d);
  const auto trs = shots(4, 0.87, 515);
  io::writeTrajectoryCsv((d / "obs.csv").string(), trs);
  {
    rosbag::Bag bag((d / "obs.bag").string(), rosbag::bagmode::Write);
    for (const auto& tr : trs) {
      for (size_t k = 0; k < tr.size(); ++k) {
        topspin::BallObservation o;
        o.header.stamp = ros::Time(tr.t[k]);
        o.header.frame_id = "table";
        o.position.x = tr.p[k].x();
        o.position.y = tr.p[k].y();
        o.position.z = tr.p[k].z();
        o.source = "test";
        bag.write("/topspin/observation", o.header.stamp, o);
      }
    }
    std_msgs::String s;
    s.data = "unrelated";
    bag.write("/chatter", ros::Time(100.0), s);
  }
  const std::string common = " --model chen2010 --fit e,kd --quiet --max-gap 0.1";
  const Result a = tune("--input " + (d / "obs.csv").string() + " --out " +
                        (d / "csv.yaml").string() + common);
  ASSERT_EQ(a.code, 0) << a.out;
  const Result b = tune("--input " + (d / "obs.bag").string() + " --out " +
                        (d / "bag.yaml").string() + common);
  ASSERT_EQ(b.code, 0) << b.out;
  const physics::Model mc = physics::loadModel((d / "csv.yaml").string());
  const physics::Model mb = physics::loadModel((d / "bag.yaml").string());
  EXPECT_NEAR(mc.rebound.restitution, 0.87, 0.02);
  EXPECT_NEAR(mb.rebound.restitution, mc.rebound.restitution, 1e-4);
  EXPECT_NEAR(mb.flight.k_d, mc.flight.k_d, 1e-4 * mc.flight.k_d);
  EXPECT_NE(b.out.find("4 flights"), std::string::npos) << b.out;

  // The same bag read on a topic it does not have.
  const Result c = tune("--input " + (d / "obs.bag").string() + " --out " +
                        (d / "x.yaml").string() + " --topic /ball");
  EXPECT_NE(c.code, 0);
  EXPECT_NE(c.out.find("no topic /ball"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("/topspin/observation"), std::string::npos) << c.out;  // names what it has
  EXPECT_FALSE(fs::exists(d / "x.yaml"));
  fs::remove_all(d);
}
