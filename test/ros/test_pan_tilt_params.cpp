// The pan-tilt heads (BallSimulator ~pantilt/) and topspin/PanTiltTracker: config YAML documents
// every parameter with the code's default, the defaults equal the core's, bad values are refused
// by name; the tf chain composes to the kinematics' camera pose; bad head commands are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <tf2_eigen/tf2_eigen.h>
#include <yaml-cpp/yaml.h>

#include "topspin/ros/pan_tilt_heads.h"
#include "topspin/ros/pan_tilt_tracker_params.h"
#include "topspin/sim/brand_scene.h"

using namespace topspin;

namespace {
template <typename P>
void expectYamlMatchesCode(const std::string& file) {
  P code, from_yaml;
  bridge::ParamSet code_set, yaml_set;
  bridge::declare(&code, &code_set);
  bridge::declare(&from_yaml, &yaml_set);
  const YAML::Node node = YAML::LoadFile(std::string(TOPSPIN_SOURCE_DIR) + "/config/" + file);
  ASSERT_EQ(yaml_set.readYaml(node), "") << file;
  for (const auto& name : code_set.names()) EXPECT_TRUE(node[name]) << file << ": undocumented " << name;
  EXPECT_EQ(node.size(), code_set.values().size()) << file;
  EXPECT_EQ(yaml_set.values(), code_set.values()) << file;
}
}  // namespace

TEST(PanTiltParams, YamlMatchesCode) {
  expectYamlMatchesCode<bridge::PanTiltHeadsParams>("pan_tilt_heads.yaml");
  expectYamlMatchesCode<bridge::PanTiltTrackerParams>("pan_tilt_tracker.yaml");
}

TEST(PanTiltParams, DefaultsAgreeWithTheCore) {
  const bridge::PanTiltTrackerParams t;
  const bridge::PanTiltHeadsParams h;
  const vision::PanTiltLimits l;
  const vision::PanTiltServoConfig s;
  const sim::BrandRenderConfig r;
  for (const vision::PanTiltLimits& x : {bridge::headLimits(t)}) {
    EXPECT_DOUBLE_EQ(x.pan_min, l.pan_min);
    EXPECT_DOUBLE_EQ(x.pan_max, l.pan_max);
    EXPECT_DOUBLE_EQ(x.tilt_min, l.tilt_min);
    EXPECT_DOUBLE_EQ(x.tilt_max, l.tilt_max);
    EXPECT_DOUBLE_EQ(x.velocity_max, l.velocity_max);
    EXPECT_DOUBLE_EQ(x.acceleration_max, l.acceleration_max);
    EXPECT_DOUBLE_EQ(x.latency, l.latency);
  }
  std::string error;
  const sim::PanTiltRigConfig rig = bridge::toRigConfig(h, &error);
  ASSERT_EQ(error, "");
  EXPECT_DOUBLE_EQ(rig.limits.pan_min, l.pan_min);
  EXPECT_DOUBLE_EQ(rig.limits.tilt_max, l.tilt_max);
  EXPECT_DOUBLE_EQ(rig.limits.velocity_max, l.velocity_max);
  EXPECT_DOUBLE_EQ(rig.limits.acceleration_max, l.acceleration_max);
  EXPECT_DOUBLE_EQ(rig.limits.latency, l.latency);
  EXPECT_DOUBLE_EQ(rig.render.exposure, r.exposure);
  EXPECT_DOUBLE_EQ(rig.render.noise_sigma, r.noise_sigma);
  EXPECT_EQ(rig.names.size(), 2u);
  const vision::PanTiltServoConfig sc = bridge::servoConfig(t);
  EXPECT_DOUBLE_EQ(sc.lambda, s.lambda);
  EXPECT_DOUBLE_EQ(sc.pointing_gain, s.pointing_gain);
  EXPECT_DOUBLE_EQ(sc.lost_after, s.lost_after);
  EXPECT_NEAR(sc.period, s.period, 1e-12);
  EXPECT_EQ(t.head + "," + "pantilt_right", h.heads);
  // The heads' trigger phases: as the core's rig and the bench's scene (head 1 half a frame on).
  EXPECT_EQ(rig.trigger_offset, sim::PanTiltRigConfig().trigger_offset);
  EXPECT_EQ(rig.trigger_offset, sim::BrandSceneConfig().trigger_offset);
}

TEST(PanTiltParams, BadValuesAreRefusedByName) {
  bridge::PanTiltTrackerParams p;
  bridge::ParamSet set;
  bridge::declare(&p, &set);
  EXPECT_NE(set.readYaml(YAML::Load("lambda: -1.0")).find("lambda"), std::string::npos);
  EXPECT_NE(set.readYaml(YAML::Load("no_such_key: 1")), "");
  bridge::PanTiltHeadsParams h;
  bridge::ParamSet hs;
  bridge::declare(&h, &hs);
  EXPECT_NE(hs.readYaml(YAML::Load("latency: 2.0")).find("latency"), std::string::npos);
  EXPECT_NE(hs.readYaml(YAML::Load("every: 0")).find("every"), std::string::npos);
  // Inverted limits pass the ranges but not the core's validation; three heads are too many.
  h.pan_min = 1.0;
  h.pan_max = -1.0;
  std::string error;
  bridge::toRigConfig(h, &error);
  EXPECT_NE(error.find("pan_min"), std::string::npos) << error;
  bridge::PanTiltHeadsParams three;
  three.heads = "a,b,c";
  bridge::toRigConfig(three, &error);
  EXPECT_NE(error.find("heads"), std::string::npos) << error;
  for (const char* bad : {"0.0,x", "0.0,1.0", "0.0,-0.5", "0,0.5,0.5"}) {
    bridge::PanTiltHeadsParams o;
    o.trigger_offsets = bad;
    error.clear();
    bridge::toRigConfig(o, &error);
    EXPECT_NE(error.find("trigger_offset"), std::string::npos) << bad << ": " << error;
  }
}

TEST(PanTiltHeadsTf, ChainComposesToTheCameraPose) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  for (const vision::PanTiltKinematics& kin : sim::BrandSceneConfig::defaultHeads()) {
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector2d q(2.0 * U(rng), 0.8 * U(rng));
      const auto tfs = bridge::headTransforms(kin, q, "h", "table", ros::Time(1.0));
      ASSERT_EQ(tfs.size(), 4u);
      EXPECT_EQ(tfs.front().header.frame_id, "table");
      EXPECT_EQ(tfs.back().child_frame_id, "h_optical");
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      for (size_t k = 0; k < tfs.size(); ++k) {
        if (k > 0) {
          EXPECT_EQ(tfs[k].header.frame_id, tfs[k - 1].child_frame_id);
        }
        T = T * tf2::transformToEigen(tfs[k]);
      }
      EXPECT_LT((T.matrix() - kin.cameraPose(q).matrix()).norm(), 1e-9);
      // The pan link turns about z only, the tilt link about y only.
      const Eigen::Isometry3d pan = tf2::transformToEigen(tfs[1]);
      EXPECT_NEAR(pan.linear()(2, 2), 1.0, 1e-12);
      const Eigen::Isometry3d tilt = tf2::transformToEigen(tfs[2]);
      EXPECT_NEAR(tilt.linear()(1, 1), 1.0, 1e-12);
    }
  }
}

TEST(PanTiltHeadsCommand, MalformedCommandsAreRefused) {
  sensor_msgs::JointState m;
  std::vector<double> qdot;
  m.velocity = {0.5};
  EXPECT_NE(bridge::parseHeadCommand(m, &qdot).find("expected 2"), std::string::npos);
  m.velocity = {0.5, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_NE(bridge::parseHeadCommand(m, &qdot).find("finite"), std::string::npos);
  m.velocity = {0.5, -0.25};
  m.name = {"tilt", "pan"};
  EXPECT_NE(bridge::parseHeadCommand(m, &qdot).find("name"), std::string::npos);
  m.name = {"pan", "tilt"};
  ASSERT_EQ(bridge::parseHeadCommand(m, &qdot), "");
  EXPECT_EQ(qdot, (std::vector<double>{0.5, -0.25}));
}
